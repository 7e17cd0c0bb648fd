/*
 * src/core/newton_euler.h - the lecture's recursive Newton-Euler method (inverse dynamics, gravity,
 * bias forces), in the lecture's symbols: omega, omega_dot, v_dot, f, n, tau.
 *
 * A part of dynamics.c (see its header): included by it, after the joint frames, never
 * compiled alone. Static functions only.
 */
#if !defined(RTD_DYNAMICS_PART_)
#error "a part of src/core/dynamics.c: included by it, never alone"
#endif

/* ------------------------------------------------------------------ inverse dynamics */

/* W = skew(omega_dot) + skew(omega)^2: the acceleration of a point r of the body relative to
 * its origin is W r (6 multiplications). */
static HOT_INLINE rtd_mat3_t accel_tensor(const rtd_vec3_t w, const rtd_vec3_t wd)
{
    const rtd_real_t xx = rtd_sq(w.x), yy = rtd_sq(w.y), zz = rtd_sq(w.z);
    const rtd_real_t xy = rtd_mul(w.x, w.y), xz = rtd_mul(w.x, w.z), yz = rtd_mul(w.y, w.z);
    rtd_mat3_t W;
    W.m[0][0] = rtd_neg(rtd_add(yy, zz));
    W.m[1][1] = rtd_neg(rtd_add(xx, zz));
    W.m[2][2] = rtd_neg(rtd_add(xx, yy));
    W.m[0][1] = rtd_sub(xy, wd.z);
    W.m[1][0] = rtd_add(xy, wd.z);
    W.m[0][2] = rtd_add(xz, wd.y);
    W.m[2][0] = rtd_sub(xz, wd.y);
    W.m[1][2] = rtd_sub(yz, wd.x);
    W.m[2][1] = rtd_add(yz, wd.x);
    return W;
}

/* The moment about the origin of the body's inertial forces relative to it,
 * integral of r x (W r) dm = vect(W J - (W J)^T), J the second moment (rtd/model.h): the Euler
 * equation I omega_dot + omega x I omega about the origin in 18 multiplications. */
static HOT_INLINE rtd_vec3_t euler_moment(const rtd_mat3_t *W, const rtd_sym3_t *J)
{
    /* (W J)[a][b] for the six off-diagonal entries */
    const rtd_real_t A01 = rtd_madd(W->m[0][2], J->yz, rtd_madd(W->m[0][1], J->yy, rtd_mul(W->m[0][0], J->xy)));
    const rtd_real_t A10 = rtd_madd(W->m[1][2], J->xz, rtd_madd(W->m[1][1], J->xy, rtd_mul(W->m[1][0], J->xx)));
    const rtd_real_t A02 = rtd_madd(W->m[0][2], J->zz, rtd_madd(W->m[0][1], J->yz, rtd_mul(W->m[0][0], J->xz)));
    const rtd_real_t A20 = rtd_madd(W->m[2][2], J->xz, rtd_madd(W->m[2][1], J->xy, rtd_mul(W->m[2][0], J->xx)));
    const rtd_real_t A12 = rtd_madd(W->m[1][2], J->zz, rtd_madd(W->m[1][1], J->yz, rtd_mul(W->m[1][0], J->xz)));
    const rtd_real_t A21 = rtd_madd(W->m[2][2], J->yz, rtd_madd(W->m[2][1], J->yy, rtd_mul(W->m[2][0], J->xy)));
    return rtd_v3(rtd_sub(A21, A12), rtd_sub(A02, A20), rtd_sub(A10, A01));
}

/*
 * In fixed point and single precision the Newton-Euler equations are taken at the centre of
 * mass, the lecture's form: J about the origin holds m c c^T, large beside the inertia about
 * the centre, and vect(W J - (W J)^T) subtracts nearly equal products. Measured (`make
 * accuracy`), Q16.16 worst torque error in LSB of the MIT field: 0.0762 against 0.0233 on the
 * double pendulum, 0.0654 against 0.0348 on the 2-link arm, for 6 more multiplications a link;
 * f32 torque RMS up to 20 % larger about the origin (double pendulum joint 2), for 66 more
 * instructions on the Cortex-M4F (UR5 RNEA 2,782 -> 2,854). At rest the moment is c x (m a)
 * too: in fixed point h = m c is as coarse as c but multiplies a alone, not m a, which costs
 * light links (double pendulum, 0.3 kg: gravity error 5x). Double precision keeps the origin
 * form and its folded constants.
 */
#if defined(RTD_SCALAR_Q16) || defined(RTD_SCALAR_F32)
#define EULER_AT_COM 1
#else
#define EULER_AT_COM 0
#endif

/*
 * The RNEA proper: the lecture's "Newton-Euler Method: Algorithm for Calculation of Torques",
 * its two iterations as two functions, eq. (8.1) term by term with qd or qdd zero. has_qd /
 * has_qdd are constants at every call site, so the compiler keeps one specialised copy each for
 * rnea, bias and gravity. The joint sines and cosines are in ws (joint_trig) before the call.
 *
 * The lecture numbers the joints from the base, joint i+1 turning about z of frame i. Here link
 * i's own frame carries its joint's axis (its z after E Rz(q): Craig's convention), so the
 * lecture's ^{i+1}_i R (. + qd e_z) becomes R^T (.) + qd e_z, the same quantity.
 */

/*
 * Step 1, the outer iteration: velocities and accelerations from the base outward, then each
 * link's own inertial force and moment. Per link i, parent j, all in link coordinates:
 *   (NE1) omega_i     = R^T omega_j + qd e_z
 *   (NE2) omega_dot_i = R^T omega_dot_j + (R^T omega_j) x qd e_z + qdd e_z       (from eq. 8.2)
 *   (NE3) v_dot_i     = R^T (v_dot_j + W_j p_i)    (+ 2 omega x qd e_z + qdd e_z when it slides)
 *   (NE4) f_i         = m v_dot_i + W_i h                  (Newton, f_C = m v_dot_C, about the origin)
 *   (NE5) n_i         = vect(W_i J - (W_i J)^T) + h x v_dot_i    (Euler, n_C = I omega_dot + omega x I omega)
 * with W = skew(omega_dot) + skew(omega)^2 (W p = omega_dot x p + omega x (omega x p), the
 * lecture's terms of v_dot), h = m c and J the link's derived constants: the centre-of-mass form
 * of the lecture, f = m (v_dot + W c), n = I_c omega_dot + omega x I_c omega + c x f, regrouped
 * about the origin so that the table's constants are used as they stand (Balafoutis). Gravity
 * enters once, as an upward acceleration of the base (0 v_dot_0 = g'). ws->f and ws->n hold
 * (NE4), (NE5) plus any external wrench.
 */
static HOT_INLINE void ne_outward(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
                                  const rtd_real_t *qdd, const rtd_wrench_t *f_ext, const int has_qd, const int has_qdd)
{
    const int n = model->n;
    const int moving = has_qd || has_qdd;
    const rtd_vec3_t v_dot_base = rtd_v3_neg(model->gravity);

    UNROLL for (int i = 0; i < n; i++) {
        const rtd_link_t *L = &model->links[i];
        const rtd_real_t c = ws->cos_q[i], s = ws->sin_q[i];
        const rtd_vec3_t p = joint_origin(L, q[i]);
        const int j = L->parent;

        rtd_vec3_t a_p = v_dot_base; /* acceleration of this origin as a point of the parent */
        rtd_vec3_t omega_p = rtd_v3_zero(), omega_dot = rtd_v3_zero();
        if (j >= 0) {
            a_p = ws->v_dot[j];
            if (moving) {
                a_p = rtd_v3_add(a_p, rtd_m3_mul_v(&ws->W[j], p));
                omega_p = to_link(L, c, s, ws->omega[j]);
                omega_dot = to_link(L, c, s, ws->omega_dot[j]);
            }
        }
        rtd_vec3_t v_dot = to_link(L, c, s, a_p); /* (NE3) */
        rtd_vec3_t omega = omega_p;
        if (L->type == RTD_JOINT_REVOLUTE) {
            if (has_qd) { /* (NE1), (NE2) */
                omega.z = rtd_add(omega.z, qd[i]);
                omega_dot = rtd_v3_add(omega_dot, rtd_v3_cross_z(omega_p, qd[i]));
            }
            if (has_qdd) {
                omega_dot.z = rtd_add(omega_dot.z, qdd[i]);
            }
        } else {
            if (has_qd) { /* Coriolis term of the sliding joint: 2 omega x (d_dot e_z) */
                v_dot = rtd_v3_add(v_dot, rtd_v3_cross_z(omega_p, rtd_add(qd[i], qd[i])));
            }
            if (has_qdd) {
                v_dot.z = rtd_add(v_dot.z, qdd[i]);
            }
        }
        ws->v_dot[i] = v_dot;

        /* (NE4), (NE5): the Newton and Euler equations about the origin. */
        rtd_vec3_t f_i = rtd_v3_scale(v_dot, L->mass);
        rtd_vec3_t n_i = EULER_AT_COM ? rtd_v3_cross(L->com, f_i) : rtd_v3_cross(L->h, v_dot);
        if (moving) {
            ws->omega[i] = omega;
            ws->omega_dot[i] = omega_dot;
            ws->W[i] = accel_tensor(omega, omega_dot);
            if (EULER_AT_COM) { /* f = m (v_dot + W c), n = I_c omega_dot + omega x I_c omega + c x f */
                f_i = rtd_v3_scale(rtd_v3_add(v_dot, rtd_m3_mul_v(&ws->W[i], L->com)), L->mass);
                n_i = rtd_v3_add(rtd_v3_add(rtd_s3_mul_v(&L->inertia, omega_dot),
                                            rtd_v3_cross(omega, rtd_s3_mul_v(&L->inertia, omega))),
                                 rtd_v3_cross(L->com, f_i));
            } else {
                f_i = rtd_v3_add(f_i, rtd_m3_mul_v(&ws->W[i], L->h));
                n_i = rtd_v3_add(n_i, euler_moment(&ws->W[i], &L->J));
            }
        }
        if (f_ext) {
            f_i = rtd_v3_add(f_i, f_ext[i].f);
            n_i = rtd_v3_add(n_i, f_ext[i].n);
        }
        ws->f[i] = f_i;
        ws->n[i] = n_i;
    }
}

/*
 * Step 2, the inner iteration: forces and torques from the outermost links to the base, each
 * link's joint torque the component along its axis:
 *   (NE6) f_j += R f_i
 *   (NE7) n_j += R n_i + p_i x R f_i
 *   (NE8) tau_i = n_i . e_z (f_i . e_z for a slide) + armature qdd
 * The lecture's u_C x f_C term is in (NE5) already: n_i is taken about the origin.
 */
static HOT_INLINE void ne_inward(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qdd,
                                 const int has_qdd, rtd_real_t *tau)
{
    UNROLL for (int i = model->n - 1; i >= 0; i--) {
        const rtd_link_t *L = &model->links[i];
        const rtd_vec3_t f_i = ws->f[i], n_i = ws->n[i]; /* read before tau[i] is stored */
        rtd_real_t tau_i = L->type == RTD_JOINT_REVOLUTE ? n_i.z : f_i.z; /* (NE8) */
        if (has_qdd) {
            tau_i = rtd_madd(L->armature, qdd[i], tau_i);
        }
        tau[i] = tau_i;
        const int j = L->parent;
        if (j >= 0) { /* (NE6), (NE7) */
            const rtd_real_t c = ws->cos_q[i], s = ws->sin_q[i];
            const rtd_vec3_t Rf = to_parent(L, c, s, f_i);
            ws->f[j] = rtd_v3_add(ws->f[j], Rf);
            ws->n[j] = rtd_v3_add(ws->n[j], rtd_v3_add(to_parent(L, c, s, n_i), rtd_v3_cross(joint_origin(L, q[i]), Rf)));
        }
    }
}

/*
 * rnea_impl is forced inline into its callers (one copy specialised for each has_qd, has_qdd)
 * where that measurably pays: floating point with a fused multiply-add. Measured (exact
 * instruction counts under QEMU, `make mcu`; UR5): on the Cortex-M4F in f32 RNEA 2,860 forced
 * against 2,991 left to the compiler, dynamics.o 13,952 against 9,380 bytes of text; on x86-64
 * (arm5, `make bench`, quiet runs) about 4 % faster. In fixed point and soft float one copy is
 * as fast or faster and a third smaller: M4F Q16.16 RNEA 16,355 against 16,002 instructions,
 * 75,012 against 47,012 bytes; M0 Q16.16 36,749 against 36,578, 17,946 against 10,810 bytes;
 * M0 soft float 103,903 against 103,861, 18,938 against 12,346 bytes.
 */
#if (defined(__FMA__) || defined(__ARM_FEATURE_FMA)) && !defined(RTD_SCALAR_Q16)
#define RNEA_INLINE HOT_INLINE
#else
#define RNEA_INLINE
#endif
static RNEA_INLINE void rnea_impl(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q,
                                 const rtd_real_t *qd, const rtd_real_t *qdd, const rtd_wrench_t *f_ext,
                                 const int has_qd, const int has_qdd, rtd_real_t *tau)
{
    ne_outward(model, ws, q, qd, qdd, f_ext, has_qd, has_qdd);
    ne_inward(model, ws, q, qdd, has_qdd, tau);
}

static void add_friction(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *qd, rtd_real_t *tau)
{
    friction(model, qd, ws->tmp);
    UNROLL for (int i = 0; i < model->n; i++) {
        tau[i] = rtd_add(tau[i], ws->tmp[i]);
    }
}

/* rtd_rnea on joint sines and cosines already in ws. */
static void rnea_trig_done(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
                           const rtd_real_t *qdd, const rtd_wrench_t *f_ext, const unsigned flags, rtd_real_t *tau)
{
    if (qd && qdd) {
        rnea_impl(model, ws, q, qd, qdd, f_ext, 1, 1, tau);
    } else if (qd) {
        rnea_impl(model, ws, q, qd, qdd, f_ext, 1, 0, tau);
    } else if (qdd) {
        rnea_impl(model, ws, q, qd, qdd, f_ext, 0, 1, tau);
    } else {
        rnea_impl(model, ws, q, qd, qdd, f_ext, 0, 0, tau);
    }
    if (qd && (flags & RTD_DYN_FRICTION)) {
        add_friction(model, ws, qd, tau);
    }
}

static inline void inverse_dynamics(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
              const rtd_real_t *qdd, const rtd_wrench_t *f_ext, const unsigned flags, rtd_real_t *tau)
{
    joint_trig(model, ws, q);
    rnea_trig_done(model, ws, q, qd, qdd, f_ext, flags, tau);
}

/* Fold composite body i into its parent j: its mass, and its first moment turned into the
 * parent's coordinates (Rh = R h_i') and taken about the parent's origin (+ m_i' p_i). The
 * composite bodies of gravity and of the mass matrix. */
static HOT_INLINE void fold_mass(rtd_ws_t *ws, const int i, const int j, const rtd_vec3_t Rh, const rtd_vec3_t p)
{
    ws->hc[j] = rtd_v3_add(ws->hc[j], rtd_v3_axpy(Rh, ws->mc[i], p));
    ws->mc[j] = rtd_add(ws->mc[j], ws->mc[i]);
}

/*
 * g(q) by composite bodies. At rest the RNEA's forces are gravity's alone: every link's upward
 * acceleration a is the base's turned into its coordinates, so the force and moment that joint
 * i carries are those of the whole subtree i under a: f_i = m_i' a_i and n_i = h_i' x a_i, with
 * m_i' and h_i' the subtree's mass and first moment about link i's origin (the same sums as the
 * mass matrix's composite bodies). tau_i = (h_i' x a_i) . e_z, or m_i' a_i . e_z for a slide:
 * one rotation a link forward, one back, against the RNEA's three.
 *
 * Fixed point takes the RNEA at rest instead, the moments at the centres of mass (EULER_AT_COM):
 * the subtree's first moment h' is as coarse as a lever arm but multiplies a alone, and
 * the torque inherits its absolute rounding times 9.81 (Q16.16, double pendulum: gravity's
 * RMS error 6.9e-5 N m against 1.4e-5).
 */
#if defined(RTD_SCALAR_Q16)
#define GRAVITY_BY_RNEA 1
#else
#define GRAVITY_BY_RNEA 0
#endif
static inline void gravity_torques(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *g)
{
    const int n = model->n;
    joint_trig(model, ws, q);
    if (GRAVITY_BY_RNEA) {
        rnea_trig_done(model, ws, q, 0, 0, 0, 0, g);
        return;
    }
    UNROLL for (int i = 0; i < n; i++) { /* a_i (in ws->v_dot), and the subtree sums' start */
        const rtd_link_t *L = &model->links[i];
        const int j = L->parent;
        const rtd_vec3_t a_p = j >= 0 ? ws->v_dot[j] : rtd_v3_neg(model->gravity);
        ws->v_dot[i] = to_link(L, ws->cos_q[i], ws->sin_q[i], a_p);
        ws->mc[i] = L->mass;
        ws->hc[i] = L->h;
    }
    UNROLL for (int i = n - 1; i >= 0; i--) {
        const rtd_link_t *L = &model->links[i];
        const rtd_vec3_t a = ws->v_dot[i], h = ws->hc[i];
        g[i] = L->type == RTD_JOINT_REVOLUTE ? rtd_mdiff(h.x, a.y, h.y, a.x) : rtd_mul(ws->mc[i], a.z);
        const int j = L->parent;
        if (j >= 0) { /* fold subtree i into its parent: h_j' += R h_i' + m_i' p_i */
            fold_mass(ws, i, j, to_parent(L, ws->cos_q[i], ws->sin_q[i], h), joint_origin(L, q[i]));
        }
    }
}

static inline void bias_forces(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
              const unsigned flags, rtd_real_t *h)
{
    inverse_dynamics(model, ws, q, qd, 0, 0, flags, h);
}
