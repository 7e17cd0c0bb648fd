/*
 * rtd/model.h - a fixed-base robot as a static link table.
 *
 * A model is const data that can live in flash (Featherstone's model: parent[], joint type,
 * fixed transform, inertia; plus the drive-side parameters Pinocchio also keeps in its Model).
 * Links are numbered 0..n-1; link i is moved by joint i; parent[i] < i, -1 for the base. Every
 * link has exactly one moving joint: fixed joints are merged into their parent body by the
 * URDF reader (src/urdf/urdf.c: rtd-urdf2c, rtd-dyn --urdf), so n is the number of degrees of freedom.
 *
 * Frames. The frame of link i is its joint frame after the joint has moved: its origin on the
 * joint axis, its z axis the axis. The fixed part of the joint, from the parent link's frame to
 * the joint frame at q = 0, is (E, p): E = parentRjoint (columns are the joint frame's axes in
 * parent coordinates), p the joint frame's origin in parent coordinates. Then
 *   revolute:  parentRlink = E Rz(q), origin p
 *   prismatic: parentRlink = E,       origin p + q E e_z
 * Any other axis direction is folded into E by the generator.
 *
 * Units: SI, no suffix (m, kg, kg m^2, rad or m, N m or N). Inertia is about the centre of
 * mass, in link coordinates, stored as the matrix entries (rtd/vec.h, rtd_sym3_t).
 *
 * Friction (lecture eq. 8.1, R qd, plus Coulomb):
 *   tau_f = damping qd + coulomb qd / sqrt(qd^2 + coulomb_v^2)
 * The smooth sign function is continuous at zero velocity, so an integrator stays well behaved;
 * coulomb_v (rad/s or m/s, model-wide) sets where it reaches about 70 % of its full value.
 *
 * Validate a table once at start-up with rtd_model_check(); the algorithms only assume it.
 */
#ifndef RTD_MODEL_H
#define RTD_MODEL_H

#include "rtd/err.h"
#include "rtd/vec.h"

/* The largest table rtd_model_check accepts: parent indices are int16_t. No array in the core is
 * sized by it; workspaces are sized for each model (rtd/dynamics.h, RTD_WS_DEFINE). */
#define RTD_MODEL_MAX_N 1024

typedef enum {
    RTD_JOINT_REVOLUTE = 0,
    RTD_JOINT_PRISMATIC = 1
} rtd_joint_type_t;

/* rtd_link_t.flags */
#define RTD_LINK_CONTINUOUS 0x01u  /* a joint that turns without end: q_min .. q_soft_max unused */
#define RTD_LINK_POS_UNKNOWN 0x02u /* the source gave no position limits (q_min .. q_soft_max 0):
                                    * dynamics need none; a controller must be given them */

typedef struct {
    const char *name;      /* the joint's name, as the generator found it */
    int16_t parent;        /* index of the parent link, -1 for the base; < own index */
    uint8_t type;          /* rtd_joint_type_t */
    uint8_t flags;         /* RTD_LINK_* */
    rtd_mat3_t E;          /* parentRjoint at q = 0 */
    rtd_vec3_t p;          /* joint origin in parent coordinates, m */
    rtd_real_t mass;       /* kg */
    rtd_vec3_t com;        /* centre of mass in link coordinates, m */
    rtd_sym3_t inertia;    /* about the centre of mass, link coordinates, kg m^2 */
    rtd_real_t armature;   /* rotor inertia reflected to the joint, kg m^2 (or kg) */
    rtd_real_t damping;    /* viscous friction, N m s/rad (or N s/m) */
    rtd_real_t coulomb;    /* Coulomb friction, N m (or N) */
    rtd_real_t q_min, q_max;           /* hard position limits */
    rtd_real_t q_soft_min, q_soft_max; /* soft limits, inside the hard ones */
    rtd_real_t qd_max;     /* velocity limit, > 0; 0 when the source gave none (unknown) */
    rtd_real_t tau_max;    /* torque (force) limit, > 0; 0 when the source gave none (unknown) */
} rtd_link_t;

typedef struct {
    const char *name;
    uint16_t n;                 /* number of links (= joints = degrees of freedom) */
    const rtd_link_t *links;
    rtd_vec3_t gravity;         /* in base coordinates, m/s^2, e.g. (0, 0, -9.81) */
    rtd_real_t coulomb_v;       /* smoothing velocity of the Coulomb term, > 0 */
    int16_t tool_link;          /* link the tool frame is fixed to, -1 for none */
    rtd_mat3_t tool_R;          /* linkRtool */
    rtd_vec3_t tool_p;          /* tool origin in link coordinates */
} rtd_model_t;

/*
 * Validate a model: everything the algorithms assume. Returns RTD_OK or the first error found;
 * *bad_link (if not NULL) receives the index of the offending link, or -1 when the error is not a
 * link's. Checks: 1 <= n <= RTD_MODEL_MAX_N; parent ordering; joint type; every number finite;
 * fixed rotations orthonormal with determinant +1 (tolerance scaled to the scalar); mass >= 0;
 * armature, damping, Coulomb >= 0; q_min <= q_soft_min <=
 * q_soft_max <= q_max unless continuous or unknown; qd_max >= 0 and tau_max >= 0 (0: unknown);
 * coulomb_v > 0; every joint moves something (RTD_E_MASSLESS): its armature, or for a prismatic
 * joint mass in its subtree, for a revolute joint its own link's inertia about the axis (I_zz +
 * m (c_x^2 + c_y^2)) or a body further out with mass or inertia; tool_link < n.
 * Memory: none. O(n) on a table whose every link carries mass (O(n^2 d) at worst). Any thread.
 */
RTD_MUST_USE rtd_err_t rtd_model_check(const rtd_model_t *model, int *bad_link);

/*
 * What a physical body cannot have but no algorithm minds: an inertia tensor that is not
 * positive semi-definite (RTD_E_INERTIA), or whose principal moments violate the triangle
 * inequality (RTD_E_TRIANGLE). Real files have them (an antenna, a camera, a finger link).
 * Pinocchio accepts such tables, and so does rtd_model_check: the algorithms compute with the
 * numbers as given (on a moving link the mass matrix may then not be positive definite, and
 * rtd_fd's result is as unphysical as the table). A loader reports them as warnings and
 * refuses them only when asked to be strict. At most one finding per link. Call on a model that passed
 * rtd_model_check, with *link = -1 first: returns the next finding after link *link and sets
 * *link to its link, or RTD_OK (and *link = -1) when there is none further.
 *   for (int i = -1; (e = rtd_model_next_warning(m, &i)) != RTD_OK;) report(i, e);
 * Memory: none. O(n) over all calls. Any thread.
 */
rtd_err_t rtd_model_next_warning(const rtd_model_t *model, int *link);


#endif /* RTD_MODEL_H */
