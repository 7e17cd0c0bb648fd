/*
 * Random link tables for the oracle tests: random fixed rotations and offsets, random full
 * inertias that obey the triangle inequality, random armature and friction, about 30 %
 * prismatic joints, limits of +-3 rad (+-0.2 m). Drawn from rtd_test_uniform, so a seed
 * replays the same tables.
 */
#ifndef RTD_TEST_RANDOM_MODEL_H
#define RTD_TEST_RANDOM_MODEL_H

#include "rtd/model.h"

/* n links into links[0..n-1] and the model *m pointing at them. shape: 0 random tree, 1 chain,
 * 2 star on link 0, 3 several roots. */
/* A rotation from a random unit quaternion (uniform over rotations). */
void rtd_test_random_rotation(double Rm[3][3]);

void rtd_test_random_model(rtd_model_t *m, rtd_link_t *links, int n, int shape);

#endif
