/*
 * A spatial test arm of five joints in a tree: a base yaw, a shoulder, a prismatic slide along a
 * rotated axis, a wrist with a general fixed rotation, and an auxiliary joint branching off the
 * shoulder. Full inertia tensors (rotated principal axes), offsets everywhere, armature and
 * friction on most joints, a tool frame on the wrist. Hand-written for the tests: every rotation
 * below is Rz(yaw) Ry(pitch) Rx(roll) of the angles in its comment, printed to 17 digits.
 */
#include "rtd/models.h"

static const rtd_link_t links[5] = {
    {
        .name = "base_yaw", .parent = -1, .type = RTD_JOINT_REVOLUTE, .flags = 0,
        .E = RTD_MAT3_IDENTITY, .perm = RTD_PERM_IDENTITY,
        .p = RTD_VEC3(0, 0, 0.1),
        RTD_INERTIAL(3, 0.01, -0.02, 0.05, 0.02951181537633084, 0.02519313690354674, 0.020295047720122417, -0.0013595223785588203, -0.000643987255908406, 0.001213178227491389),
        .armature = RTD_C(0.01), .damping = RTD_C(0.5), .coulomb = RTD_C(0.2),
        .q_min = RTD_C(-3), .q_max = RTD_C(3), .q_soft_min = RTD_C(-2.8499999999999996), .q_soft_max = RTD_C(2.8499999999999996),
        .qd_max = RTD_C(3), .tau_max = RTD_C(80),
    },
    {
        .name = "shoulder", .parent = 0, .type = RTD_JOINT_REVOLUTE, .flags = 0,
        .E = RTD_MAT3(0.9950041652780258, -0.09983341664682815, 0, 6.11303370722411e-18, 6.092643330730091e-17, 1, -0.09983341664682815, -0.9950041652780258, 6.123233995736766e-17),
        .p = RTD_VEC3(0.05, 0, 0.2),
        RTD_INERTIAL(4, 0.15, 0.01, 0.02, 0.015807681745346018, 0.05807678543744446, 0.05111553281720953, -0.009094901645062003, 0.012559267640904672, 0.0020617488553672523),
        .armature = RTD_C(0.02), .damping = RTD_C(0.8), .coulomb = RTD_C(0.3),
        .q_min = RTD_C(-2), .q_max = RTD_C(2), .q_soft_min = RTD_C(-1.9), .q_soft_max = RTD_C(1.9),
        .qd_max = RTD_C(3), .tau_max = RTD_C(120),
    },
    {
        .name = "slide", .parent = 1, .type = RTD_JOINT_PRISMATIC, .flags = 0,
        .E = RTD_MAT3(6.123233995736766e-17, 0.19866933079506122, 0.9800665778412416, 0, 0.9800665778412416, -0.19866933079506122, -1, 1.216498800234592e-17, 6.001176987522884e-17),
        .p = RTD_VEC3(0.3, 0.02, 0),
        RTD_INERTIAL(1.5, 0, 0.01, 0.1, 0.007848432501144146, 0.006186444342844587, 0.0029651231560112704, -0.0001950873573545635, 0.0008400498262670819, 0.0018507529227768864),
        .armature = RTD_C(0.5), .damping = RTD_C(5), .coulomb = RTD_C(2),
        .q_min = RTD_C(-0.1), .q_max = RTD_C(0.2), .q_soft_min = RTD_C(-0.095), .q_soft_max = RTD_C(0.19),
        .qd_max = RTD_C(0.5), .tau_max = RTD_C(200),
    },
    {
        .name = "wrist", .parent = 2, .type = RTD_JOINT_REVOLUTE, .flags = 0,
        .E = RTD_MAT3(0.8083070667743452, -0.559005779995954, -0.18480320271513004, 0.4415801631371558, 0.7832138784613234, -0.4377019306666745, 0.3894183423086505, 0.2721921352954314, 0.879923176281257),
        .p = RTD_VEC3(0.01, 0.05, 0.15),
        RTD_INERTIAL(0.8, 0.02, 0, 0.04, 0.0018445379784947213, 0.002363519243403921, 0.001791942778101358, -3.080219685086809e-05, -0.00027676630023764346, 0.0002695373734792696),
        .armature = RTD_C(0.005), .damping = RTD_C(0.1), .coulomb = RTD_C(0.05),
        .q_min = RTD_C(-2.5), .q_max = RTD_C(2.5), .q_soft_min = RTD_C(-2.375), .q_soft_max = RTD_C(2.375),
        .qd_max = RTD_C(4), .tau_max = RTD_C(20),
    },
    {
        .name = "aux", .parent = 1, .type = RTD_JOINT_REVOLUTE, .flags = 0,
        .E = RTD_MAT3(0.44455439844762584, -0.7396870744219955, -0.5052073027519484, 0.8734425475223383, 0.23286711995094955, 0.42763421357912657, -0.19866933079506122, -0.6313762241158432, 0.7495962650805187),
        .p = RTD_VEC3(0, -0.1, 0.05),
        RTD_INERTIAL(0.6, 0.05, 0.02, -0.01, 0.0022641462820507724, 0.0018764700926004354, 0.0033593836253487915, -0.0009542740140529605, 0.00018892708401455142, 0.0004606400920720004),
        .armature = RTD_C(0), .damping = RTD_C(0.2), .coulomb = RTD_C(0),
        .q_min = RTD_C(-1.5), .q_max = RTD_C(1.5), .q_soft_min = RTD_C(-1.4249999999999998), .q_soft_max = RTD_C(1.4249999999999998),
        .qd_max = RTD_C(4), .tau_max = RTD_C(15),
    },
};

const rtd_model_t rtd_model_arm5 = {
    .name = "arm5",
    .n = 5,
    .links = links,
    .gravity = RTD_VEC3(0, 0, -9.81),
    .coulomb_v = RTD_C(0.01),
    .tool_link = 3,
    .tool_R = RTD_MAT3(0.9362933635841992, -0.2750958473182437, 0.21835066314633442, 0.28962947762551555, 0.9564250858492325, -0.036957013524625076, -0.19866933079506122, 0.09784339500725571, 0.975170327201816), /* rpy (0.1, 0.2, 0.3) */
    .tool_p = RTD_VEC3(0, 0, 0.08),
};
