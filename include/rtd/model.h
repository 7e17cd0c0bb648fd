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
 * Most real files turn their joints by multiples of 90 degrees, so E is a signed permutation
 * (every entry 0 or +-1). The link's `perm` then says which one, and the algorithms apply E and
 * E^T by picking and negating components: no multiplication, and R = E Rz(q) is never formed.
 * perm = 0 means a general rotation (always correct, only slower).
 *
 * Derived constants (Balafoutis-style folding: computed once, when the table is made, not in
 * every call): the first moment h = m c and the second moment of the mass distribution about
 * the link origin, J = integral of r r^T dm = (tr(I_c)/2) 1 - I_c + m c c^T. The Euler equation
 * about the origin is then one product with J (rtd_rnea), and the rotational inertia about the
 * origin is tr(J) 1 - J, by additions only (rtd_crba). Static tables get them from
 * RTD_INERTIAL, tables built at run time from rtd_link_derive; rtd_model_check refuses a table
 * whose derived constants disagree with mass, com, inertia and E (RTD_E_DERIVED).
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

/* E as a signed permutation: column k of E (the joint frame's axis k in parent coordinates) is
 * s_k e_{r_k}, s_k = -1 when n_k is 1, else +1. Rows r_0, r_1, r_2 are a permutation of 0, 1, 2.
 * The low 16 bits hold E's code, the high 16 bits the same code of E^T (the algorithms apply
 * both without working one out from the other); bit 15 of each marks a code, so no valid perm
 * is 0. All of it is a constant expression. */
#define RTD_PERM_CODE_(r0, n0, r1, n1, r2, n2)                                                     \
    (0x8000u | ((unsigned)(r0) | (unsigned)(n0) << 2) | ((unsigned)(r1) | (unsigned)(n1) << 2) << 3 | \
     ((unsigned)(r2) | (unsigned)(n2) << 2) << 6)
#define RTD_PERM_K_(r, r0, r1) ((unsigned)(r0) == (r) ? 0u : (unsigned)(r1) == (r) ? 1u : 2u)
#define RTD_PERM_N_(k, n0, n1, n2) ((k) == 0u ? (unsigned)(n0) : (k) == 1u ? (unsigned)(n1) : (unsigned)(n2))
#define RTD_PERM(r0, n0, r1, n1, r2, n2)                                                           \
    ((uint32_t)RTD_PERM_CODE_(r0, n0, r1, n1, r2, n2) |                                              \
     (uint32_t)RTD_PERM_CODE_(RTD_PERM_K_(0u, r0, r1), RTD_PERM_N_(RTD_PERM_K_(0u, r0, r1), n0, n1, n2),   \
                              RTD_PERM_K_(1u, r0, r1), RTD_PERM_N_(RTD_PERM_K_(1u, r0, r1), n0, n1, n2),   \
                              RTD_PERM_K_(2u, r0, r1), RTD_PERM_N_(RTD_PERM_K_(2u, r0, r1), n0, n1, n2)) << 16)
#define RTD_PERM_IDENTITY RTD_PERM(0, 0, 1, 0, 2, 0)
#define RTD_PERM_ROW(code, k) (((unsigned)(code) >> (3 * (k))) & 3u)    /* r_k */
#define RTD_PERM_NEG(code, k) (((unsigned)(code) >> (3 * (k) + 2)) & 1u) /* 1 when s_k = -1 */
#define RTD_PERM_T(code) ((uint32_t)(code) >> 16)                         /* E^T's code */

/* The inertial fields of a static table, with their derived constants, from the mass m, the
 * centre of mass (cx, cy, cz) and the inertia about it (URDF order: ixx iyy izz ixy ixz iyz).
 * Every argument a floating constant expression (it is evaluated at compile time, in double). */
#define RTD_INERTIAL(m, cx, cy, cz, ixx, iyy, izz, ixy, ixz, iyz)                                  \
    .mass = RTD_C(m), .com = RTD_VEC3(cx, cy, cz), .inertia = RTD_SYM3(ixx, iyy, izz, ixy, ixz, iyz), \
    .h = RTD_VEC3((m) * (cx), (m) * (cy), (m) * (cz)),                                             \
    .J = RTD_SYM3(0.5 * ((iyy) + (izz) - (ixx)) + (m) * (cx) * (cx), 0.5 * ((ixx) + (izz) - (iyy)) + (m) * (cy) * (cy), \
                  0.5 * ((ixx) + (iyy) - (izz)) + (m) * (cz) * (cz), (m) * (cx) * (cy) - (ixy),        \
                  (m) * (cx) * (cz) - (ixz), (m) * (cy) * (cz) - (iyz))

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
    rtd_vec3_t h;          /* derived: first moment m com, kg m */
    rtd_sym3_t J;          /* derived: second moment about the link origin, kg m^2 */
    uint32_t perm;         /* derived: 0, or E as RTD_PERM(...) when E is a signed permutation */
    rtd_real_t armature;   /* rotor inertia reflected to the joint, kg m^2 (or kg) */
    rtd_real_t damping;    /* viscous friction, N m s/rad (or N s/m) */
    rtd_real_t coulomb;    /* Coulomb friction, N m (or N) */
    rtd_real_t q_min, q_max;           /* hard position limits */
    rtd_real_t q_soft_min, q_soft_max; /* soft limits, inside the hard ones */
    rtd_real_t qd_max;     /* velocity limit, > 0; 0 when the source gave none (unknown) */
    rtd_real_t tau_max;    /* torque (force) limit, > 0; 0 when the source gave none (unknown) */
} rtd_link_t;

/* Functions compiled for one table (rtd/kernels.h). */
typedef struct rtd_kernels rtd_kernels_t;

typedef struct {
    const char *name;
    uint16_t n;                 /* number of links (= joints = degrees of freedom) */
    const rtd_link_t *links;
    rtd_vec3_t gravity;         /* in base coordinates, m/s^2, e.g. (0, 0, -9.81) */
    rtd_real_t coulomb_v;       /* smoothing velocity of the Coulomb term, > 0 */
    int16_t tool_link;          /* link the tool frame is fixed to, -1 for none */
    rtd_mat3_t tool_R;          /* linkRtool */
    rtd_vec3_t tool_p;          /* tool origin in link coordinates */
    const rtd_kernels_t *kernels; /* NULL, or the dynamics compiled for this table (rtd/kernels.h) */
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
 * m (c_x^2 + c_y^2)) or a body further out with mass or inertia; tool_link < n; the derived
 * constants h, J and perm agree with mass, com, inertia and E (RTD_E_DERIVED).
 * Memory: none. O(n) on a table whose every link carries mass (O(n^2 d) at worst). Any thread.
 */
RTD_MUST_USE rtd_err_t rtd_model_check(const rtd_model_t *model, int *bad_link);

/*
 * Fill a link's derived constants (h, J, perm) from its mass, com, inertia and E: for a table
 * built or edited at run time. perm is set only when E is exactly a signed permutation (a loader
 * snaps near-permutations first if it wants the fast path; rtd/urdf.h). Memory: none. Any thread.
 */
void rtd_link_derive(rtd_link_t *link);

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
