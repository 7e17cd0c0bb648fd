/*
 * rtd/vec.h - 3-vectors, rotations and symmetric 3x3 tensors over rtd_real_t.
 *
 * Choice: the core works with 3-vectors and 3x3 rotations, the formulation of the lecture's
 * Newton-Euler iterations, not with 6-D spatial vectors. A spatial transform applied to a motion
 * costs 24 multiplications done as "rotate, then cross with a translation"; written out in
 * 3-vectors the same work is visible, needs no 6x6 storage, and the joint's rotation about z can
 * be applied in 4 multiplications (rtd_rz_*).
 *
 * Conventions: rtd_mat3_t is row-major, m[r][c]. A rotation aRb maps coordinates in frame b to
 * frame a: x_a = aRb x_b. rtd_sym3_t stores the six distinct entries of a symmetric tensor
 * exactly as they stand in the matrix (xx, yy, zz, xy, xz, yz), the URDF convention: an inertia
 * tensor's off-diagonal entries are the negated products of inertia.
 *
 * Every function is inline, pure, allocation-free, and safe from any thread.
 */
#ifndef RTD_VEC_H
#define RTD_VEC_H

#include "rtd/real.h"

typedef struct { rtd_real_t x, y, z; } rtd_vec3_t;
typedef struct { rtd_real_t m[3][3]; } rtd_mat3_t;
typedef struct { rtd_real_t xx, yy, zz, xy, xz, yz; } rtd_sym3_t;

/* Initialisers for static tables. */
#define RTD_VEC3(a, b, c) { RTD_C(a), RTD_C(b), RTD_C(c) }
#define RTD_MAT3(a, b, c, d, e, f, g, h, i) \
    { { { RTD_C(a), RTD_C(b), RTD_C(c) }, { RTD_C(d), RTD_C(e), RTD_C(f) }, { RTD_C(g), RTD_C(h), RTD_C(i) } } }
#define RTD_MAT3_IDENTITY RTD_MAT3(1, 0, 0, 0, 1, 0, 0, 0, 1)
#define RTD_SYM3(xx, yy, zz, xy, xz, yz) { RTD_C(xx), RTD_C(yy), RTD_C(zz), RTD_C(xy), RTD_C(xz), RTD_C(yz) }

static inline rtd_vec3_t rtd_v3(rtd_real_t x, rtd_real_t y, rtd_real_t z)
{
    rtd_vec3_t r;
    r.x = x;
    r.y = y;
    r.z = z;
    return r;
}
static inline rtd_vec3_t rtd_v3_zero(void) { return rtd_v3(rtd_zero(), rtd_zero(), rtd_zero()); }
static inline rtd_vec3_t rtd_v3_add(rtd_vec3_t a, rtd_vec3_t b)
{
    return rtd_v3(rtd_add(a.x, b.x), rtd_add(a.y, b.y), rtd_add(a.z, b.z));
}
static inline rtd_vec3_t rtd_v3_sub(rtd_vec3_t a, rtd_vec3_t b)
{
    return rtd_v3(rtd_sub(a.x, b.x), rtd_sub(a.y, b.y), rtd_sub(a.z, b.z));
}
static inline rtd_vec3_t rtd_v3_neg(rtd_vec3_t a) { return rtd_v3(rtd_neg(a.x), rtd_neg(a.y), rtd_neg(a.z)); }
static inline rtd_vec3_t rtd_v3_scale(rtd_vec3_t a, rtd_real_t s)
{
    return rtd_v3(rtd_mul(a.x, s), rtd_mul(a.y, s), rtd_mul(a.z, s));
}
/* a + s b */
static inline rtd_vec3_t rtd_v3_axpy(rtd_vec3_t a, rtd_real_t s, rtd_vec3_t b)
{
    return rtd_v3(rtd_madd(s, b.x, a.x), rtd_madd(s, b.y, a.y), rtd_madd(s, b.z, a.z));
}
static inline rtd_real_t rtd_v3_dot(rtd_vec3_t a, rtd_vec3_t b)
{
    return rtd_madd(a.z, b.z, rtd_madd(a.y, b.y, rtd_mul(a.x, b.x)));
}
static inline rtd_vec3_t rtd_v3_cross(rtd_vec3_t a, rtd_vec3_t b)
{
    return rtd_v3(rtd_mdiff(a.y, b.z, a.z, b.y), rtd_mdiff(a.z, b.x, a.x, b.z), rtd_mdiff(a.x, b.y, a.y, b.x));
}
/* a x (b x c) is used as omega x (omega x r): one name for the centripetal term. */
static inline rtd_vec3_t rtd_v3_cross2(rtd_vec3_t a, rtd_vec3_t r) { return rtd_v3_cross(a, rtd_v3_cross(a, r)); }
/* a x (s e_z) = s (a.y, -a.x, 0): the cross with a joint axis, 2 multiplications. */
static inline rtd_vec3_t rtd_v3_cross_z(rtd_vec3_t a, rtd_real_t s)
{
    return rtd_v3(rtd_mul(a.y, s), rtd_neg(rtd_mul(a.x, s)), rtd_zero());
}

static inline rtd_vec3_t rtd_m3_mul_v(const rtd_mat3_t *R, rtd_vec3_t v)
{
    return rtd_v3(rtd_madd(R->m[0][2], v.z, rtd_madd(R->m[0][1], v.y, rtd_mul(R->m[0][0], v.x))),
                  rtd_madd(R->m[1][2], v.z, rtd_madd(R->m[1][1], v.y, rtd_mul(R->m[1][0], v.x))),
                  rtd_madd(R->m[2][2], v.z, rtd_madd(R->m[2][1], v.y, rtd_mul(R->m[2][0], v.x))));
}
/* R^T v */
static inline rtd_vec3_t rtd_m3_tmul_v(const rtd_mat3_t *R, rtd_vec3_t v)
{
    return rtd_v3(rtd_madd(R->m[2][0], v.z, rtd_madd(R->m[1][0], v.y, rtd_mul(R->m[0][0], v.x))),
                  rtd_madd(R->m[2][1], v.z, rtd_madd(R->m[1][1], v.y, rtd_mul(R->m[0][1], v.x))),
                  rtd_madd(R->m[2][2], v.z, rtd_madd(R->m[1][2], v.y, rtd_mul(R->m[0][2], v.x))));
}
/* Row r of A B. The 3x3 products are written out, not looped: gcc -O3 vectorised the loop of
 * three rows as two lanes and a remainder, which hid the table's zeros from the kernels and made
 * their kinematics slower than the general code (`make bench-compare`, kernels' fk against
 * Pinocchio's: xArm7 0.43 -> 0.15, Panda 0.28 -> 0.14, UR5 0.21 -> 0.11-0.14). */
static inline void rtd_m3_mul_row_(const rtd_real_t a[3], const rtd_mat3_t *B, rtd_real_t c[3])
{
    c[0] = rtd_madd(a[2], B->m[2][0], rtd_madd(a[1], B->m[1][0], rtd_mul(a[0], B->m[0][0])));
    c[1] = rtd_madd(a[2], B->m[2][1], rtd_madd(a[1], B->m[1][1], rtd_mul(a[0], B->m[0][1])));
    c[2] = rtd_madd(a[2], B->m[2][2], rtd_madd(a[1], B->m[1][2], rtd_mul(a[0], B->m[0][2])));
}
static inline rtd_mat3_t rtd_m3_mul(const rtd_mat3_t *A, const rtd_mat3_t *B)
{
    rtd_mat3_t C;
    rtd_m3_mul_row_(A->m[0], B, C.m[0]);
    rtd_m3_mul_row_(A->m[1], B, C.m[1]);
    rtd_m3_mul_row_(A->m[2], B, C.m[2]);
    return C;
}
static inline rtd_mat3_t rtd_m3_transpose(const rtd_mat3_t *A)
{
    rtd_mat3_t T;
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) {
            T.m[r][c] = A->m[c][r];
        }
    }
    return T;
}
static inline rtd_mat3_t rtd_m3_identity(void)
{
    rtd_mat3_t I;
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) {
            I.m[r][c] = r == c ? rtd_one() : rtd_zero();
        }
    }
    return I;
}
static inline rtd_vec3_t rtd_m3_col(const rtd_mat3_t *R, int c) { return rtd_v3(R->m[0][c], R->m[1][c], R->m[2][c]); }

/* A Rz(theta) with c = cos theta, s = sin theta: 12 multiplications instead of 27. */
static inline rtd_mat3_t rtd_m3_mul_rz(const rtd_mat3_t *A, rtd_real_t c, rtd_real_t s)
{
    rtd_mat3_t C;
    C.m[0][0] = rtd_madd(A->m[0][1], s, rtd_mul(A->m[0][0], c));
    C.m[0][1] = rtd_mdiff(A->m[0][1], c, A->m[0][0], s);
    C.m[0][2] = A->m[0][2];
    C.m[1][0] = rtd_madd(A->m[1][1], s, rtd_mul(A->m[1][0], c));
    C.m[1][1] = rtd_mdiff(A->m[1][1], c, A->m[1][0], s);
    C.m[1][2] = A->m[1][2];
    C.m[2][0] = rtd_madd(A->m[2][1], s, rtd_mul(A->m[2][0], c));
    C.m[2][1] = rtd_mdiff(A->m[2][1], c, A->m[2][0], s);
    C.m[2][2] = A->m[2][2];
    return C;
}
/* Rz(theta) v */
static inline rtd_vec3_t rtd_rz_mul_v(rtd_real_t c, rtd_real_t s, rtd_vec3_t v)
{
    return rtd_v3(rtd_mdiff(c, v.x, s, v.y), rtd_madd(s, v.x, rtd_mul(c, v.y)), v.z);
}
/* Rz(theta)^T v */
static inline rtd_vec3_t rtd_rz_tmul_v(rtd_real_t c, rtd_real_t s, rtd_vec3_t v)
{
    return rtd_v3(rtd_madd(s, v.y, rtd_mul(c, v.x)), rtd_mdiff(c, v.y, s, v.x), v.z);
}

static inline rtd_vec3_t rtd_s3_mul_v(const rtd_sym3_t *I, rtd_vec3_t w)
{
    return rtd_v3(rtd_madd(I->xz, w.z, rtd_madd(I->xy, w.y, rtd_mul(I->xx, w.x))),
                  rtd_madd(I->yz, w.z, rtd_madd(I->yy, w.y, rtd_mul(I->xy, w.x))),
                  rtd_madd(I->zz, w.z, rtd_madd(I->yz, w.y, rtd_mul(I->xz, w.x))));
}
static inline rtd_sym3_t rtd_s3_add(const rtd_sym3_t *A, const rtd_sym3_t *B)
{
    rtd_sym3_t C;
    C.xx = rtd_add(A->xx, B->xx);
    C.yy = rtd_add(A->yy, B->yy);
    C.zz = rtd_add(A->zz, B->zz);
    C.xy = rtd_add(A->xy, B->xy);
    C.xz = rtd_add(A->xz, B->xz);
    C.yz = rtd_add(A->yz, B->yz);
    return C;
}
static inline rtd_sym3_t rtd_s3_zero(void)
{
    rtd_sym3_t Z;
    Z.xx = Z.yy = Z.zz = Z.xy = Z.xz = Z.yz = rtd_zero();
    return Z;
}
/* Steiner term for a mass m at r: m (r.r E - r r^T), the lecture's matrix form. */
static inline rtd_sym3_t rtd_s3_steiner(rtd_real_t m, rtd_vec3_t r)
{
    rtd_sym3_t S;
    const rtd_real_t xx = rtd_sq(r.x), yy = rtd_sq(r.y), zz = rtd_sq(r.z);
    S.xx = rtd_mul(m, rtd_add(yy, zz));
    S.yy = rtd_mul(m, rtd_add(xx, zz));
    S.zz = rtd_mul(m, rtd_add(xx, yy));
    S.xy = rtd_neg(rtd_mul(m, rtd_mul(r.x, r.y)));
    S.xz = rtd_neg(rtd_mul(m, rtd_mul(r.x, r.z)));
    S.yz = rtd_neg(rtd_mul(m, rtd_mul(r.y, r.z)));
    return S;
}
/* R I R^T: a tensor given in frame b, expressed in frame a (R = aRb). */
static inline rtd_sym3_t rtd_s3_rotate(const rtd_mat3_t *R, const rtd_sym3_t *I)
{
    /* I R^T by columns, written out (not looped: see rtd_m3_mul) */
    const rtd_vec3_t c[3] = { rtd_s3_mul_v(I, rtd_v3(R->m[0][0], R->m[0][1], R->m[0][2])),
                              rtd_s3_mul_v(I, rtd_v3(R->m[1][0], R->m[1][1], R->m[1][2])),
                              rtd_s3_mul_v(I, rtd_v3(R->m[2][0], R->m[2][1], R->m[2][2])) };
    rtd_sym3_t J;
    J.xx = rtd_v3_dot(rtd_v3(R->m[0][0], R->m[0][1], R->m[0][2]), c[0]);
    J.yy = rtd_v3_dot(rtd_v3(R->m[1][0], R->m[1][1], R->m[1][2]), c[1]);
    J.zz = rtd_v3_dot(rtd_v3(R->m[2][0], R->m[2][1], R->m[2][2]), c[2]);
    J.xy = rtd_v3_dot(rtd_v3(R->m[0][0], R->m[0][1], R->m[0][2]), c[1]);
    J.xz = rtd_v3_dot(rtd_v3(R->m[0][0], R->m[0][1], R->m[0][2]), c[2]);
    J.yz = rtd_v3_dot(rtd_v3(R->m[1][0], R->m[1][1], R->m[1][2]), c[2]);
    return J;
}

#endif /* RTD_VEC_H */
