/* Inertia helpers: the lecture's cuboid example and Steiner's theorem (matrix form). */
#include "rtd/inertia.h"

static rtd_sym3_t diag(rtd_real_t xx, rtd_real_t yy, rtd_real_t zz)
{
    rtd_sym3_t I = rtd_s3_zero();
    I.xx = xx;
    I.yy = yy;
    I.zz = zz;
    return I;
}

rtd_sym3_t rtd_inertia_cuboid(const rtd_real_t m, const rtd_real_t w, const rtd_real_t l, const rtd_real_t h)
{
    const rtd_real_t k = rtd_div(m, RTD_K(12.0));
    return diag(rtd_mul(k, rtd_add(rtd_sq(l), rtd_sq(h))), rtd_mul(k, rtd_add(rtd_sq(w), rtd_sq(h))),
                rtd_mul(k, rtd_add(rtd_sq(l), rtd_sq(w))));
}

rtd_sym3_t rtd_inertia_cuboid_corner(const rtd_real_t m, const rtd_real_t w, const rtd_real_t l, const rtd_real_t h)
{
    const rtd_sym3_t I_c = rtd_inertia_cuboid(m, w, l, h);
    const rtd_real_t half = RTD_K(0.5);
    return rtd_inertia_steiner_to(&I_c, m, rtd_v3(rtd_mul(half, w), rtd_mul(half, l), rtd_mul(half, h)));
}

rtd_sym3_t rtd_inertia_cylinder(const rtd_real_t m, const rtd_real_t r, const rtd_real_t h)
{
    const rtd_real_t radial = rtd_mul(rtd_div(m, RTD_K(12.0)), rtd_add(rtd_mul(RTD_K(3.0), rtd_sq(r)), rtd_sq(h)));
    return diag(radial, radial, rtd_mul(rtd_mul(RTD_K(0.5), m), rtd_sq(r)));
}

rtd_sym3_t rtd_inertia_cylinder_end(const rtd_real_t m, const rtd_real_t r, const rtd_real_t h)
{
    const rtd_sym3_t I_c = rtd_inertia_cylinder(m, r, h);
    return rtd_inertia_steiner_to(&I_c, m, rtd_v3(rtd_zero(), rtd_zero(), rtd_mul(RTD_K(0.5), h)));
}

rtd_sym3_t rtd_inertia_sphere(const rtd_real_t m, const rtd_real_t r)
{
    const rtd_real_t k = rtd_mul(rtd_mul(RTD_K(0.4), m), rtd_sq(r));
    return diag(k, k, k);
}

rtd_sym3_t rtd_inertia_point(const rtd_real_t m, const rtd_vec3_t r) { return rtd_s3_steiner(m, r); }

rtd_sym3_t rtd_inertia_steiner_to(const rtd_sym3_t *I_c, const rtd_real_t m, const rtd_vec3_t r)
{
    const rtd_sym3_t S = rtd_s3_steiner(m, r);
    return rtd_s3_add(I_c, &S);
}

rtd_sym3_t rtd_inertia_steiner_from(const rtd_sym3_t *I_a, const rtd_real_t m, const rtd_vec3_t r)
{
    const rtd_sym3_t S = rtd_s3_steiner(rtd_neg(m), r);
    return rtd_s3_add(I_a, &S);
}

rtd_sym3_t rtd_inertia_rotate(const rtd_mat3_t *aRb, const rtd_sym3_t *I_b) { return rtd_s3_rotate(aRb, I_b); }
