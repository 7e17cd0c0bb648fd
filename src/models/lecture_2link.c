/*
 * The lecture's 2-link planar arm (Newton-Euler example): two revolute joints about z, point
 * masses m1, m2 at the link centres, link lengths a1, a2, gravity along -y of the base frame
 * (the lecture's 0 v_dot_0 = g 0 e_y0). Link frames sit at the joints (the URDF convention),
 * so each centre of mass is at +a/2 along x, where the lecture's frames at the link ends put it
 * at -a/2: the same arm.
 */
#include "rtd/models.h"

#define M1 2.0
#define M2 1.5
#define A1 0.6
#define A2 0.4

static const rtd_link_t links[2] = {
    {
        .name = "joint1", .parent = -1, .type = RTD_JOINT_REVOLUTE,
        .E = RTD_MAT3_IDENTITY, .perm = RTD_PERM_IDENTITY, .p = RTD_VEC3(0, 0, 0),
        RTD_INERTIAL(M1, A1 / 2, 0, 0, 0, 0, 0, 0, 0, 0),
        .q_min = RTD_C(-3.14), .q_max = RTD_C(3.14), .q_soft_min = RTD_C(-3.0), .q_soft_max = RTD_C(3.0),
        .qd_max = RTD_C(10), .tau_max = RTD_C(50),
    },
    {
        .name = "joint2", .parent = 0, .type = RTD_JOINT_REVOLUTE,
        .E = RTD_MAT3_IDENTITY, .perm = RTD_PERM_IDENTITY, .p = RTD_VEC3(A1, 0, 0),
        RTD_INERTIAL(M2, A2 / 2, 0, 0, 0, 0, 0, 0, 0, 0),
        .q_min = RTD_C(-3.14), .q_max = RTD_C(3.14), .q_soft_min = RTD_C(-3.0), .q_soft_max = RTD_C(3.0),
        .qd_max = RTD_C(10), .tau_max = RTD_C(30),
    },
};

const rtd_model_t rtd_model_lecture_2link = {
    .name = "lecture_2link",
    .n = 2,
    .links = links,
    .gravity = RTD_VEC3(0, -9.81, 0),
    .coulomb_v = RTD_C(0.01),
    .tool_link = 1,
    .tool_R = RTD_MAT3_IDENTITY,
    .tool_p = RTD_VEC3(A2, 0, 0),
};
