/*
 * rtd/inertia.h - inertia tensors of simple bodies, Steiner's theorem, change of frame.
 *
 * Tensors are rtd_sym3_t (matrix entries: off-diagonals are negated products of inertia), in
 * kg m^2. Dimensions follow the lecture's cuboid: w along x, l along y, h along z. Cylinders
 * have their axis along z. Pure functions; any thread.
 */
#ifndef RTD_INERTIA_H
#define RTD_INERTIA_H

#include "rtd/vec.h"

/* About the centre of mass, axes along the edges. */
rtd_sym3_t rtd_inertia_cuboid(rtd_real_t m, rtd_real_t w, rtd_real_t l, rtd_real_t h);
/* About the corner at the origin of a cuboid filling [0,w]x[0,l]x[0,h] (lecture's example). */
rtd_sym3_t rtd_inertia_cuboid_corner(rtd_real_t m, rtd_real_t w, rtd_real_t l, rtd_real_t h);
/* Solid cylinder of radius r and length h, about its centre of mass. */
rtd_sym3_t rtd_inertia_cylinder(rtd_real_t m, rtd_real_t r, rtd_real_t h);
/* The same cylinder about the centre of one end face (the cylinder extends along +z). */
rtd_sym3_t rtd_inertia_cylinder_end(rtd_real_t m, rtd_real_t r, rtd_real_t h);
/* Solid sphere of radius r, about its centre. */
rtd_sym3_t rtd_inertia_sphere(rtd_real_t m, rtd_real_t r);
/* A point mass m, about a point at -r from it (the mass sits at r from the reference point). */
rtd_sym3_t rtd_inertia_point(rtd_real_t m, rtd_vec3_t r);

/* Steiner's theorem (lecture, matrix form): from the tensor about the centre of mass to the
 * tensor about a point A with the centre of mass at r = A u_C from A, axes parallel:
 *   A I = C I + m (r^T r E3 - r r^T)                                                          */
rtd_sym3_t rtd_inertia_steiner_to(const rtd_sym3_t *I_c, rtd_real_t m, rtd_vec3_t r);
/* And back: C I = A I - m (r^T r E3 - r r^T). */
rtd_sym3_t rtd_inertia_steiner_from(const rtd_sym3_t *I_a, rtd_real_t m, rtd_vec3_t r);
/* A tensor given in frame b, in frame a: aRb I bRa. */
rtd_sym3_t rtd_inertia_rotate(const rtd_mat3_t *aRb, const rtd_sym3_t *I_b);

#endif /* RTD_INERTIA_H */
