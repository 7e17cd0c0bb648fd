/*
 * src/core/kinematics.h - link poses, Jacobians and energy.
 *
 * A part of dynamics.c (see its header): included by it, after the joint frames, never
 * compiled alone. Static functions only.
 */
#if !defined(RTD_DYNAMICS_PART_)
#error "a part of src/core/dynamics.c: included by it, never alone"
#endif

/* ------------------------------------------------------------------ kinematics and energy */

static inline void link_poses(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_pose_t *tool)
{
    joint_trig(model, ws, q);
    UNROLL for (int i = 0; i < model->n; i++) {
        const rtd_link_t *L = &model->links[i];
        const rtd_real_t c = ws->cos_q[i], s = ws->sin_q[i];
        const rtd_vec3_t p = joint_origin(L, q[i]);
        const int j = L->parent;
        if (j < 0) {
            ws->X0[i].R = joint_rotation(L, c, s);
            ws->X0[i].p = p;
        } else {
            ws->X0[i].R = compose(&ws->X0[j].R, L, c, s);
            ws->X0[i].p = rtd_v3_add(ws->X0[j].p, rtd_m3_mul_v(&ws->X0[j].R, p));
        }
    }
    if (tool) {
        if (model->tool_link >= 0) {
            const rtd_pose_t *X = &ws->X0[model->tool_link];
            tool->R = rtd_m3_mul(&X->R, &model->tool_R);
            tool->p = rtd_v3_add(X->p, rtd_m3_mul_v(&X->R, model->tool_p));
        } else {
            *tool = ws->X0[model->n - 1];
        }
    }
}

static inline void point_jacobian(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const int k,
                        const rtd_vec3_t point, rtd_real_t *J)
{
    const int n = model->n;
    link_poses(model, ws, q, 0);
    for (int r = 0; r < 6 * n; r++) {
        J[r] = rtd_zero();
    }
    const rtd_vec3_t P = rtd_v3_add(ws->X0[k].p, rtd_m3_mul_v(&ws->X0[k].R, point));
    for (int j = k; j >= 0; j = model->links[j].parent) {
        const rtd_vec3_t z = rtd_m3_col(&ws->X0[j].R, 2);
        rtd_vec3_t lin = z, ang = rtd_v3_zero();
        if (model->links[j].type == RTD_JOINT_REVOLUTE) {
            lin = rtd_v3_cross(z, rtd_v3_sub(P, ws->X0[j].p));
            ang = z;
        }
        J[0 * n + j] = lin.x;
        J[1 * n + j] = lin.y;
        J[2 * n + j] = lin.z;
        J[3 * n + j] = ang.x;
        J[4 * n + j] = ang.y;
        J[5 * n + j] = ang.z;
    }
}

static inline void tool_jacobian(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *J)
{
    if (model->tool_link >= 0) {
        point_jacobian(model, ws, q, model->tool_link, model->tool_p, J);
    } else {
        point_jacobian(model, ws, q, model->n - 1, rtd_v3_zero(), J);
    }
}

static inline rtd_real_t kinetic_energy(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd)
{
    /* Velocity pass; ws->v_dot holds the origin's velocity v here, not an acceleration. */
    joint_trig(model, ws, q);
    rtd_real_t twice_T = rtd_zero();
    UNROLL for (int i = 0; i < model->n; i++) {
        const rtd_link_t *L = &model->links[i];
        const rtd_real_t c = ws->cos_q[i], s = ws->sin_q[i];
        const rtd_vec3_t p = joint_origin(L, q[i]);
        const int j = L->parent;
        rtd_vec3_t omega = rtd_v3_zero(), v = rtd_v3_zero();
        if (j >= 0) {
            omega = to_link(L, c, s, ws->omega[j]);
            v = to_link(L, c, s, rtd_v3_add(ws->v_dot[j], rtd_v3_cross(ws->omega[j], p)));
        }
        if (L->type == RTD_JOINT_REVOLUTE) {
            omega.z = rtd_add(omega.z, qd[i]);
        } else {
            v.z = rtd_add(v.z, qd[i]);
        }
        ws->omega[i] = omega;
        ws->v_dot[i] = v;
        const rtd_vec3_t v_c = rtd_v3_add(v, rtd_v3_cross(omega, L->com));
        twice_T = rtd_add(twice_T, rtd_mul(L->mass, rtd_v3_dot(v_c, v_c)));
        twice_T = rtd_add(twice_T, rtd_v3_dot(omega, rtd_s3_mul_v(&L->inertia, omega)));
        twice_T = rtd_add(twice_T, rtd_mul(L->armature, rtd_sq(qd[i])));
    }
    return rtd_mul(RTD_K(0.5), twice_T);
}

static inline rtd_real_t potential_energy(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q)
{
    link_poses(model, ws, q, 0);
    rtd_real_t V = rtd_zero();
    UNROLL for (int i = 0; i < model->n; i++) {
        const rtd_pose_t *X = &ws->X0[i];
        const rtd_vec3_t c0 = rtd_v3_add(X->p, rtd_m3_mul_v(&X->R, model->links[i].com));
        V = rtd_sub(V, rtd_mul(model->links[i].mass, rtd_v3_dot(model->gravity, c0)));
    }
    return V;
}
