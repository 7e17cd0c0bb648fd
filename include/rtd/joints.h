/*
 * rtd/joints.h - the compile-time joint capacity of the layers above the dynamics.
 *
 * The dynamics have no size limit: their workspace is sized for each model (rtd/dynamics.h).
 * Per-joint state of the controller, the trajectory planner, the transports and the simulator
 * (rtd/ctl.h, rtd/traj.h, rtd/linux/mit_transport.h, rtd/linux/loop.h, sim/) is held in fixed arrays of
 * RTD_MAX_JOINTS entries, so a context needs no heap. The default (64) holds a 29-joint
 * humanoid and a 64-link tree; a firmware build sets it to its joint count
 * (-DRTD_MAX_JOINTS=6), so a 6-joint image pays for 6. Models with more joints are refused at
 * set-up (rtd_ctl_params_check, rtd_traj_plan, the transports' init). The LCM message types
 * hold RTD_LCM_MAX_JOINTS (16, rtd/linux/lcmio.h): programs refuse LCM for larger models.
 */
#ifndef RTD_JOINTS_H
#define RTD_JOINTS_H

#ifndef RTD_MAX_JOINTS
#define RTD_MAX_JOINTS 64
#endif

#if RTD_MAX_JOINTS < 1 || RTD_MAX_JOINTS > 1024
#error "RTD_MAX_JOINTS must be 1 .. 1024 (RTD_MODEL_MAX_N)"
#endif

#endif /* RTD_JOINTS_H */
