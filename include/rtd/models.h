/*
 * rtd/models.h - the hand-written link tables that ship with the core.
 *
 * Models generated from URDF (build/f64/rtd-urdf2c, tools/urdf2c/rtd-urdf2c.c) get a header of their own.
 */
#ifndef RTD_MODELS_H
#define RTD_MODELS_H

#include "rtd/model.h"

/* The lecture's 2-link planar arm with point masses (m1 = 2 kg, m2 = 1.5 kg, a1 = 0.6 m,
 * a2 = 0.4 m, gravity -9.81 m/s^2 along y); tool at the tip of link 2. */
extern const rtd_model_t rtd_model_lecture_2link;

/* A five-joint spatial tree with a prismatic joint, full inertias, offsets, friction. */
extern const rtd_model_t rtd_model_arm5;

#endif /* RTD_MODELS_H */
