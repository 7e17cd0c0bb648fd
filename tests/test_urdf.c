/* The URDF reader's API (rtd/urdf.h) on the corpus tests/urdf/ (run from the tree's root):
 * results, warnings through the callback, strict loading, the option errors, the lock lists.
 * The semantics against Pinocchio are tests/urdf/run_tests.py's. */
#include <dirent.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "rtd/urdf.h"

#define CORPUS "tests/urdf/"

typedef struct {
    int count;
    char last[1024];
} warnings_t;

static void on_warn(void *ctx, const char *msg)
{
    warnings_t *w = ctx;
    w->count++;
    snprintf(w->last, sizeof w->last, "%s", msg);
}

static void test_urdf_loads_joints_in_depth_first_order(void **state)
{
    (void)state;
    warnings_t w = { 0 };
    const rtd_urdf_opts_t o = { .tip = "l5", .warn = on_warn, .warn_ctx = &w };
    rtd_urdf_t *u;
    char err[512];
    assert_int_equal(rtd_urdf_load(CORPUS "feature_axes.urdf", &o, &u, err, sizeof err), RTD_OK);
    const rtd_model_t *m = rtd_urdf_model(u);
    assert_int_equal(m->n, 5);
    assert_int_equal(rtd_model_check(m, NULL), RTD_OK);
    assert_string_equal(rtd_urdf_tip(u), "l5");
    assert_int_equal(rtd_urdf_joint_index(u, "j3"), 2);
    assert_int_equal(rtd_urdf_joint_index(u, "nope"), -1);
    assert_int_equal(w.count, 0);
    const rtd_urdf_link_info_t *info = rtd_urdf_link_info(u, 4);
    assert_non_null(info);
    assert_string_equal(info->urdf_type, "prismatic");
    assert_null(rtd_urdf_link_info(u, 5));
    rtd_urdf_free(u);
}

static void test_urdf_warns_and_strict_refuses(void **state)
{
    (void)state;
    warnings_t w = { 0 };
    rtd_urdf_opts_t o = { .warn = on_warn, .warn_ctx = &w };
    rtd_urdf_t *u;
    char err[512];
    assert_int_equal(rtd_urdf_load(CORPUS "feature_inertia_triangle.urdf", &o, &u, err, sizeof err), RTD_OK);
    assert_int_equal(w.count, 1);
    assert_non_null(strstr(w.last, "feature_inertia_triangle.urdf:31: <inertia> of link 'l2': principal moments of inertia violate"));
    rtd_urdf_free(u);
    o.flags = RTD_URDF_STRICT;
    assert_int_equal(rtd_urdf_load(CORPUS "feature_inertia_triangle.urdf", &o, &u, err, sizeof err), RTD_E_TRIANGLE);
    assert_null(u);
    assert_non_null(strstr(err, "triangle inequality"));

    w.count = 0;
    o.flags = 0;
    assert_int_equal(rtd_urdf_load(CORPUS "feature_zero_range.urdf", &o, &u, err, sizeof err), RTD_OK);
    const rtd_model_t *m = rtd_urdf_model(u);
    assert_true(m->links[1].flags & RTD_LINK_POS_UNKNOWN);
    assert_int_equal(w.count, 1);
    rtd_urdf_free(u);
    w.count = 0;
    assert_int_equal(rtd_urdf_load(CORPUS "feature_zero_velocity.urdf", &o, &u, err, sizeof err), RTD_OK);
    assert_true(rtd_to_double(rtd_urdf_model(u)->links[1].qd_max) == 0.0);
    assert_int_equal(w.count, 1);
    assert_non_null(strstr(w.last, "dynamics are unaffected"));
    rtd_urdf_free(u);
}

/* What is not read is named: each kind once, at its first place. */
static void test_urdf_unread_is_named(void **state)
{
    (void)state;
    warnings_t w = { 0 };
    rtd_urdf_opts_t o = { .warn = on_warn, .warn_ctx = &w };
    rtd_urdf_t *u = NULL;
    char err[512];
    assert_int_equal(rtd_urdf_load(CORPUS "feature_unread.urdf", &o, &u, err, sizeof err), RTD_OK);
    assert_int_equal(w.count, 3);
    rtd_urdf_free(u);
    o.flags = RTD_URDF_STRICT;
    assert_int_equal(rtd_urdf_load(CORPUS "feature_unread.urdf", &o, &u, err, sizeof err), RTD_E_URDF);
    assert_non_null(strstr(err, "feature_unread.urdf:20: <joint> in <link>: is not read"));
}

static void test_urdf_rejections_name_file_and_line(void **state)
{
    (void)state;
    rtd_urdf_t *u = (rtd_urdf_t *)1;
    char err[512];
    assert_int_equal(rtd_urdf_load(CORPUS "reject_point_mass_on_axis.urdf", NULL, &u, err, sizeof err), RTD_E_MASSLESS);
    assert_null(u);
    assert_string_equal(err, CORPUS "reject_point_mass_on_axis.urdf:6: joint 'j1': fails rtd_model_check: "
                             "a joint moves no mass, inertia or armature (singular mass matrix): lock it (--lock j1, or "
                             "`lock =` in a configuration) or give its link an <inertial>");
    assert_int_equal(rtd_urdf_load(CORPUS "reject_loop_cycle.urdf", NULL, &u, err, sizeof err), RTD_E_URDF);
    assert_non_null(strstr(err, "reject_loop_cycle.urdf:34: joint 'ja':"));
    assert_int_equal(rtd_urdf_load(CORPUS "no_such_file.urdf", NULL, &u, err, sizeof err), RTD_E_URDF);
    assert_non_null(strstr(err, "cannot read"));
    /* a directory fails early, a device is not read into memory */
    assert_int_equal(rtd_urdf_load("tests", NULL, &u, err, sizeof err), RTD_E_URDF);
    assert_non_null(strstr(err, "tests: file: is a directory"));
    assert_int_equal(rtd_urdf_load("/dev/zero", NULL, &u, err, sizeof err), RTD_E_URDF);
    assert_non_null(strstr(err, "/dev/zero: file: is neither a file nor a pipe"));
    /* a tiny error buffer is still terminated */
    char small[8];
    assert_int_equal(rtd_urdf_load(CORPUS "reject_nan.urdf", NULL, &u, small, sizeof small), RTD_E_URDF);
    assert_int_equal(strlen(small), 7);
}

static void test_urdf_option_errors(void **state)
{
    (void)state;
    rtd_urdf_t *u;
    char err[512];
    const rtd_urdf_opts_t bad_frac = { .q_frac = 30 };
    assert_int_equal(rtd_urdf_load(CORPUS "feature_tree.urdf", &bad_frac, &u, err, sizeof err), RTD_E_ARG);
    assert_int_equal(rtd_urdf_load(NULL, NULL, &u, err, sizeof err), RTD_E_ARG);
    const rtd_urdf_joint_value_t lock = { "no_such_joint", 0.0 };
    const rtd_urdf_opts_t o = { .locks = &lock, .n_locks = 1 };
    assert_int_equal(rtd_urdf_load(CORPUS "feature_tree.urdf", &o, &u, err, sizeof err), RTD_E_URDF);
    assert_non_null(strstr(err, "--lock no_such_joint: no joint of this name"));
}

static void test_urdf_parse_values(void **state)
{
    (void)state;
    rtd_urdf_joint_value_t v[4];
    char err[200];
    char a[] = "wrist = 0.3, spin ,finger=-0.01";
    assert_int_equal(rtd_urdf_parse_values(a, v, 4, 0, err, sizeof err), 3);
    assert_string_equal(v[0].joint, "wrist");
    assert_true(v[0].value == 0.3);
    assert_string_equal(v[1].joint, "spin");
    assert_true(v[1].value == 0.0);
    assert_true(v[2].value == -0.01);
    /* nothing is silently dropped: an empty entry, a '=' without a value, an empty list */
    static const char *const bad[][2] = { { "a,,b", "an empty entry" }, { "a,", "an empty entry" }, { ",a", "an empty entry" },
                                          { "a=", "no value after '='" }, { "a= ,b", "no value after '='" }, { "", "no joint given" },
                                          { " ", "no joint given" } };
    for (unsigned k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        char t[32];
        snprintf(t, sizeof t, "%s", bad[k][0]);
        if (rtd_urdf_parse_values(t, v, 4, 0, err, sizeof err) != -1 || !strstr(err, bad[k][1]))
            fail_msg("'%s': got '%s', expected '%s'", bad[k][0], err, bad[k][1]);
    }
    char b[] = "a=1,a=2";
    assert_int_equal(rtd_urdf_parse_values(b, v, 4, 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "given twice"));
    char c[] = "a=-1";
    assert_int_equal(rtd_urdf_parse_values(c, v, 4, 1, err, sizeof err), -1);
    assert_non_null(strstr(err, "negative"));
    char d[] = "a";
    assert_int_equal(rtd_urdf_parse_values(d, v, 4, 1, err, sizeof err), -1);
    char e[] = "a=1e999";
    assert_int_equal(rtd_urdf_parse_values(e, v, 4, 0, err, sizeof err), -1);
    char f[] = "a,b,c";
    assert_int_equal(rtd_urdf_parse_values(f, v, 2, 0, err, sizeof err), -1);
}

/* Every corpus file, with no options: a model that passes the check, or an error naming the file. */
static void test_urdf_corpus_never_half_loads(void **state)
{
    (void)state;
    DIR *dir = opendir(CORPUS);
    assert_non_null(dir);
    int files = 0;
    for (struct dirent *e; (e = readdir(dir)) != NULL;) {
        const size_t n = strlen(e->d_name);
        if (n < 5 || strcmp(e->d_name + n - 5, ".urdf") != 0) {
            continue;
        }
        char path[512];
        snprintf(path, sizeof path, CORPUS "%s", e->d_name);
        warnings_t w = { 0 };
        const rtd_urdf_opts_t o = { .warn = on_warn, .warn_ctx = &w, .q_frac = 16 };
        rtd_urdf_t *u;
        char err[1024];
        const rtd_err_t r = rtd_urdf_load(path, &o, &u, err, sizeof err);
        if (r == RTD_OK) {
            assert_int_equal(rtd_model_check(rtd_urdf_model(u), NULL), RTD_OK);
            rtd_urdf_free(u);
        } else {
            assert_null(u);
            assert_memory_equal(err, path, strlen(path));
        }
        files++;
    }
    closedir(dir);
    assert_true(files > 30);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_urdf_loads_joints_in_depth_first_order),
        cmocka_unit_test(test_urdf_warns_and_strict_refuses),
        cmocka_unit_test(test_urdf_rejections_name_file_and_line),
        cmocka_unit_test(test_urdf_unread_is_named),
        cmocka_unit_test(test_urdf_option_errors),
        cmocka_unit_test(test_urdf_parse_values),
        cmocka_unit_test(test_urdf_corpus_never_half_loads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
