/*
 * rtd-urdf2c - turn a URDF file into a static rtdyn link table (C source and header).
 *
 * Usage, options and exit statuses: help_text below (rtd-urdf2c --help prints it).
 *
 * The URDF semantics are those of src/urdf/urdf.c (rtd/urdf.h), the one reader of the project; it
 * ends with rtd_model_check(). This program runs on the host in double and prints every number
 * with %.17g, so the f32 and q16 builds read the same text (rounding it their own way).
 *
 * Messages start with "rtd-urdf2c: "; warnings with "rtd-urdf2c: warning: ". Exit status 1 on a
 * rejected file (nothing written), 2 on a command-line error.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "rtd/linux/opts.h"
#include "rtd/urdf.h"

#define PROG "rtd-urdf2c"
#define MAX_VALUES 4096

typedef struct {
    const char *urdf, *source, *header, *name;
    char *locks, *armature; /* comma-joined lists of every --lock and --armature */
    int kernels;            /* --kernels */
    int massless, strict, exact_frames; /* --allow-massless, --strict, --exact-frames: RTD_URDF_* flags */
    rtd_urdf_opts_t opts;
    rtd_urdf_joint_value_t lockv[MAX_VALUES], armv[MAX_VALUES];
} args_t;

static const char help_text[] =
    "usage: rtd-urdf2c [options] FILE.urdf\n"
    "       rtd-urdf2c -h | --help\n"
    "Turns a URDF file into a static rtdyn link table: a C source defining the const rtd_model_t\n"
    "rtd_model_NAME and its header (make model URDF=... runs it). The file is read by the project's\n"
    "URDF reader (src/urdf/urdf.c, rtd/urdf.h) and the table checked by rtd_model_check().\n"
    "\n"
    "options:\n"
    "  -o, --source FILE.c    the C source to write (default: NAME.c in the current folder)\n"
    "  --header FILE.h        the header to write (default: the source with .h)\n"
    "  --name NAME            the model's name (default: the robot's name); the symbol is\n"
    "                         rtd_model_NAME, NAME made a C identifier\n"
    "  --tip LINK             the link that carries the tool frame (default: the last link in\n"
    "                         depth-first order that moves)\n"
    "  --lock J[=V],...       treat these joints as fixed at V (rad or m, default 0); a moving mimic\n"
    "                         joint must be locked. May be given more than once.\n"
    "  --armature J=V,...     rotor inertia reflected to these joints, kg m^2 (or kg); URDF has no tag\n"
    "                         for it, so it is 0 unless given here. May be given more than once.\n"
    "  --coulomb-v V          smoothing velocity of the Coulomb friction term, rad/s or m/s\n"
    "                         (default 0.01)\n"
    "  --allow-massless       accept a moving link that carries no mass when links further out do\n"
    "  --strict               warnings (inconsistent inertia, unknown limits) are errors\n"
    "  --exact-frames         keep joint frames as the file gives them (default: a frame within 1e-9\n"
    "                         of a signed permutation becomes it, rtd/urdf.h RTD_URDF_EXACT_FRAMES)\n"
    "  --kernels              also compile the core's dynamics into the source for this table alone\n"
    "                         (rtd/kernels.h): the source then needs the core's src/core on its\n"
    "                         include path and an optimising build\n"
    "  --q-frac F             also check what the table loses in the fixed-point build with F\n"
    "                         fractional bits (14 to 24; 0, the default: no check). mk/urdf.mk\n"
    "                         passes it for SCALAR=q16 builds only.\n"
    "  -h, --help             this text\n"
    "\n"
    "Messages start with \"rtd-urdf2c: \"; warnings with \"rtd-urdf2c: warning: \" (--strict: errors).\n"
    "Exit status: 0 the table written; 1 a rejected file (FILE:LINE: ELEMENT: REASON) or an output\n"
    "that cannot be written (nothing is left written); 2 a command-line error.\n";

static int usage(const char *why)
{
    fprintf(stderr, "%s: %s\nusage: %s [-o FILE.c] [--header FILE.h] [--name NAME] [--tip LINK] [--lock J[=V],...] "
                    "[--armature J=V,...] [--coulomb-v V] [--allow-massless] [--strict] [--exact-frames] [--kernels] [--q-frac F] FILE.urdf\n",
            PROG, why, PROG);
    return 2;
}

static char *append_list(char *list, const char *item)
{
    const size_t a = list ? strlen(list) : 0, b = strlen(item);
    char *const out = realloc(list, a + b + 2);
    if (!out) {
        fprintf(stderr, "%s: out of memory\n", PROG);
        exit(2);
    }
    if (a) {
        out[a] = ',';
    }
    memcpy(out + (a ? a + 1 : 0), item, b + 1);
    return out;
}

static int parse_double(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return end != s && *end == '\0' && errno == 0;
}

/* The options' calls (rtd/linux/opts.h): 0, or -1 after the message and the usage. */
static int take_name(void *ctx, const char *v)
{
    if (!*v) {
        usage("--name is empty");
        return -1;
    }
    ((args_t *)ctx)->name = v;
    return 0;
}

static int take_lock(void *ctx, const char *v)
{
    args_t *const A = ctx;
    A->locks = append_list(A->locks, v);
    return 0;
}

static int take_armature(void *ctx, const char *v)
{
    args_t *const A = ctx;
    A->armature = append_list(A->armature, v);
    return 0;
}

static int take_coulomb_v(void *ctx, const char *v)
{
    double cv;
    if (strspn(v, "0123456789+-.eE") != strlen(v) || !parse_double(v, &cv) || !(cv > 0)) {
        char why[200];
        snprintf(why, sizeof why, "--coulomb-v '%.100s': need a number > 0", v);
        usage(why);
        return -1;
    }
    ((args_t *)ctx)->opts.coulomb_v = cv;
    return 0;
}

static int take_q_frac(void *ctx, const char *v)
{
    char *end;
    const long f = strtol(v, &end, 10);
    if (end == v || *end || (f != 0 && (f < 14 || f > 24))) {
        char why[200];
        snprintf(why, sizeof why, "--q-frac %.100s: need 0 (no check) or 14 to 24 (rtd/q16.h)", v);
        usage(why);
        return -1;
    }
    ((args_t *)ctx)->opts.q_frac = (int)f;
    return 0;
}

static int print_help(void *ctx, const char *v)
{
    (void)ctx, (void)v;
    fputs(help_text, stdout);
    return 0;
}

/* An option without its value: the message and the usage. */
static void usage_error(void *ctx, const char *why)
{
    (void)ctx;
    usage(why);
}

/* The options into *A, the words from argv[*first]: GO_ON, or the exit status (0 after --help). */
static int read_options(int argc, char **argv, args_t *A, int *first)
{
    const rtd_opt_t table[] = {
        { "help", RTD_OPT_HELP, .call = print_help },
        { "source", RTD_OPT_TEXT, .text = &A->source, .letter = 'o' },
        { "header", RTD_OPT_TEXT, .text = &A->header },
        { "name", RTD_OPT_CALL, .call = take_name },
        { "tip", RTD_OPT_TEXT, .text = &A->opts.tip },
        { "lock", RTD_OPT_CALL, .call = take_lock },
        { "armature", RTD_OPT_CALL, .call = take_armature },
        { "coulomb-v", RTD_OPT_CALL, .call = take_coulomb_v },
        { "q-frac", RTD_OPT_CALL, .call = take_q_frac },
        { "allow-massless", RTD_OPT_SET, .flag = &A->massless, .set = 1 },
        { "strict", RTD_OPT_SET, .flag = &A->strict, .set = 1 },
        { "exact-frames", RTD_OPT_SET, .flag = &A->exact_frames, .set = 1 },
        { "kernels", RTD_OPT_SET, .flag = &A->kernels, .set = 1 },
    };
    return rtd_opts_parse_words(PROG, table, (int)(sizeof table / sizeof table[0]), argc, argv, A, usage_error, first);
}

/* --lock's and --armature's lists into the reader's options: 0, or the exit status after a message. */
static int parse_lists(args_t *A)
{
    struct {
        const char *option;
        char *list;
        rtd_urdf_joint_value_t *out;
        int need_value;
        const rtd_urdf_joint_value_t **dst;
        size_t *n;
    } lists[2] = { { "--lock", A->locks, A->lockv, 0, &A->opts.locks, &A->opts.n_locks },
                   { "--armature", A->armature, A->armv, 1, &A->opts.armature, &A->opts.n_armature } };
    for (int k = 0; k < 2; k++) {
        if (!lists[k].list) {
            continue;
        }
        char err[300], why[300];
        const int n = rtd_urdf_parse_values(lists[k].list, lists[k].out, MAX_VALUES, lists[k].need_value, err, sizeof err);
        if (n < 0) {
            snprintf(why, sizeof why, "%s: %.250s", lists[k].option, err);
            return usage(why);
        }
        *lists[k].dst = lists[k].out;
        *lists[k].n = (size_t)n;
    }
    return 0;
}

/* 0: go on; -1: --help printed (exit 0); else the exit status of a command-line error. */
static int parse_args(int argc, char **argv, args_t *A)
{
    A->opts.coulomb_v = 0.01;
    int first;
    const int r = read_options(argc, argv, A, &first);
    if (r != RTD_OPTS_GO_ON) {
        return r == 0 ? -1 : r;
    }
    if (first == argc) {
        return usage("the following arguments are required: urdf");
    }
    if (first + 1 < argc) {
        char why[300];
        snprintf(why, sizeof why, "unrecognized arguments: %.100s (one URDF file only)", argv[first + 1]);
        return usage(why);
    }
    A->urdf = argv[first];
    A->opts.flags |= (A->massless ? RTD_URDF_ALLOW_MASSLESS : 0u) | (A->strict ? RTD_URDF_STRICT : 0u) |
                     (A->exact_frames ? RTD_URDF_EXACT_FRAMES : 0u);
    return parse_lists(A);
}

static void on_warning(void *ctx, const char *msg)
{
    (void)ctx;
    fprintf(stderr, "%s: warning: %s\n", PROG, msg);
}

/* ---------------------------------------------------------------- the C writer */
typedef struct {
    char *s;
    size_t len, cap;
} text_t;

__attribute__((format(printf, 2, 3))) static void put(text_t *t, const char *fmt, ...)
{
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        const int n = vsnprintf(t->s ? t->s + t->len : NULL, t->s ? t->cap - t->len : 0, fmt, ap);
        va_end(ap);
        if (n < 0) {
            exit(2);
        }
        if (t->s && t->len + (size_t)n < t->cap) {
            t->len += (size_t)n;
            return;
        }
        t->cap = (t->cap + (size_t)n + 1) * 2;
        t->s = realloc(t->s, t->cap);
        if (!t->s) {
            fprintf(stderr, "%s: out of memory\n", PROG);
            exit(2);
        }
    }
}

/* %.17g, with "-0" written as "-0.0" so that it stays a double's negative zero in C. */
static const char *g17(char buf[32], const double v)
{
    snprintf(buf, 32, "%.17g", v);
    if (strcmp(buf, "-0") == 0) {
        strcpy(buf, "-0.0");
    }
    return buf;
}

static void put_num(text_t *t, const double v)
{
    char b[32];
    put(t, "%s", g17(b, v));
}

static void put_rc(text_t *t, const char *field, const rtd_real_t v)
{
    char b[32];
    put(t, ".%s = RTD_C(%s)", field, g17(b, rtd_to_double(v)));
}

static void put_mat3(text_t *t, const rtd_mat3_t *R)
{
    put(t, "RTD_MAT3(");
    for (int k = 0; k < 9; k++) {
        put(t, k ? ", " : "");
        put_num(t, rtd_to_double(R->m[k / 3][k % 3]));
    }
    put(t, ")");
}

static void put_vec3(text_t *t, const rtd_vec3_t v)
{
    put(t, "RTD_VEC3(");
    put_num(t, rtd_to_double(v.x));
    put(t, ", ");
    put_num(t, rtd_to_double(v.y));
    put(t, ", ");
    put_num(t, rtd_to_double(v.z));
    put(t, ")");
}

/* RTD_SYM3(xx, yy, zz, xy, xz, yz) */
static void put_sym3(text_t *t, const rtd_sym3_t *S)
{
    const rtd_real_t v[6] = { S->xx, S->yy, S->zz, S->xy, S->xz, S->yz };
    put(t, "RTD_SYM3(");
    for (int k = 0; k < 6; k++) {
        put(t, k ? ", " : "");
        put_num(t, rtd_to_double(v[k]));
    }
    put(t, ")");
}

static void put_c_string(text_t *t, const char *s)
{
    put(t, "\"");
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\' || *p == '?') { /* '?': no trigraph ("??/" is a backslash in ISO C) */
            put(t, "\\%c", *p);
        } else if (*p >= 32 && *p < 127) {
            put(t, "%c", *p);
        } else {
            put(t, "\\%03o", *p);
        }
    }
    put(t, "\"");
}

static char *c_identifier(const char *name)
{
    const size_t n = strlen(name);
    char *const s = malloc(n + 2);
    if (!s) {
        exit(2);
    }
    char *d = s;
    if (n == 0 || isdigit((unsigned char)name[0])) {
        *d++ = '_';
    }
    for (size_t k = 0; k < n; k++) {
        const unsigned char ch = (unsigned char)name[k];
        *d++ = (char)((isalnum(ch) && ch < 128) || ch == '_' ? ch : '_');
    }
    *d = '\0';
    return s;
}

static const char *base_name(const char *path)
{
    const char *const s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* A URDF name made safe inside a C comment: no star-slash can end the comment early (a name is the
 * file author's text, and the generated source is compiled), no control or non-ASCII byte, at
 * most 200 characters. Four rotating buffers: enough for one put() call. */
static const char *cm(const char *s)
{
    static char buf[4][256];
    static int k;
    char *const out = buf[k = (k + 1) % 4];
    size_t n = 0;
    for (; s && *s && n < 200; s++) {
        const unsigned char ch = (unsigned char)*s;
        if ((ch == '/' || ch == '*') && n > 0 && out[n - 1] == (ch == '/' ? '*' : '/')) {
            out[n++] = ' '; /* neither an end nor a nested start */
        }
        out[n++] = ch >= 0x20 && ch < 0x7f ? (char)ch : '?';
    }
    if (s && *s) {
        out[n++] = '.', out[n++] = '.', out[n++] = '.';
    }
    out[n] = 0;
    return out;
}

static const char *link_flags(const rtd_link_t *L)
{
    switch (L->flags & (RTD_LINK_CONTINUOUS | RTD_LINK_POS_UNKNOWN)) {
    case RTD_LINK_CONTINUOUS: return "RTD_LINK_CONTINUOUS";
    case RTD_LINK_POS_UNKNOWN: return "RTD_LINK_POS_UNKNOWN";
    case RTD_LINK_CONTINUOUS | RTD_LINK_POS_UNKNOWN: return "RTD_LINK_CONTINUOUS | RTD_LINK_POS_UNKNOWN";
    default: return "0";
    }
}

static void emit_link(text_t *t, const rtd_urdf_t *u, const int i)
{
    const rtd_link_t *const L = &rtd_urdf_model(u)->links[i];
    const rtd_urdf_link_info_t *const info = rtd_urdf_link_info(u, i);
    put(t, "    /* %d: joint '%s' (%s), moves link%s ", i, cm(L->name), info->urdf_type, info->n_links > 1 ? "s" : "");
    for (int k = 0; k < info->n_links; k++) {
        put(t, "%s%s", k ? ", " : "", cm(info->links[k]));
    }
    put(t, " */\n    {\n        .name = ");
    put_c_string(t, L->name);
    put(t, ", .parent = %d, .type = %s, .flags = %s,\n", L->parent,
        L->type == RTD_JOINT_PRISMATIC ? "RTD_JOINT_PRISMATIC" : "RTD_JOINT_REVOLUTE", link_flags(L));
    put(t, "        .E = ");
    put_mat3(t, &L->E);
    if (L->perm) { /* rtd/model.h: E as a signed permutation */
        put(t, ", .perm = RTD_PERM(%u, %u, %u, %u, %u, %u)", RTD_PERM_ROW(L->perm, 0), RTD_PERM_NEG(L->perm, 0),
            RTD_PERM_ROW(L->perm, 1), RTD_PERM_NEG(L->perm, 1), RTD_PERM_ROW(L->perm, 2), RTD_PERM_NEG(L->perm, 2));
    }
    put(t, ",\n        .p = ");
    put_vec3(t, L->p);
    put(t, ",\n        ");
    put_rc(t, "mass", L->mass);
    put(t, ", .com = ");
    put_vec3(t, L->com);
    put(t, ",\n        .inertia = ");
    put_sym3(t, &L->inertia);
    /* derived constants as rtd_link_derive computed them, so a table and the same file loaded
     * at run time hold the same numbers (rtd/model.h) */
    put(t, ",\n        .h = ");
    put_vec3(t, L->h);
    put(t, ", .J = ");
    put_sym3(t, &L->J);
    put(t, ",");
    /* the scalars, three lines of them (a line break before each group) */
    const struct {
        const char *field;
        rtd_real_t v;
        int new_line;
    } sc[] = { { "armature", L->armature, 1 }, { "damping", L->damping, 0 },       { "coulomb", L->coulomb, 0 },
               { "q_min", L->q_min, 1 },       { "q_max", L->q_max, 0 },           { "q_soft_min", L->q_soft_min, 0 },
               { "q_soft_max", L->q_soft_max, 0 }, { "qd_max", L->qd_max, 1 },     { "tau_max", L->tau_max, 0 } };
    for (size_t k = 0; k < sizeof sc / sizeof sc[0]; k++) {
        put(t, sc[k].new_line ? "\n        " : " ");
        put_rc(t, sc[k].field, sc[k].v);
        put(t, ",");
    }
    put(t, "\n    },\n");
}

/* The fields of the model (all but .kernels), indented for an initializer. */
static void emit_model_fields(text_t *t, const rtd_urdf_t *u, const char *name, const char *links)
{
    const rtd_model_t *const m = rtd_urdf_model(u);
    put(t, "    .name = ");
    put_c_string(t, name);
    put(t, ",\n    .n = %d,\n    .links = %s,\n    .gravity = ", m->n, links);
    put_vec3(t, m->gravity);
    put(t, ",\n    ");
    put_rc(t, "coulomb_v", m->coulomb_v);
    put(t, ",\n    .tool_link = %d, /* link '%s' */\n    .tool_R = ", m->tool_link, cm(rtd_urdf_tip(u)));
    put_mat3(t, &m->tool_R);
    put(t, ",\n    .tool_p = ");
    put_vec3(t, m->tool_p);
    put(t, ",\n");
}

static void emit_source(text_t *t, const rtd_urdf_t *u, const args_t *A, const char *name, const char *sym, const char *header)
{
    const rtd_model_t *const m = rtd_urdf_model(u);
    put(t, "/* Generated by tools/urdf2c/rtd-urdf2c from %s (robot '%s'): do not edit. */\n", cm(base_name(A->urdf)),
        cm(rtd_urdf_robot(u)));
    if (A->kernels) {
        put(t, "/* With the core's dynamics compiled for this table alone (rtd/kernels.h): build it with the\n"
               " * core's src/core on the include path (for dynamics.c), -O2 or more and, for the full\n"
               " * speed, -fno-signed-zeros -ffinite-math-only (results then specified for finite values\n"
               " * only), or with -DRTD_TABLE_ONLY for the table alone (the general code then computes it). */\n"
               "#if !defined(RTD_TABLE_ONLY)\n#define RTD_DYN_KERNELS 1\n#define RTD_DYN_KERNELS_N %d /* its links */\n#endif\n",
            m->n);
    }
    put(t, "#include \"%s\"\n\nstatic const rtd_link_t %s_links[%d] = {\n", base_name(header), sym, m->n);
    for (int i = 0; i < m->n; i++) {
        emit_link(t, u, i);
    }
    char links[300];
    snprintf(links, sizeof links, "%s_links", sym);
    put(t, "};\n\n");
    if (A->kernels) {
        put(t, "#if defined(RTD_DYN_KERNELS)\n");
        /* the kernels compute on a static copy: its initializer is known wherever the file is
         * compiled (an exported object's may be interposed in a shared library) */
        put(t, "static const rtd_model_t %s_constant = {\n", sym);
        emit_model_fields(t, u, name, links);
        put(t, "};\n#endif\n\n");
    }
    put(t, "const rtd_model_t %s = {\n", sym);
    emit_model_fields(t, u, name, links);
    if (A->kernels) {
        put(t, "#if defined(RTD_DYN_KERNELS)\n    .kernels = &%s_kernels,\n#endif\n", sym);
    }
    put(t, "};\n");
    if (A->kernels) {
        put(t, "\n#if defined(RTD_DYN_KERNELS)\n#include \"dynamics.c\"\n\nRTD_KERNELS_DEFINE(%s_kernels, %s_constant, %s);\n#endif\n",
            sym, sym, sym);
    }
}

static void emit_header(text_t *t, const rtd_urdf_t *u, const args_t *A, const char *ident, const char *sym)
{
    const rtd_model_t *const m = rtd_urdf_model(u);
    char *const up = c_identifier(ident);
    for (char *p = up; *p; p++) {
        *p = (char)toupper((unsigned char)*p);
    }
    put(t, "/* Generated by tools/urdf2c/rtd-urdf2c from %s (robot '%s'): do not edit.\n *\n", cm(base_name(A->urdf)),
        cm(rtd_urdf_robot(u)));
    put(t, " * %s: %d moving joints, in this order (q, qd, tau arrays):\n *   ", sym, m->n);
    for (int i = 0; i < m->n; i++) {
        const rtd_link_t *const L = &m->links[i];
        const char *const type = L->type == RTD_JOINT_PRISMATIC ? "prismatic"
                                 : (L->flags & RTD_LINK_CONTINUOUS) ? "continuous" : "revolute";
        put(t, "%s%s (%s)", i ? ", " : "", cm(L->name), type);
    }
    put(t, "\n * Locked joints: ");
    for (size_t k = 0; k < A->opts.n_locks; k++) {
        put(t, "%s%s = %g", k ? ", " : "", cm(A->opts.locks[k].joint), A->opts.locks[k].value);
    }
    put(t, "%s. Tool frame: link '%s'. Base link: '%s'.\n", A->opts.n_locks ? "" : "none", cm(rtd_urdf_tip(u)),
        cm(rtd_urdf_base(u)));
    put(t, " * Validate once with rtd_model_check() before use (rtd/model.h). */\n");
    put(t, "#ifndef RTD_MODEL_%s_H\n#define RTD_MODEL_%s_H\n\n#include \"%s\"\n\n", up, up,
        A->kernels ? "rtd/kernels.h" : "rtd/model.h");
    put(t, "#define RTD_MODEL_%s_N %d /* links: size its workspace with RTD_WS_DEFINE(ws, RTD_MODEL_%s_N) */\n\n", up, m->n, up);
    put(t, "extern const rtd_model_t %s;\n", sym);
    if (A->kernels) {
        put(t, "/* Its dynamics compiled for it; rtd_rnea() and the others call them for %s. */\n"
               "extern const rtd_kernels_t %s_kernels;\n", sym, sym);
    }
    put(t, "\n#endif /* RTD_MODEL_%s_H */\n", up);
    free(up);
}

/* ---------------------------------------------------------------- files */
static int make_dirs(const char *path)
{
    char *const d = strdup(path);
    if (!d) {
        return -1;
    }
    for (char *p = d + 1; *p; p++) {
        if (*p == '/') {
            *p = '\0';
            if (mkdir(d, 0777) != 0 && errno != EEXIST) {
                free(d);
                return -1;
            }
            *p = '/';
        }
    }
    free(d);
    return 0;
}

static int write_file(const char *path, const text_t *t)
{
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    if (make_dirs(path) != 0) {
        fprintf(stderr, "%s: %s: cannot create its folder: %s\n", PROG, path, strerror(errno));
        return -1;
    }
    FILE *const f = fopen(tmp, "w");
    if (!f) {
        fprintf(stderr, "%s: %s: cannot write: %s\n", PROG, tmp, strerror(errno));
        return -1;
    }
    const int ok = fwrite(t->s, 1, t->len, f) == t->len;
    if (fclose(f) != 0 || !ok || rename(tmp, path) != 0) {
        fprintf(stderr, "%s: %s: cannot write: %s\n", PROG, path, strerror(errno));
        remove(tmp);
        return -1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    static args_t A;
    const int bad = parse_args(argc, argv, &A);
    if (bad) {
        return bad < 0 ? 0 : bad;
    }
    A.opts.warn = on_warning;
    rtd_urdf_t *u;
    char err[1200];
    if (rtd_urdf_load(A.urdf, &A.opts, &u, err, sizeof err) != RTD_OK) {
        fprintf(stderr, "%s: %s\n", PROG, err);
        return 1;
    }
    const char *name = A.name ? A.name : rtd_urdf_robot(u);
    if (!*name) {
        fprintf(stderr, "%s: %s: <robot>: has no name: pass --name\n", PROG, A.urdf);
        rtd_urdf_free(u);
        return 1;
    }
    char *const ident = c_identifier(name);
    const size_t n = strlen(ident) + 16;
    char *const sym = malloc(n), *const src_default = malloc(n), *hdr = NULL;
    snprintf(sym, n, "rtd_model_%s", ident);
    snprintf(src_default, n, "%s.c", ident);
    const char *const source = A.source ? A.source : src_default;
    if (A.header) {
        hdr = strdup(A.header);
    } else {
        hdr = malloc(strlen(source) + 3);
        strcpy(hdr, source);
        char *const dot = strrchr(hdr, '.');
        const char *const slash = strrchr(hdr, '/');
        if (dot && (!slash || dot > slash) && dot != base_name(hdr)) {
            *dot = '\0';
        }
        strcat(hdr, ".h");
    }
    text_t src = { 0 }, h = { 0 };
    emit_source(&src, u, &A, name, sym, hdr);
    emit_header(&h, u, &A, ident, sym);
    const int status = write_file(hdr, &h) == 0 && write_file(source, &src) == 0 ? 0 : 1;
    if (status) {
        remove(hdr);
    }
    free(src.s), free(h.s), free(hdr), free(sym), free(src_default), free(ident);
    free(A.locks), free(A.armature);
    rtd_urdf_free(u);
    return status;
}
