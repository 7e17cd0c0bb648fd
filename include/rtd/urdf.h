/*
 * rtd/urdf.h - read a URDF file into a link table at run time (hosted C: stdio, malloc, expat).
 *
 * The one implementation of URDF semantics in the project: the generator (rtd-urdf2c, which
 * prints the table as C for firmware) and the Linux programs (rtd-ctl, rtd-sim, rtd-sim-lcm,
 * rtd-dyn --urdf) all load through it, and it ends with rtd_model_check(), the one model check.
 *
 * Conventions (rtd/model.h): links are the moving joints in the URDF's depth-first order
 * (children in the order their joints appear in the file). Joint order against Pinocchio: its
 * reader (urdfdom) keeps a link's child joints sorted by name, so where a link has several
 * moving children the orders can differ (baxter: rtdyn has head_pan, right_s0.., left_s0..;
 * Pinocchio head_pan, left_s0.., right_s0..). On a chain they are the same. Match joints by
 * name (rtd_urdf_joint_index, model->links[i].name); `make compare URDF=FILE` prints the mapping. The frame of link i is its joint
 * frame turned so that z is the joint axis. Fixed and locked joints are merged into their parent
 * body by Steiner's theorem; links fixed to the root form the fixed base. A fixed-joint chain out
 * to the tip link becomes the tool frame. Gravity is (0, 0, -9.81). A `fixed` joint is fixed
 * whatever else it carries (<mimic> included); a locked fixed joint is simply fixed. A moving
 * joint with <mimic> moves on its own (a warning; Pinocchio's default model does the same). A moving
 * joint without usable limits (velocity or effort missing or 0, lower = upper, a continuous joint
 * without <limit>) is kept with those limits unknown (RTD_LINK_POS_UNKNOWN, qd_max or tau_max 0),
 * each with a warning: dynamics need none. A revolute or prismatic joint without any <limit> is
 * refused, as by urdfdom (Pinocchio's reader). Principal moments of inertia that violate the
 * triangle inequality are a warning (rtd_model_next_warning), an error with RTD_URDF_STRICT.
 *
 * Warnings (the callback, or stderr as "warning: MSG") and the error line name the file, line
 * and element; a table-level finding names the joint ("joint 'j2'") at its line.
 *
 * Memory: everything is allocated by rtd_urdf_load and released by rtd_urdf_free; nothing in
 * between. Not for the real-time path: load once at start-up.
 */
#ifndef RTD_URDF_H
#define RTD_URDF_H

#include <stddef.h>

#include "rtd/model.h"

/* The largest file rtd_urdf_load reads (the largest of example-robot-data's is under 1 MiB). */
#define RTD_URDF_MAX_BYTES (32 << 20)

/* A joint given a value by name: a lock (rad or m) or an armature (kg m^2 or kg). */
typedef struct {
    const char *joint;
    double value;
} rtd_urdf_joint_value_t;

/* rtd_urdf_opts_t.flags */
#define RTD_URDF_STRICT 0x01u         /* warnings (inconsistent inertia, ...) are errors */
#define RTD_URDF_ALLOW_MASSLESS 0x02u /* accept a moving link without mass when links further out have some */
#define RTD_URDF_EXACT_FRAMES 0x04u   /* keep joint frames as the file gives them; by default one
                                       * within 1e-9 of a signed permutation (pi/2 printed to 11
                                       * digits) becomes that permutation, which the algorithms
                                       * apply without multiplying (rtd/model.h, perm) */

typedef struct {
    const char *tip;                         /* the link that carries the tool frame; NULL: the last
                                              * moving link in depth-first order */
    const rtd_urdf_joint_value_t *locks;     /* joints treated as fixed at a value */
    size_t n_locks;
    const rtd_urdf_joint_value_t *armature;  /* rotor inertia reflected to joints (URDF has none) */
    size_t n_armature;
    double coulomb_v;                        /* smoothing velocity of Coulomb friction; 0: 0.01 */
    unsigned flags;                          /* RTD_URDF_* */
    int q_frac;                              /* > 0: also check what a Q(32-q_frac).q_frac build of
                                              * the table loses (rtd/quant.h's rule: a warning past
                                              * 1 %, an error past 25 % or on saturation); 0: no check */
    /* Each warning, one line "FILE:LINE: ELEMENT: REASON" without newline. NULL: to stderr. */
    void (*warn)(void *ctx, const char *msg);
    void *warn_ctx;
} rtd_urdf_opts_t;

/* A loaded robot: owns its model, links and names. */
typedef struct rtd_urdf rtd_urdf_t;

/* Where link i of the model came from (for the generator's comments and messages). */
typedef struct {
    const char *urdf_type;     /* "revolute", "continuous" or "prismatic" */
    const char *const *links;  /* the URDF links this body merges, its own first (depth-first) */
    int n_links;
    int line;                  /* the line of its <joint> */
} rtd_urdf_link_info_t;

/*
 * Read, convert and check one URDF file. On success returns RTD_OK and *out. On a rejection
 * returns an error (RTD_E_URDF for the file's content, RTD_E_ARG for bad options, or the model
 * check's code) with *out NULL and err holding one line "FILE:LINE: ELEMENT: REASON" naming the
 * problem and where it is.
 */
rtd_err_t rtd_urdf_load(const char *path, const rtd_urdf_opts_t *opts, rtd_urdf_t **out, char *err, size_t err_len);

/* The model (valid until rtd_urdf_free). Link i's name is the URDF name of its joint. */
const rtd_model_t *rtd_urdf_model(const rtd_urdf_t *u);

/* The URDF name of the link that carries the tool frame, or NULL when the model has none. */
const char *rtd_urdf_tip(const rtd_urdf_t *u);

/* The robot's name ("" when the file gives none), and the URDF name of the root link. */
const char *rtd_urdf_robot(const rtd_urdf_t *u);
const char *rtd_urdf_base(const rtd_urdf_t *u);

/* Link i's origin in the file, or NULL when i is not a link of the model. */
const rtd_urdf_link_info_t *rtd_urdf_link_info(const rtd_urdf_t *u, int i);

/* The index of the moving joint with this URDF name, or -1. */
int rtd_urdf_joint_index(const rtd_urdf_t *u, const char *joint);

void rtd_urdf_free(rtd_urdf_t *u);

/*
 * Parse a lock list "J[=V],J[=V],..." (a lock without a value fixes the joint at 0) into
 * out[0..max). The names point into `buf`, a writable copy of the list the caller keeps.
 * need_value (armature lists): every entry needs a value, and it must be >= 0. White space
 * around names and values is dropped; an empty list, an empty entry ("a,,b", "a,"), a '='
 * without a value and a joint named twice are errors, never skipped. Returns the count, or -1 with err naming the bad
 * entry (without the option's name: the caller prefixes it).
 */
int rtd_urdf_parse_values(char *buf, rtd_urdf_joint_value_t *out, int max, int need_value, char *err, size_t err_len);

#endif /* RTD_URDF_H */
