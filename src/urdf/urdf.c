/*
 * URDF to link table (rtd/urdf.h): the one implementation of URDF semantics in the project.
 *
 * The geometry is computed in double whatever the build's scalar, with the same operations in
 * the same order as the generator always used (so generated tables stay bit-identical); only
 * the finished numbers are converted to rtd_real_t. Build with -ffp-contract=off for that.
 *
 * Errors unwind with longjmp to rtd_urdf_load: every allocation of a load goes to an arena that
 * the load frees, so an error anywhere leaks nothing and the code reads straight.
 */
#include <errno.h>
#include <expat.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "rtd/quant.h"
#include "rtd/urdf.h"

/* ---------------------------------------------------------------- arena */
typedef struct chunk {
    struct chunk *prev;
    max_align_t data[];
} chunk_t;

typedef struct {
    chunk_t *last;
} arena_t;

static void arena_free(arena_t *a)
{
    while (a->last) {
        chunk_t *const p = a->last->prev;
        free(a->last);
        a->last = p;
    }
}

/* ---------------------------------------------------------------- small linear algebra */
typedef struct {
    double m[3][3];
} dm3_t;
typedef struct {
    double v[3];
} dv3_t;

static const dm3_t IDENTITY = { { { 1.0, 0.0, 0.0 }, { 0.0, 1.0, 0.0 }, { 0.0, 0.0, 1.0 } } };

static dm3_t mat_mul(const dm3_t *A, const dm3_t *B)
{
    dm3_t C;
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) {
            C.m[r][c] = A->m[r][0] * B->m[0][c] + A->m[r][1] * B->m[1][c] + A->m[r][2] * B->m[2][c];
        }
    }
    return C;
}

static dv3_t mat_vec(const dm3_t *A, const dv3_t v)
{
    dv3_t o;
    for (int r = 0; r < 3; r++) {
        o.v[r] = A->m[r][0] * v.v[0] + A->m[r][1] * v.v[1] + A->m[r][2] * v.v[2];
    }
    return o;
}

static dm3_t transpose(const dm3_t *A)
{
    dm3_t T;
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) {
            T.m[r][c] = A->m[c][r];
        }
    }
    return T;
}

static dv3_t vadd(const dv3_t a, const dv3_t b) { return (dv3_t){ { a.v[0] + b.v[0], a.v[1] + b.v[1], a.v[2] + b.v[2] } }; }
static dv3_t vsub(const dv3_t a, const dv3_t b) { return (dv3_t){ { a.v[0] - b.v[0], a.v[1] - b.v[1], a.v[2] - b.v[2] } }; }
static dv3_t vscale(const dv3_t a, const double s) { return (dv3_t){ { a.v[0] * s, a.v[1] * s, a.v[2] * s } }; }
static double dot(const dv3_t a, const dv3_t b) { return a.v[0] * b.v[0] + a.v[1] * b.v[1] + a.v[2] * b.v[2]; }

static dv3_t cross(const dv3_t a, const dv3_t b)
{
    return (dv3_t){ { a.v[1] * b.v[2] - a.v[2] * b.v[1], a.v[2] * b.v[0] - a.v[0] * b.v[2], a.v[0] * b.v[1] - a.v[1] * b.v[0] } };
}

/* URDF rpy: fixed-axis roll, pitch, yaw, R = Rz(yaw) Ry(pitch) Rx(roll). */
static dm3_t rpy_matrix(const double r, const double p, const double y)
{
    const double cr = cos(r), sr = sin(r), cp = cos(p), sp = sin(p), cy = cos(y), sy = sin(y);
    return (dm3_t){ { { cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr },
                      { sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr },
                      { -sp, cp * sr, cp * cr } } };
}

/* Rodrigues: rotation by theta about the unit vector k. */
static dm3_t axis_angle(const dv3_t k, const double theta)
{
    const double c = cos(theta), s = sin(theta), t = 1.0 - c;
    const double x = k.v[0], y = k.v[1], z = k.v[2];
    return (dm3_t){ { { c + t * x * x, t * x * y - s * z, t * x * z + s * y },
                      { t * x * y + s * z, c + t * y * y, t * y * z - s * x },
                      { t * x * z - s * y, t * y * z + s * x, c + t * z * z } } };
}

/* A rotation whose z column is the unit vector z; x is the coordinate axis least aligned with
 * z (the first on ties) made orthogonal to it, y = z x x. */
static dm3_t frame_with_z(const dv3_t z)
{
    if (z.v[0] == 0.0 && z.v[1] == 0.0 && z.v[2] == 1.0) {
        return IDENTITY;
    }
    int best = 0;
    for (int k = 1; k < 3; k++) {
        if (fabs(z.v[k]) < fabs(z.v[best])) {
            best = k;
        }
    }
    dv3_t e = { { 0.0, 0.0, 0.0 } };
    e.v[best] = 1.0;
    dv3_t x = vsub(e, vscale(z, dot(e, z)));
    x = vscale(x, 1.0 / sqrt(dot(x, x)));
    const dv3_t y = cross(z, x);
    dm3_t R;
    for (int r = 0; r < 3; r++) {
        R.m[r][0] = x.v[r];
        R.m[r][1] = y.v[r];
        R.m[r][2] = z.v[r];
    }
    return R;
}

static dm3_t rotate_tensor(const dm3_t *R, const dm3_t *I)
{
    const dm3_t RI = mat_mul(R, I);
    const dm3_t Rt = transpose(R);
    return mat_mul(&RI, &Rt);
}

/* m (r.r E - r r^T): the tensor of a point mass m at r. */
static dm3_t steiner(const double m, const dv3_t r)
{
    const double rr = dot(r, r);
    dm3_t S;
    for (int a = 0; a < 3; a++) {
        for (int b = 0; b < 3; b++) {
            S.m[a][b] = m * ((a == b ? rr : 0.0) - r.v[a] * r.v[b]);
        }
    }
    return S;
}

/* ---------------------------------------------------------------- the XML tree */
typedef struct xnode {
    const char *tag;
    const char **attrs; /* name, value, ..., NULL */
    int line;
    struct xnode *first, *last, *next;
} xnode_t;

typedef struct {
    const char *path;
    const rtd_urdf_opts_t *opts;
    arena_t tmp;   /* everything of this load */
    arena_t *keep; /* what the result owns */
    jmp_buf fail;
    rtd_err_t code;
    char *err;
    size_t err_len;
    /* XML reading */
    XML_Parser parser;
    xnode_t *root;
    xnode_t *stack[256];
    int depth;
    int too_deep;
} ctx_t;

static void *alloc_in(ctx_t *c, arena_t *a, const size_t size)
{
    chunk_t *const k = malloc(sizeof(chunk_t) + size);
    if (k == NULL) {
        snprintf(c->err, c->err_len, "%s: out of memory", c->path);
        c->code = RTD_E_ARG;
        longjmp(c->fail, 1);
    }
    memset(k->data, 0, size);
    k->prev = a->last;
    a->last = k;
    return k->data;
}

static void *tmp_alloc(ctx_t *c, const size_t n, const size_t size) { return alloc_in(c, &c->tmp, n * size); }

static char *str_in(ctx_t *c, arena_t *a, const char *s)
{
    const size_t n = strlen(s) + 1;
    char *const d = alloc_in(c, a, n);
    memcpy(d, s, n);
    return d;
}

static void vfail(ctx_t *c, const rtd_err_t code, const int line, const char *element, const char *fmt, va_list ap)
{
    char reason[512];
    vsnprintf(reason, sizeof reason, fmt, ap);
    if (line > 0) {
        snprintf(c->err, c->err_len, "%s:%d: %s: %s", c->path, line, element, reason);
    } else {
        snprintf(c->err, c->err_len, "%s: %s: %s", c->path, element, reason);
    }
    c->code = code;
    longjmp(c->fail, 1);
}

__attribute__((format(printf, 4, 5), noreturn)) static void fail(ctx_t *c, const xnode_t *node, const char *element, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vfail(c, RTD_E_URDF, node ? node->line : 0, element, fmt, ap);
    va_end(ap);
    abort(); /* not reached */
}

__attribute__((format(printf, 5, 6), noreturn)) static void fail_code(ctx_t *c, const rtd_err_t code, const int line, const char *element,
                                                                    const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vfail(c, code, line, element, fmt, ap);
    va_end(ap);
    abort();
}

static void default_warn(void *ctx, const char *msg)
{
    (void)ctx;
    fprintf(stderr, "warning: %s\n", msg);
}

/* A warning "FILE:LINE: ELEMENT: REASON"; with RTD_URDF_STRICT the load fails with it instead. */
__attribute__((format(printf, 5, 6))) static void warn(ctx_t *c, const rtd_err_t strict_code, const int line, const char *element,
                                                     const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (c->opts->flags & RTD_URDF_STRICT) {
        vfail(c, strict_code, line, element, fmt, ap);
    }
    char reason[512], msg[1024];
    vsnprintf(reason, sizeof reason, fmt, ap);
    va_end(ap);
    if (line > 0) {
        snprintf(msg, sizeof msg, "%s:%d: %s: %s", c->path, line, element, reason);
    } else {
        snprintf(msg, sizeof msg, "%s: %s: %s", c->path, element, reason);
    }
    if (c->opts->warn) {
        c->opts->warn(c->opts->warn_ctx, msg);
    } else {
        default_warn(NULL, msg);
    }
}

static void XMLCALL on_start(void *ud, const XML_Char *tag, const XML_Char **attrs)
{
    ctx_t *const c = ud;
    if (c->too_deep || c->depth == (int)(sizeof c->stack / sizeof c->stack[0])) {
        c->too_deep = 1;
        XML_StopParser(c->parser, XML_FALSE);
        return;
    }
    xnode_t *const n = tmp_alloc(c, 1, sizeof *n);
    n->tag = str_in(c, &c->tmp, tag);
    n->line = (int)XML_GetCurrentLineNumber(c->parser);
    int k = 0;
    while (attrs[k]) {
        k++;
    }
    n->attrs = tmp_alloc(c, (size_t)k + 1, sizeof *n->attrs);
    for (int i = 0; i < k; i++) {
        n->attrs[i] = str_in(c, &c->tmp, attrs[i]);
    }
    if (c->depth > 0) {
        xnode_t *const p = c->stack[c->depth - 1];
        if (p->last) {
            p->last->next = n;
        } else {
            p->first = n;
        }
        p->last = n;
    } else if (!c->root) {
        c->root = n;
    }
    c->stack[c->depth++] = n;
}

static void XMLCALL on_end(void *ud, const XML_Char *tag)
{
    ctx_t *const c = ud;
    (void)tag;
    if (c->depth > 0) {
        c->depth--;
    }
}

static char *read_file(ctx_t *c, size_t *len)
{
    FILE *const f = fopen(c->path, "rb");
    if (f == NULL) {
        fail(c, NULL, "file", "cannot read: %s", strerror(errno));
    }
    /* a file or a pipe of a sane size: a directory fails late, a device (/dev/zero) would fill
     * the memory */
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !(S_ISREG(st.st_mode) || S_ISFIFO(st.st_mode))) {
        const int dir = S_ISDIR(st.st_mode);
        fclose(f);
        fail(c, NULL, "file", dir ? "is a directory" : "is neither a file nor a pipe (a device?)");
    }
    if (S_ISREG(st.st_mode) && st.st_size > RTD_URDF_MAX_BYTES) {
        fclose(f);
        fail(c, NULL, "file", "is %lld bytes, more than the %d MiB a robot description is allowed", (long long)st.st_size,
             RTD_URDF_MAX_BYTES >> 20);
    }
    size_t cap = S_ISREG(st.st_mode) ? (size_t)st.st_size + 1 : 65536, n = 0;
    char *buf = NULL;
    for (;;) {
        if (cap > (size_t)RTD_URDF_MAX_BYTES + 1) {
            fclose(f);
            fail(c, NULL, "file", "more than the %d MiB a robot description is allowed", RTD_URDF_MAX_BYTES >> 20);
        }
        char *const nb = tmp_alloc(c, cap, 1);
        if (buf) {
            memcpy(nb, buf, n);
        }
        buf = nb;
        n += fread(buf + n, 1, cap - n, f);
        if (n < cap) {
            break;
        }
        cap *= 2;
    }
    const int bad = ferror(f);
    fclose(f);
    if (bad) {
        fail(c, NULL, "file", "cannot read: I/O error");
    }
    *len = n;
    return buf;
}

static void parse_xml(ctx_t *c)
{
    size_t len;
    const char *const data = read_file(c, &len);
    c->parser = XML_ParserCreate(NULL);
    if (c->parser == NULL) {
        fail(c, NULL, "XML", "cannot create a parser");
    }
    XML_SetUserData(c->parser, c);
    XML_SetElementHandler(c->parser, on_start, on_end);
    const enum XML_Status st = XML_Parse(c->parser, data, (int)len, XML_TRUE);
    const int line = (int)XML_GetErrorLineNumber(c->parser);
    const char *const why = XML_ErrorString(XML_GetErrorCode(c->parser));
    XML_ParserFree(c->parser);
    c->parser = NULL;
    if (c->too_deep) {
        fail_code(c, RTD_E_URDF, line, "XML", "elements nested more than %d deep", (int)(sizeof c->stack / sizeof c->stack[0]));
    }
    if (st != XML_STATUS_OK || c->root == NULL) {
        fail_code(c, RTD_E_URDF, line, "XML", "not well-formed: %s", why ? why : "no element found");
    }
}

static const char *attr(const xnode_t *n, const char *name)
{
    for (int k = 0; n->attrs[k]; k += 2) {
        if (strcmp(n->attrs[k], name) == 0) {
            return n->attrs[k + 1];
        }
    }
    return NULL;
}

static const xnode_t *find(const xnode_t *n, const char *tag)
{
    for (const xnode_t *k = n->first; k; k = k->next) {
        if (strcmp(k->tag, tag) == 0) {
            return k;
        }
    }
    return NULL;
}

/* ---------------------------------------------------------------- numbers */
/* ^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$ */
static int is_number(const char *s, const size_t n)
{
    size_t i = 0, digits = 0;
    if (i < n && (s[i] == '+' || s[i] == '-')) {
        i++;
    }
    while (i < n && s[i] >= '0' && s[i] <= '9') {
        i++, digits++;
    }
    if (i < n && s[i] == '.') {
        i++;
        while (i < n && s[i] >= '0' && s[i] <= '9') {
            i++, digits++;
        }
    }
    if (digits == 0) {
        return 0;
    }
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        i++;
        if (i < n && (s[i] == '+' || s[i] == '-')) {
            i++;
        }
        size_t exp = 0;
        while (i < n && s[i] >= '0' && s[i] <= '9') {
            i++, exp++;
        }
        if (exp == 0) {
            return 0;
        }
    }
    return i == n;
}

static int is_space(const char ch) { return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r' || ch == '\v' || ch == '\f'; }

/* Parse s[0..n) (surrounding white space ignored) as a finite number. */
static int parse_number(const char *s, size_t n, double *out)
{
    while (n > 0 && is_space(*s)) {
        s++, n--;
    }
    while (n > 0 && is_space(s[n - 1])) {
        n--;
    }
    if (n == 0 || n > 400 || !is_number(s, n)) {
        return -1;
    }
    char buf[408];
    memcpy(buf, s, n);
    buf[n] = '\0';
    *out = strtod(buf, NULL);
    return isfinite(*out) ? 0 : -2;
}

/* One number of attribute attr_name (text: the number's own text; whole: the attribute's value
 * when text is one of its parts, else NULL). */
static double number(ctx_t *c, const xnode_t *node, const char *element, const char *attr_name, const char *text, const size_t n,
                     const char *whole)
{
    double v;
    const int r = parse_number(text, n, &v);
    if (r == 0) {
        return v;
    }
    const char *const why = r == -1 ? "is not a number" : "is not finite";
    if (whole) {
        size_t a = 0, b = n;
        while (a < b && is_space(text[a])) {
            a++;
        }
        while (b > a && is_space(text[b - 1])) {
            b--;
        }
        fail(c, node, element, "%s=\"%s\": '%.*s' %s", attr_name, whole, (int)(b - a), text + a, why);
    }
    fail(c, node, element, "%s=\"%s\" %s", attr_name, text, why);
}

static double scalar_or(ctx_t *c, const xnode_t *node, const char *element, const char *name, const double dflt)
{
    const char *const s = attr(node, name);
    return s ? number(c, node, element, name, s, strlen(s), NULL) : dflt;
}

static double scalar_req(ctx_t *c, const xnode_t *node, const char *element, const char *name)
{
    const char *const s = attr(node, name);
    if (!s) {
        fail(c, node, element, "attribute %s is missing", name);
    }
    return number(c, node, element, name, s, strlen(s), NULL);
}

static dv3_t vector(ctx_t *c, const xnode_t *node, const char *element, const char *name, const dv3_t dflt)
{
    const char *const s = attr(node, name);
    if (!s) {
        return dflt;
    }
    const char *part[3];
    size_t len[3];
    int k = 0;
    for (const char *p = s; *p;) {
        while (*p && is_space(*p)) {
            p++;
        }
        if (!*p) {
            break;
        }
        const char *const start = p;
        while (*p && !is_space(*p)) {
            p++;
        }
        if (k < 3) {
            part[k] = start;
            len[k] = (size_t)(p - start);
        }
        k++;
    }
    if (k != 3) {
        fail(c, node, element, "%s=\"%s\" needs 3 numbers, has %d", name, s, k);
    }
    dv3_t v;
    for (int i = 0; i < 3; i++) {
        v.v[i] = number(c, node, element, name, part[i], len[i], s);
    }
    return v;
}

/* (R, p) of an <origin> child, identity when missing. */
static void origin(ctx_t *c, const xnode_t *parent, const char *element, dm3_t *R, dv3_t *p)
{
    const xnode_t *const o = find(parent, "origin");
    if (!o) {
        *R = IDENTITY;
        *p = (dv3_t){ { 0.0, 0.0, 0.0 } };
        return;
    }
    char el[300];
    snprintf(el, sizeof el, "<origin> of %.250s", element);
    const dv3_t zero = { { 0.0, 0.0, 0.0 } };
    *p = vector(c, o, el, "xyz", zero);
    const dv3_t rpy = vector(c, o, el, "rpy", zero);
    *R = rpy_matrix(rpy.v[0], rpy.v[1], rpy.v[2]);
}

/* ---------------------------------------------------------------- the robot */
#define XACRO_HINT "xacro input: expand it first (xacro FILE.urdf.xacro > FILE.urdf)"

static void check_not_xacro(ctx_t *c, const xnode_t *n)
{
    /* pre-order, the tree's own links as the stack: a node's children, then its next sibling */
    const xnode_t *stack[2 * (sizeof c->stack / sizeof c->stack[0]) + 2];
    int top = 0;
    stack[top++] = n;
    while (top > 0) {
        const xnode_t *const k = stack[--top];
        char el[300];
        if (strncmp(k->tag, "xacro:", 6) == 0) {
            snprintf(el, sizeof el, "<%.200s>", k->tag);
            fail(c, k, el, XACRO_HINT);
        }
        for (int a = 0; k->attrs[a]; a += 2) {
            const char *const v = k->attrs[a + 1];
            if (strstr(v, "${") || strstr(v, "$(")) {
                snprintf(el, sizeof el, "<%.100s> attribute %.60s=\"%.100s\"", k->tag, k->attrs[a], v);
                fail(c, k, el, XACRO_HINT);
            }
        }
        if (k->next && k != n) {
            stack[top++] = k->next;
        }
        if (k->first) {
            stack[top++] = k->first;
        }
    }
}

typedef struct {
    const xnode_t *node;
    const char *name;
    int parent_joint; /* joint index, -1 for a root */
    int body;         /* -1: the fixed base */
    dm3_t R;          /* placement in the body */
    dv3_t p;
} ulink_t;

typedef struct {
    const xnode_t *node;
    const char *name;
    const char *type;
    int parent, child; /* link indices */
} ujoint_t;

typedef struct {
    int joint;       /* joint index */
    int parent_body; /* -1: base */
    int prismatic, continuous;
    dm3_t E;
    dv3_t p;
    double q_min, q_max, q_soft_min, q_soft_max, qd_max, tau_max, damping, coulomb, armature, mass;
    dv3_t com;
    dm3_t I;
    unsigned flags;
} body_t;

typedef struct {
    ulink_t *links;
    int n_links;
    ujoint_t *joints;
    int n_joints;
    const char *robot;
    int base;
    int *dfs;
    body_t *bodies;
    int n_bodies;
} robot_t;

static int link_index(const robot_t *r, const char *name)
{
    for (int i = 0; i < r->n_links; i++) {
        if (strcmp(r->links[i].name, name) == 0) {
            return i;
        }
    }
    return -1;
}

static int joint_index(const robot_t *r, const char *name)
{
    for (int i = 0; i < r->n_joints; i++) {
        if (strcmp(r->joints[i].name, name) == 0) {
            return i;
        }
    }
    return -1;
}

static const rtd_urdf_joint_value_t *named(const rtd_urdf_joint_value_t *v, const size_t n, const char *joint)
{
    for (size_t k = 0; k < n; k++) {
        if (strcmp(v[k].joint, joint) == 0) {
            return &v[k];
        }
    }
    return NULL;
}

static void collect(ctx_t *c, robot_t *r)
{
    const xnode_t *const root = c->root;
    int nl = 0, nj = 0;
    for (const xnode_t *k = root->first; k; k = k->next) {
        nl += strcmp(k->tag, "link") == 0;
        nj += strcmp(k->tag, "joint") == 0;
    }
    r->links = tmp_alloc(c, (size_t)nl + 1, sizeof *r->links);
    r->joints = tmp_alloc(c, (size_t)nj + 1, sizeof *r->joints);
    for (const xnode_t *k = root->first; k; k = k->next) {
        const int is_link = strcmp(k->tag, "link") == 0;
        if (!is_link && strcmp(k->tag, "joint") != 0) {
            continue;
        }
        const char *const name = attr(k, "name");
        char el[300];
        if (!name || !*name) {
            snprintf(el, sizeof el, "<%s>", k->tag);
            fail(c, k, el, "has no name");
        }
        const int prior = is_link ? link_index(r, name) : joint_index(r, name);
        if (prior >= 0) {
            snprintf(el, sizeof el, "%s '%.200s'", k->tag, name);
            fail(c, k, el, "a second %s of this name (first on line %d)", k->tag,
                 is_link ? r->links[prior].node->line : r->joints[prior].node->line);
        }
        if (is_link) {
            r->links[r->n_links++] = (ulink_t){ .node = k, .name = name, .parent_joint = -1, .body = -1 };
        } else {
            r->joints[r->n_joints++] = (ujoint_t){ .node = k, .name = name };
        }
    }
    if (r->n_links == 0) {
        char el[300];
        snprintf(el, sizeof el, *r->robot ? "robot '%.200s'" : "<robot>", r->robot);
        fail(c, root, el, "has no links");
    }
}

static void check_option_names(ctx_t *c, const robot_t *r, const char *option, const rtd_urdf_joint_value_t *v, const size_t n)
{
    const char *first = NULL; /* the first unknown name in sorted order */
    for (size_t k = 0; k < n; k++) {
        if (joint_index(r, v[k].joint) < 0 && (!first || strcmp(v[k].joint, first) < 0)) {
            first = v[k].joint;
        }
    }
    if (first) {
        char el[300];
        snprintf(el, sizeof el, "%s %.200s", option, first);
        fail(c, NULL, el, "no joint of this name in the file");
    }
}

static int is_locked(const ctx_t *c, const char *joint) { return named(c->opts->locks, c->opts->n_locks, joint) != NULL; }

static void connect_joint(ctx_t *c, robot_t *r, const int ji)
{
    ujoint_t *const j = &r->joints[ji];
    char el[300];
    snprintf(el, sizeof el, "joint '%.200s'", j->name);
    const char *const jt = attr(j->node, "type");
    if (jt && (strcmp(jt, "floating") == 0 || strcmp(jt, "planar") == 0)) {
        fail(c, j->node, el, "%s joints are not supported: rtdyn models a fixed-base robot", jt);
    }
    if (!jt || !*jt) {
        fail(c, j->node, el, "has no type");
    }
    if (strcmp(jt, "revolute") && strcmp(jt, "continuous") && strcmp(jt, "prismatic") && strcmp(jt, "fixed")) {
        fail(c, j->node, el, "unknown joint type '%.100s'", jt);
    }
    j->type = jt;
    static const char *const ends[2] = { "parent", "child" };
    int idx[2];
    for (int k = 0; k < 2; k++) {
        const xnode_t *const e = find(j->node, ends[k]);
        const char *const ln = e ? attr(e, "link") : NULL;
        if (!ln || !*ln) {
            fail(c, e ? e : j->node, el, "has no <%s link=...>", ends[k]);
        }
        idx[k] = link_index(r, ln);
        if (idx[k] < 0) {
            fail(c, e, el, "unknown %s link '%.200s'", ends[k], ln);
        }
    }
    const char *const child = r->links[idx[1]].name;
    if (idx[0] == idx[1]) {
        fail(c, j->node, el, "link '%.200s' is its own parent: a loop", child);
    }
    if (r->links[idx[1]].parent_joint >= 0) {
        fail(c, j->node, el, "link '%.200s' is already the child of joint '%.200s': a closed loop (a link has one parent in a tree)",
             child, r->joints[r->links[idx[1]].parent_joint].name);
    }
    const xnode_t *const mimic = find(j->node, "mimic");
    const int fixed = strcmp(jt, "fixed") == 0;
    if (mimic && !fixed && !is_locked(c, j->name)) {
        /* Pinocchio's default (buildModelFromUrdf, mimic=False) does the same. */
        warn(c, RTD_E_URDF, mimic->line, el,
             "its <mimic> is ignored: the joint moves on its own, as in Pinocchio's default model "
             "(--lock %.200s[=value] holds it instead)", j->name);
    }
    if (named(c->opts->armature, c->opts->n_armature, j->name) && (fixed || is_locked(c, j->name))) {
        fail(c, j->node, el, "--armature names a joint that does not move (fixed or locked)");
    }
    j->parent = idx[0];
    j->child = idx[1];
    r->links[idx[1]].parent_joint = ji;
}

/* Depth-first link order from the one root, children in the file order of their joints. */
static void order_links(ctx_t *c, robot_t *r)
{
    int base = -1;
    for (int i = 0; i < r->n_links; i++) {
        if (r->links[i].parent_joint >= 0) {
            continue;
        }
        if (base >= 0) {
            char el[300], names[400] = "";
            size_t used = 0;
            for (int k = 0; k < r->n_links && used < sizeof names - 4; k++) {
                if (r->links[k].parent_joint < 0) {
                    used += (size_t)snprintf(names + used, sizeof names - used, "%s%s", used ? ", " : "", r->links[k].name);
                }
            }
            snprintf(el, sizeof el, "link '%.200s'", r->links[i].name);
            fail(c, r->links[i].node, el, "several root links (%s): a URDF is one tree with one root", names);
        }
        base = i;
    }
    if (base < 0) {
        char el[300];
        snprintf(el, sizeof el, "joint '%.200s'", r->joints[0].name);
        fail(c, r->joints[0].node, el, "every link has a parent: the joints form a loop");
    }
    r->base = base;
    r->dfs = tmp_alloc(c, (size_t)r->n_links, sizeof *r->dfs);
    int *const stack = tmp_alloc(c, (size_t)r->n_links + 1, sizeof *stack);
    int *const seen = tmp_alloc(c, (size_t)r->n_links, sizeof *seen);
    int top = 0, n = 0;
    stack[top++] = base;
    while (top > 0) {
        const int ln = stack[--top];
        r->dfs[n++] = ln;
        seen[ln] = 1;
        for (int ji = r->n_joints - 1; ji >= 0; ji--) {
            if (r->joints[ji].parent == ln && r->links[r->joints[ji].child].parent_joint == ji) {
                stack[top++] = r->joints[ji].child;
            }
        }
    }
    if (n != r->n_links) {
        for (int i = 0; i < r->n_links; i++) {
            if (!seen[i]) {
                const ujoint_t *const j = &r->joints[r->links[i].parent_joint];
                char el[300];
                snprintf(el, sizeof el, "joint '%.200s'", j->name);
                fail(c, j->node, el, "link '%.200s' is not reachable from the root '%.200s': the joints form a loop", r->links[i].name,
                     r->links[base].name);
            }
        }
    }
}

#define UNKNOWN_NOTE "dynamics are unaffected; a controller needs the limit from its configuration"

/* Velocity or effort limit: missing or 0 is unknown (0, with a warning), negative an error. */
static double drive_limit(ctx_t *c, const xnode_t *lim, const char *lel, const char *what)
{
    const double v = scalar_or(c, lim, lel, what, NAN);
    if (v < 0) {
        fail(c, lim, lel, "%s limit %g is negative", what, v);
    }
    if (!(v > 0)) {
        warn(c, RTD_E_LIMITS, lim->line, lel, "%s limit is %s: stored as unknown (0); " UNKNOWN_NOTE, what, v == 0 ? "0" : "missing");
        return 0.0;
    }
    return v;
}

/* Limits, soft limits, damping and friction of a moving joint. */
static void read_joint_params(ctx_t *c, const ujoint_t *j, const char *el, body_t *b)
{
    const xnode_t *const lim = find(j->node, "limit");
    const int continuous = strcmp(j->type, "continuous") == 0;
    char lel[300];
    snprintf(lel, sizeof lel, "<limit> of %.250s", el);
    if (!lim && !continuous) {
        fail(c, j->node, el, "a %s joint needs a <limit effort velocity lower upper>", j->type);
    }
    if (lim) {
        b->qd_max = drive_limit(c, lim, lel, "velocity");
        b->tau_max = drive_limit(c, lim, lel, "effort");
    } else {
        warn(c, RTD_E_LIMITS, j->node->line, el, "has no <limit>: velocity and effort limits stored as unknown (0); " UNKNOWN_NOTE);
    }
    double lo = 0.0, hi = 0.0;
    if (continuous) {
        b->flags |= RTD_LINK_CONTINUOUS;
    } else {
        lo = scalar_or(c, lim, lel, "lower", 0.0);
        hi = scalar_or(c, lim, lel, "upper", 0.0);
        if (lo > hi) {
            fail(c, lim, lel, "lower %g is above upper %g", lo, hi);
        }
        if (lo == hi) {
            warn(c, RTD_E_LIMITS, lim->line, lel,
                 "lower = upper = %g: position limits stored as unknown (RTD_LINK_POS_UNKNOWN); dynamics are unaffected; "
                 "a controller needs the limits from its configuration",
                 lo);
            b->flags |= RTD_LINK_POS_UNKNOWN;
            lo = hi = 0.0;
        }
    }
    double slo = lo, shi = hi;
    const xnode_t *const sc = find(j->node, "safety_controller");
    if (sc && !b->flags) {
        char sel[300];
        snprintf(sel, sizeof sel, "<safety_controller> of %.250s", el);
        slo = scalar_or(c, sc, sel, "soft_lower_limit", lo);
        shi = scalar_or(c, sc, sel, "soft_upper_limit", hi);
        if (!(lo <= slo && slo <= shi && shi <= hi)) {
            fail(c, sc, sel, "soft limits [%g, %g] are not inside the limits [%g, %g]", slo, shi, lo, hi);
        }
    }
    b->q_min = lo, b->q_max = hi, b->q_soft_min = slo, b->q_soft_max = shi;
    const xnode_t *const dyn = find(j->node, "dynamics");
    if (dyn) {
        char dl[300];
        snprintf(dl, sizeof dl, "<dynamics> of %.250s", el);
        b->damping = scalar_or(c, dyn, dl, "damping", 0.0);
        b->coulomb = scalar_or(c, dyn, dl, "friction", 0.0);
        if (b->damping < 0 || b->coulomb < 0) {
            fail(c, dyn, dl, "damping %g and friction %g must not be negative", b->damping, b->coulomb);
        }
    }
}

static dv3_t joint_axis(ctx_t *c, const ujoint_t *j, const char *el)
{
    dv3_t axis = { { 1.0, 0.0, 0.0 } };
    const xnode_t *const a = find(j->node, "axis");
    char ael[300];
    snprintf(ael, sizeof ael, "<axis> of %.250s", el);
    if (a) {
        axis = vector(c, a, ael, "xyz", axis);
    }
    const double norm = sqrt(dot(axis, axis));
    if (!(norm > 1e-12)) {
        fail(c, a, ael, "the axis is zero");
    }
    for (int k = 0; k < 3; k++) {
        axis.v[k] = axis.v[k] / norm;
    }
    return axis;
}

/* A fixed or locked joint: the child link's placement in the parent's body. */
static void place_fixed(ctx_t *c, robot_t *r, const ujoint_t *j, const char *el, const dv3_t axis)
{
    const ulink_t *const P = &r->links[j->parent];
    ulink_t *const C = &r->links[j->child];
    dm3_t R_o, R_l = IDENTITY;
    dv3_t p_o, t_l = { { 0.0, 0.0, 0.0 } };
    origin(c, j->node, el, &R_o, &p_o);
    const rtd_urdf_joint_value_t *const lock = named(c->opts->locks, c->opts->n_locks, j->name);
    if (lock && strcmp(j->type, "fixed") != 0) {
        const double v = lock->value;
        const xnode_t *const lim = find(j->node, "limit");
        if (strcmp(j->type, "continuous") != 0 && lim) {
            char lel[300];
            snprintf(lel, sizeof lel, "<limit> of %.250s", el);
            const double lo = scalar_or(c, lim, lel, "lower", 0.0);
            const double hi = scalar_or(c, lim, lel, "upper", 0.0);
            if (lo < hi && !(lo <= v && v <= hi)) {
                fail(c, j->node, el, "--lock value %g is outside the limits [%g, %g]", v, lo, hi);
            }
        }
        if (strcmp(j->type, "prismatic") == 0) {
            t_l = vscale(axis, v);
        } else {
            R_l = axis_angle(axis, v);
        }
    }
    const dm3_t RR = mat_mul(&P->R, &R_o);
    C->R = mat_mul(&RR, &R_l);
    C->p = vadd(P->p, mat_vec(&P->R, vadd(p_o, mat_vec(&R_o, t_l))));
    C->body = P->body;
}

static void place_links(ctx_t *c, robot_t *r)
{
    r->links[r->base].R = IDENTITY;
    r->bodies = tmp_alloc(c, (size_t)r->n_links, sizeof *r->bodies);
    for (int k = 1; k < r->n_links; k++) {
        const int ln = r->dfs[k];
        const ujoint_t *const j = &r->joints[r->links[ln].parent_joint];
        char el[300];
        snprintf(el, sizeof el, "joint '%.200s'", j->name);
        const int fixed = strcmp(j->type, "fixed") == 0;
        const dv3_t axis = fixed ? (dv3_t){ { 1.0, 0.0, 0.0 } } : joint_axis(c, j, el);
        if (fixed || is_locked(c, j->name)) {
            place_fixed(c, r, j, el, axis);
            continue;
        }
        const ulink_t *const P = &r->links[j->parent];
        dm3_t R_o;
        dv3_t p_o;
        origin(c, j->node, el, &R_o, &p_o);
        const dm3_t A = frame_with_z(axis);
        body_t *const b = &r->bodies[r->n_bodies];
        b->joint = r->links[ln].parent_joint;
        b->parent_body = P->body;
        b->prismatic = strcmp(j->type, "prismatic") == 0;
        const dm3_t RR = mat_mul(&P->R, &R_o);
        b->E = mat_mul(&RR, &A);
        b->p = vadd(P->p, mat_vec(&P->R, p_o));
        const rtd_urdf_joint_value_t *const arm = named(c->opts->armature, c->opts->n_armature, j->name);
        b->armature = arm ? arm->value : 0.0;
        read_joint_params(c, j, el, b);
        r->links[ln].body = r->n_bodies++;
        r->links[ln].R = transpose(&A);
        r->links[ln].p = (dv3_t){ { 0.0, 0.0, 0.0 } };
    }
    if (r->n_bodies == 0) {
        char el[300];
        snprintf(el, sizeof el, "robot '%.200s'", r->robot);
        fail(c, c->root, el, "has no moving joint (all fixed or locked)");
    }
}

/* Is this URDF link's tensor physical? The model's own finding (rtd_model_next_warning) on a
 * one-link table holding it: every link is named, also those merged into the fixed base or into
 * a body that is consistent as a whole. */
static void check_inertia(ctx_t *c, const xnode_t *it, const char *iel, const dm3_t *I)
{
    rtd_link_t L = { .name = "", .parent = -1, .type = RTD_JOINT_REVOLUTE, .flags = RTD_LINK_CONTINUOUS };
    L.E = rtd_m3_identity();
    L.mass = rtd_one();
    L.inertia = (rtd_sym3_t){ rtd_from_double(I->m[0][0]), rtd_from_double(I->m[1][1]), rtd_from_double(I->m[2][2]),
                              rtd_from_double(I->m[0][1]), rtd_from_double(I->m[0][2]), rtd_from_double(I->m[1][2]) };
    const rtd_model_t m = { .name = "", .n = 1, .links = &L, .coulomb_v = rtd_one(), .tool_link = -1 };
    int bad = -1;
    const rtd_err_t w = rtd_model_next_warning(&m, &bad);
    if (w != RTD_OK) {
        warn(c, w, it->line, iel, "%s; Pinocchio accepts it and the dynamics use it as given; strict loading (--strict) refuses it",
             w == RTD_E_INERTIA ? "inertia is not positive semi-definite"
                                : "principal moments of inertia violate the triangle inequality (Ixx + Iyy >= Izz and so on)");
    }
}

/* The link's <inertial>, in its own coordinates: returns 0 when it has none. */
static int read_inertial(ctx_t *c, const ulink_t *link, double *m, dv3_t *com, dm3_t *I_out)
{
    const xnode_t *const inl = find(link->node, "inertial");
    if (!inl) {
        return 0;
    }
    char el[300], mel[300], iel[300];
    snprintf(el, sizeof el, "<inertial> of link '%.200s'", link->name);
    snprintf(mel, sizeof mel, "<mass> of link '%.200s'", link->name);
    snprintf(iel, sizeof iel, "<inertia> of link '%.200s'", link->name);
    const xnode_t *const mass = find(inl, "mass");
    if (!mass) {
        fail(c, inl, el, "has no <mass>");
    }
    *m = scalar_req(c, mass, mel, "value");
    if (*m < 0) {
        fail(c, mass, mel, "mass %g is negative", *m);
    }
    dm3_t R_o;
    origin(c, inl, el, &R_o, com);
    const xnode_t *const it = find(inl, "inertia");
    if (!it) {
        fail(c, inl, el, "has no <inertia>");
    }
    static const char *const keys[6] = { "ixx", "ixy", "ixz", "iyy", "iyz", "izz" };
    double v[6];
    for (int k = 0; k < 6; k++) {
        v[k] = scalar_req(c, it, iel, keys[k]);
    }
    const dm3_t I = { { { v[0], v[1], v[2] }, { v[1], v[3], v[4] }, { v[2], v[4], v[5] } } };
    check_inertia(c, it, iel, &I);
    *I_out = rotate_tensor(&R_o, &I);
    return 1;
}

/* Inertial parameters of each body, fixed children merged by Steiner's theorem. */
static void merge_bodies(ctx_t *c, robot_t *r)
{
    double *const pm = tmp_alloc(c, (size_t)r->n_links, sizeof *pm);
    dv3_t *const pc = tmp_alloc(c, (size_t)r->n_links, sizeof *pc);
    dm3_t *const pI = tmp_alloc(c, (size_t)r->n_links, sizeof *pI);
    for (int b = -1; b < r->n_bodies; b++) {
        int np = 0;
        int own = -1;
        for (int k = 0; k < r->n_links; k++) {
            const ulink_t *const L = &r->links[r->dfs[k]];
            if (L->body != b) {
                continue;
            }
            if (own < 0) {
                own = r->dfs[k];
            }
            double m;
            dv3_t c_L;
            dm3_t I_L;
            if (!read_inertial(c, L, &m, &c_L, &I_L)) {
                continue;
            }
            pm[np] = m;
            pc[np] = vadd(L->p, mat_vec(&L->R, c_L));
            pI[np] = rotate_tensor(&L->R, &I_L);
            np++;
        }
        if (b < 0) {
            continue; /* the fixed base carries no dynamics */
        }
        body_t *const B = &r->bodies[b];
        double m = 0.0;
        for (int k = 0; k < np; k++) {
            m += pm[k];
        }
        dv3_t com = { { 0.0, 0.0, 0.0 } };
        if (m > 0) {
            for (int a = 0; a < 3; a++) {
                double s = 0.0;
                for (int k = 0; k < np; k++) {
                    s += pm[k] * pc[k].v[a];
                }
                com.v[a] = s;
            }
            com = vscale(com, 1.0 / m);
        }
        dm3_t I = { { { 0.0 } } };
        for (int k = 0; k < np; k++) {
            const dm3_t S = steiner(pm[k], vsub(pc[k], com));
            for (int x = 0; x < 3; x++) {
                for (int y = 0; y < 3; y++) {
                    I.m[x][y] = I.m[x][y] + pI[k].m[x][y] + S.m[x][y];
                }
            }
        }
        if (!(m > 0) && !(c->opts->flags & RTD_URDF_ALLOW_MASSLESS)) {
            /* Pinocchio accepts it; the one model check refuses it where nothing further out
             * carries mass (a singular mass matrix). */
            const ulink_t *const L = &r->links[own];
            const xnode_t *const inl = find(L->node, "inertial");
            char el[300];
            snprintf(el, sizeof el, "link '%.200s'", L->name);
            warn(c, RTD_E_MASSLESS, inl ? inl->line : L->node->line, el,
                 "moves (joint '%.200s') but has no mass, nor has any link fixed to it (Pinocchio accepts it; the table is "
                 "valid where links further out carry mass; --allow-massless silences this, --strict refuses it)",
                 r->joints[B->joint].name);
        }
        B->mass = m;
        B->com = com;
        B->I = I;
    }
}

/* ---------------------------------------------------------------- the result */
struct rtd_urdf {
    arena_t keep;
    rtd_model_t model;
    rtd_link_t *links;
    rtd_urdf_link_info_t *info;
    const char *tip;
    const char *robot;
    const char *base;
};

static rtd_vec3_t to_v3(const dv3_t v) { return rtd_v3(rtd_from_double(v.v[0]), rtd_from_double(v.v[1]), rtd_from_double(v.v[2])); }

static rtd_mat3_t to_m3(const dm3_t *R)
{
    rtd_mat3_t o;
    for (int a = 0; a < 3; a++) {
        for (int b = 0; b < 3; b++) {
            o.m[a][b] = rtd_from_double(R->m[a][b]);
        }
    }
    return o;
}

/* A joint frame within 1e-9 of a signed permutation is one: the file's 1.57079632679 is pi/2 to
 * its printed digits, and an exact permutation lets the algorithms skip every product with 0 and
 * 1 (rtd/model.h, perm). 1e-9 is far above the rounding of 11 printed digits (5e-12) and far
 * below any rotation a robot is built with. RTD_URDF_EXACT_FRAMES keeps the file's numbers. */
#define SNAP_TOL 1e-9
static dm3_t snapped(const dm3_t *E)
{
    /* E is a rotation (a product of rotations), so entries within 1e-9 of 0 or +-1 can only
     * round to a proper signed permutation: each column keeps unit length, the columns stay
     * orthogonal and the determinant +1. rtd_model_check verifies the result all the same. */
    dm3_t S = *E;
    for (int a = 0; a < 3; a++) {
        for (int b = 0; b < 3; b++) {
            const double v = E->m[a][b], r = v > 0.5 ? 1.0 : (v < -0.5 ? -1.0 : 0.0);
            if (!(fabs(v - r) <= SNAP_TOL)) {
                return *E;
            }
            S.m[a][b] = r;
        }
    }
    return S;
}

static void fill_link(ctx_t *c, const robot_t *r, const int i, rtd_link_t *L, rtd_urdf_link_info_t *info)
{
    const body_t *const b = &r->bodies[i];
    const ujoint_t *const j = &r->joints[b->joint];
    L->name = str_in(c, c->keep, j->name);
    L->parent = (int16_t)b->parent_body;
    L->type = (uint8_t)(b->prismatic ? RTD_JOINT_PRISMATIC : RTD_JOINT_REVOLUTE);
    L->flags = (uint8_t)b->flags;
    const dm3_t E = (c->opts->flags & RTD_URDF_EXACT_FRAMES) ? b->E : snapped(&b->E);
    L->E = to_m3(&E);
    L->p = to_v3(b->p);
    L->mass = rtd_from_double(b->mass);
    L->com = to_v3(b->com);
    L->inertia = (rtd_sym3_t){ rtd_from_double(b->I.m[0][0]), rtd_from_double(b->I.m[1][1]), rtd_from_double(b->I.m[2][2]),
                               rtd_from_double(b->I.m[0][1]), rtd_from_double(b->I.m[0][2]), rtd_from_double(b->I.m[1][2]) };
    L->armature = rtd_from_double(b->armature);
    L->damping = rtd_from_double(b->damping);
    L->coulomb = rtd_from_double(b->coulomb);
    L->q_min = rtd_from_double(b->q_min);
    L->q_max = rtd_from_double(b->q_max);
    L->q_soft_min = rtd_from_double(b->q_soft_min);
    L->q_soft_max = rtd_from_double(b->q_soft_max);
    L->qd_max = rtd_from_double(b->qd_max);
    L->tau_max = rtd_from_double(b->tau_max);
    rtd_link_derive(L);
    info->urdf_type = str_in(c, c->keep, j->type);
    info->line = j->node->line;
    int n = 0;
    for (int k = 0; k < r->n_links; k++) {
        n += r->links[k].body == i;
    }
    const char **const names = alloc_in(c, c->keep, (size_t)n * sizeof *names);
    info->n_links = 0;
    for (int k = 0; k < r->n_links; k++) {
        const ulink_t *const ul = &r->links[r->dfs[k]];
        if (ul->body == i) {
            names[info->n_links++] = str_in(c, c->keep, ul->name);
        }
    }
    info->links = names;
}

static void set_tool(ctx_t *c, const robot_t *r, rtd_urdf_t *u)
{
    int tip = -1;
    if (c->opts->tip) {
        tip = link_index(r, c->opts->tip);
        if (tip < 0) {
            char el[300];
            snprintf(el, sizeof el, "--tip %.200s", c->opts->tip);
            fail(c, NULL, el, "no link of this name in the file");
        }
    } else {
        for (int k = 0; k < r->n_links; k++) {
            if (r->links[r->dfs[k]].body >= 0) {
                tip = r->dfs[k];
            }
        }
    }
    const ulink_t *const T = &r->links[tip];
    if (T->body < 0) {
        char el[300];
        snprintf(el, sizeof el, "link '%.200s'", T->name);
        fail(c, T->node, el, "the tip is fixed to the base: it has no tool frame to move");
    }
    u->model.tool_link = (int16_t)T->body;
    u->model.tool_R = to_m3(&T->R);
    u->model.tool_p = to_v3(T->p);
    u->tip = str_in(c, c->keep, T->name);
}

static void check_model(ctx_t *c, rtd_urdf_t *u)
{
    int bad;
    const rtd_err_t e = rtd_model_check(&u->model, &bad);
    if (e != RTD_OK) {
        char el[300];
        if (bad >= 0) {
            snprintf(el, sizeof el, "joint '%.200s'", u->links[bad].name);
            if (e == RTD_E_MASSLESS) {
                fail_code(c, e, u->info[bad].line, el,
                          "fails rtd_model_check: %s: lock it (--lock %.200s, or `lock =` in a configuration) or give its "
                          "link an <inertial>", rtd_err_str(e), u->links[bad].name);
            }
            fail_code(c, e, u->info[bad].line, el, "fails rtd_model_check: %s", rtd_err_str(e));
        }
        snprintf(el, sizeof el, "robot '%.200s'", u->robot);
        if (e == RTD_E_TOO_MANY_LINKS) {
            fail_code(c, e, c->root->line, el, "%d moving joints, more than the %d a table holds (RTD_MODEL_MAX_N): lock some",
                      u->model.n, RTD_MODEL_MAX_N);
        }
        fail_code(c, e, c->root->line, el, "fails rtd_model_check: %s", rtd_err_str(e));
    }
    rtd_err_t w;
    for (int i = -1; (w = rtd_model_next_warning(&u->model, &i)) != RTD_OK;) {
        if (u->info[i].n_links == 1) {
            continue; /* a body of one URDF link: named already, at its <inertia> (check_inertia) */
        }
        char el[300];
        snprintf(el, sizeof el, "joint '%.200s'", u->links[i].name);
        warn(c, w, u->info[i].line, el,
             "%s (link '%.200s'%s); Pinocchio accepts it and the dynamics use it as given; strict loading (--strict) refuses it",
             w == RTD_E_TRIANGLE ? "principal moments of inertia violate the triangle inequality (Ixx + Iyy >= Izz and so on)"
                                 : rtd_err_str(w),
             u->info[i].links[0], u->info[i].n_links > 1 ? " with the links fixed to it" : "");
    }
}

/* ---------------------------------------------------------------- quantisation */
/* What a Q(32-F).F build of the table loses (rtd/quant.h, the one rule): a warning past 1 % of a
 * parameter's scale, an error past 25 % or on saturation, at the joint's line. */
static void check_quantisation(ctx_t *c, const rtd_urdf_t *u, const int frac)
{
    rtd_quant_t q;
    const rtd_quant_verdict_t v = rtd_quant_check(&u->model, frac, &q);
    if (v == RTD_QUANT_OK) {
        return;
    }
    char el[300];
    int line = 0;
    if (q.link >= 0) {
        snprintf(el, sizeof el, "joint '%.200s'", u->links[q.link].name);
        line = u->info[q.link].line;
    } else {
        snprintf(el, sizeof el, "robot '%.200s'", u->robot);
    }
    if (v == RTD_QUANT_REFUSED) {
        fail_code(c, RTD_E_URDF, line, el, "%s", q.message);
    }
    warn(c, RTD_E_URDF, line, el, "%s", q.message);
}

/* ---------------------------------------------------------------- the calls */
/* ---------------------------------------------------------------- what is read, and what is not */
/* The elements and attributes this reader uses, per element: anything else inside them is a
 * typo or misplaced (<orgin>, uper="1", a <joint> inside a <link>) and would silently fall back
 * to a default, so it gets a warning (strict loading refuses it). Elements of other tools
 * (<visual>, <collision>, <gazebo>, <transmission>, ...) are not looked into. */
typedef struct {
    const char *parent, *tag;
    const char *attrs;    /* space-separated; NULL: not checked */
    const char *children; /* space-separated tags read inside it; NULL: not checked */
} known_t;

static const known_t KNOWN[] = {
    { "robot", "link", "name", "inertial visual collision" },
    { "robot", "joint", "name type", "origin parent child axis calibration dynamics limit safety_controller mimic" },
    { "link", "inertial", "", "origin mass inertia" },
    { "inertial", "origin", "xyz rpy", "" },
    { "inertial", "mass", "value", "" },
    { "inertial", "inertia", "ixx ixy ixz iyy iyz izz", "" },
    { "joint", "origin", "xyz rpy", "" },
    { "joint", "parent", "link", "" },
    { "joint", "child", "link", "" },
    { "joint", "axis", "xyz", "" },
    { "joint", "limit", "lower upper effort velocity", "" },
    { "joint", "dynamics", "damping friction", "" },
    { "joint", "safety_controller", "soft_lower_limit soft_upper_limit k_position k_velocity", "" },
    { "joint", "mimic", "joint multiplier offset", "" },
    { "joint", "calibration", NULL, NULL },
};

static int in_list(const char *list, const char *word)
{
    const size_t n = strlen(word);
    for (const char *p = list; p && *p;) {
        const char *const end = strchr(p, ' ');
        const size_t len = end ? (size_t)(end - p) : strlen(p);
        if (len == n && strncmp(p, word, n) == 0) {
            return 1;
        }
        p = end ? end + 1 : p + len;
    }
    return 0;
}

static const known_t *known(const char *parent, const char *tag)
{
    for (size_t k = 0; k < sizeof KNOWN / sizeof KNOWN[0]; k++) {
        if (strcmp(KNOWN[k].parent, parent) == 0 && strcmp(KNOWN[k].tag, tag) == 0) {
            return &KNOWN[k];
        }
    }
    return NULL;
}

/* One kind of thing not read (an attribute of an element, or an element inside another),
 * counted: a file that carries an extension everywhere gets one line for it, not hundreds. */
typedef struct {
    const char *where, *what; /* element and its attributes ('a', 'b'), or parent and child element */
    int is_attr, count, line; /* is_attr: 1 one attribute, 2 several, 0 an element */
    char owner[260];          /* of the first */
} unread_t;

typedef struct {
    unread_t u[32];
    int n, more;
} unread_list_t;

static void note_unread(unread_list_t *L, const char *where, const char *what, const int is_attr, const int line,
                        const char *owner)
{
    for (int k = 0; k < L->n; k++) {
        if (L->u[k].is_attr == is_attr && strcmp(L->u[k].where, where) == 0 && strcmp(L->u[k].what, what) == 0) {
            L->u[k].count++;
            return;
        }
    }
    if (L->n == (int)(sizeof L->u / sizeof L->u[0])) {
        L->more++;
        return;
    }
    unread_t *const u = &L->u[L->n++];
    *u = (unread_t){ .where = where, .what = what, .is_attr = is_attr, .count = 1, .line = line };
    snprintf(u->owner, sizeof u->owner, "%s", owner);
}

static void lint_element(ctx_t *c, unread_list_t *L, const xnode_t *n, const known_t *kn, const char *owner)
{
    char names[400] = ""; /* the element's unknown attributes, one line for all of them */
    int n_names = 0;
    for (int k = 0; kn->attrs && n->attrs[k]; k += 2) {
        if (!in_list(kn->attrs, n->attrs[k]) && !strchr(n->attrs[k], ':')) {
            const size_t used = strlen(names);
            snprintf(names + used, sizeof names - used, "%s'%.60s'", n_names++ ? ", " : "", n->attrs[k]);
        }
    }
    if (n_names) {
        char *const copy = tmp_alloc(c, strlen(names) + 1, 1);
        memcpy(copy, names, strlen(names) + 1);
        note_unread(L, n->tag, copy, n_names > 1 ? 2 : 1, n->line, owner);
    }
    for (const xnode_t *k = n->first; kn->children && k; k = k->next) {
        if (!in_list(kn->children, k->tag)) {
            if (strcmp(n->tag, "link") != 0) { /* a link carries other tools' elements (<contact>, ...) */
                note_unread(L, n->tag, k->tag, 0, k->line, owner);
            }
            continue;
        }
        for (const xnode_t *d = n->first; d != k; d = d->next) {
            if (strcmp(d->tag, k->tag) == 0 && known(n->tag, k->tag) && strcmp(k->tag, "visual") && strcmp(k->tag, "collision")) {
                char kel[300];
                snprintf(kel, sizeof kel, "<%.40s> of %.250s", k->tag, owner);
                warn(c, RTD_E_URDF, k->line, kel, "a second one is ignored (the first, line %d, counts)", d->line);
                break;
            }
        }
        const known_t *const kk = known(n->tag, k->tag);
        if (kk) {
            lint_element(c, L, k, kk, owner);
        }
    }
}

static void report_unread(ctx_t *c, const unread_list_t *L)
{
    for (int k = 0; k < L->n; k++) {
        const unread_t *const u = &L->u[k];
        char el[300];
        snprintf(el, sizeof el, "<%.40s> of %.250s", u->is_attr ? u->where : u->what, u->owner);
        char more[64] = "";
        if (u->count > 1) {
            snprintf(more, sizeof more, " (and in %d more place%s)", u->count - 1, u->count > 2 ? "s" : "");
        }
        if (u->is_attr) {
            warn(c, RTD_E_URDF, u->line, el, "attribute%s %.300s %s not URDF's and %s ignored%s", u->is_attr > 1 ? "s" : "", u->what,
                 u->is_attr > 1 ? "are" : "is", u->is_attr > 1 ? "are" : "is", more);
        } else {
            warn(c, RTD_E_URDF, u->line, el, "is not read inside <%.40s> and is ignored%s", u->where, more);
        }
    }
    if (L->more) {
        warn(c, RTD_E_URDF, 0, "file", "%d more kinds of attributes or elements are not read", L->more);
    }
}

/* <link> and <joint> are read as children of <robot> only: one anywhere deeper is named. */
static void lint_nested(ctx_t *c, const xnode_t *n, const int depth)
{
    for (const xnode_t *k = n->first; k; k = k->next) {
        if (depth > 0 && (strcmp(k->tag, "link") == 0 || strcmp(k->tag, "joint") == 0 || strcmp(k->tag, "robot") == 0)) {
            char el[300];
            snprintf(el, sizeof el, "<%.40s> in <%.40s>", k->tag, n->tag);
            warn(c, RTD_E_URDF, k->line, el, "is not read: a URDF's links and joints are children of <robot>");
        }
        lint_nested(c, k, depth + 1);
    }
}

static void lint(ctx_t *c)
{
    unread_list_t *const L = tmp_alloc(c, sizeof *L, 1);
    memset(L, 0, sizeof *L);
    for (const xnode_t *k = c->root->first; k; k = k->next) {
        const known_t *const kn = known("robot", k->tag);
        if (kn) {
            const char *const name = attr(k, "name");
            char owner[260];
            snprintf(owner, sizeof owner, "%s '%.200s'", k->tag, name ? name : "?");
            lint_element(c, L, k, kn, owner);
        }
        if (strcmp(k->tag, "link") == 0 || strcmp(k->tag, "joint") == 0) {
            lint_nested(c, k, 1);
        } else if (strcmp(k->tag, "robot") == 0) {
            warn(c, RTD_E_URDF, k->line, "<robot> in <robot>", "is not read: one file describes one robot");
        }
    }
    report_unread(c, L);
}

static void load(ctx_t *c, rtd_urdf_t *u)
{
    const size_t plen = strlen(c->path);
    if (plen >= 6 && strcmp(c->path + plen - 6, ".xacro") == 0) {
        fail(c, NULL, "file", XACRO_HINT);
    }
    parse_xml(c);
    check_not_xacro(c, c->root);
    if (strcmp(c->root->tag, "robot") != 0) {
        char el[300];
        snprintf(el, sizeof el, "<%.200s>", c->root->tag);
        fail(c, c->root, el, "the root element is not <robot>: not a URDF");
    }
    lint(c);
    robot_t r = { .robot = attr(c->root, "name") ? attr(c->root, "name") : "" };
    collect(c, &r);
    check_option_names(c, &r, "--lock", c->opts->locks, c->opts->n_locks);
    check_option_names(c, &r, "--armature", c->opts->armature, c->opts->n_armature);
    for (int ji = 0; ji < r.n_joints; ji++) {
        connect_joint(c, &r, ji);
    }
    order_links(c, &r);
    place_links(c, &r);
    merge_bodies(c, &r);

    u->robot = str_in(c, c->keep, r.robot);
    u->base = str_in(c, c->keep, r.links[r.base].name);
    u->links = alloc_in(c, c->keep, (size_t)r.n_bodies * sizeof *u->links);
    u->info = alloc_in(c, c->keep, (size_t)r.n_bodies * sizeof *u->info);
    for (int i = 0; i < r.n_bodies; i++) {
        fill_link(c, &r, i, &u->links[i], &u->info[i]);
    }
    u->model.name = u->robot;
    u->model.n = (uint16_t)(r.n_bodies > 65535 ? 65535 : r.n_bodies);
    u->model.links = u->links;
    u->model.gravity = rtd_v3(rtd_zero(), rtd_zero(), rtd_from_double(-9.81));
    u->model.coulomb_v = rtd_from_double(c->opts->coulomb_v > 0 ? c->opts->coulomb_v : 0.01);
    set_tool(c, &r, u);
    check_model(c, u);
    if (c->opts->q_frac > 0) {
        check_quantisation(c, u, c->opts->q_frac);
    }
}

static int bad_values(const rtd_urdf_joint_value_t *v, const size_t n)
{
    if (n > 0 && v == NULL) {
        return 1;
    }
    for (size_t k = 0; k < n; k++) {
        if (v[k].joint == NULL || !isfinite(v[k].value)) {
            return 1;
        }
    }
    return 0;
}

rtd_err_t rtd_urdf_load(const char *path, const rtd_urdf_opts_t *opts, rtd_urdf_t **out, char *err, size_t err_len)
{
    static const rtd_urdf_opts_t none = { 0 };
    char dummy[1];
    if (err == NULL || err_len == 0) {
        err = dummy, err_len = sizeof dummy;
    }
    err[0] = '\0';
    if (out) {
        *out = NULL;
    }
    opts = opts ? opts : &none;
    if (path == NULL || out == NULL || bad_values(opts->locks, opts->n_locks) || bad_values(opts->armature, opts->n_armature) ||
        opts->coulomb_v < 0 || !(opts->coulomb_v == opts->coulomb_v) ||
        (opts->q_frac != 0 && (opts->q_frac < 14 || opts->q_frac > 24))) {
        snprintf(err, err_len, "%s: options: invalid (NULL path or result, a NULL joint name, coulomb_v < 0, or q_frac not 0 or 14 to 24)",
                 path ? path : "(null)");
        return RTD_E_ARG;
    }
    rtd_urdf_t *const u = calloc(1, sizeof *u);
    ctx_t *const c = calloc(1, sizeof *c);
    if (u == NULL || c == NULL) {
        free(u);
        free(c);
        snprintf(err, err_len, "%s: out of memory", path);
        return RTD_E_ARG;
    }
    c->path = path;
    c->opts = opts;
    c->keep = &u->keep;
    c->err = err;
    c->err_len = err_len;
    rtd_err_t e = RTD_OK;
    if (setjmp(c->fail) == 0) {
        load(c, u);
    } else {
        e = c->code;
        if (c->parser) {
            XML_ParserFree(c->parser);
        }
    }
    arena_free(&c->tmp);
    free(c);
    if (e != RTD_OK) {
        rtd_urdf_free(u);
        return e;
    }
    *out = u;
    return RTD_OK;
}

const rtd_model_t *rtd_urdf_model(const rtd_urdf_t *u) { return u ? &u->model : NULL; }

const char *rtd_urdf_tip(const rtd_urdf_t *u) { return u ? u->tip : NULL; }

const char *rtd_urdf_robot(const rtd_urdf_t *u) { return u ? u->robot : NULL; }

const char *rtd_urdf_base(const rtd_urdf_t *u) { return u ? u->base : NULL; }

const rtd_urdf_link_info_t *rtd_urdf_link_info(const rtd_urdf_t *u, const int i)
{
    return u && i >= 0 && i < u->model.n ? &u->info[i] : NULL;
}

int rtd_urdf_joint_index(const rtd_urdf_t *u, const char *joint)
{
    if (u == NULL || joint == NULL) {
        return -1;
    }
    for (int i = 0; i < u->model.n; i++) {
        if (strcmp(u->links[i].name, joint) == 0) {
            return i;
        }
    }
    return -1;
}

void rtd_urdf_free(rtd_urdf_t *u)
{
    if (u) {
        arena_free(&u->keep);
        free(u);
    }
}

/* s without leading and trailing white space (the end is cut in place). */
static char *trim_in_place(char *s)
{
    while (is_space(*s)) {
        s++;
    }
    size_t len = strlen(s);
    while (len > 0 && is_space(s[len - 1])) {
        s[--len] = '\0';
    }
    return s;
}

int rtd_urdf_parse_values(char *buf, rtd_urdf_joint_value_t *out, const int max, const int need_value, char *err, size_t err_len)
{
    char dummy[1];
    if (err == NULL || err_len == 0) {
        err = dummy, err_len = sizeof dummy;
    }
    err[0] = '\0';
    if (buf == NULL || (out == NULL && max > 0)) {
        snprintf(err, err_len, "invalid argument");
        return -1;
    }
    int n = 0;
    for (char *item = buf, *next; item; item = next) {
        char *const comma = strchr(item, ',');
        next = comma ? comma + 1 : NULL;
        if (comma) {
            *comma = '\0';
        }
        item = trim_in_place(item);
        if (!*item) {
            snprintf(err, err_len, n == 0 && !comma ? "no joint given" : "an empty entry (two commas, or one at an end)");
            return -1;
        }
        char *const eq = strchr(item, '=');
        const char *value = "";
        if (eq) {
            *eq = '\0';
            value = trim_in_place(eq + 1);
            item = trim_in_place(item);
            if (!*value) {
                snprintf(err, err_len, "joint '%.200s': no value after '='", item);
                return -1;
            }
        }
        if (!*item) {
            snprintf(err, err_len, "'=%.200s' names no joint", value);
            return -1;
        }
        double v = 0.0;
        if (*value || need_value) {
            double t;
            if (parse_number(value, strlen(value), &t) == -1) {
                snprintf(err, err_len, "value '%s' of joint '%s' is not a number", value, item);
                return -1;
            }
            v = strtod(value, NULL);
            if (need_value && v < 0) {
                snprintf(err, err_len, "value '%s' of joint '%s' is negative", value, item);
                return -1;
            }
            if (!isfinite(v)) {
                snprintf(err, err_len, "value '%s' of joint '%s' is not finite", value, item);
                return -1;
            }
        }
        for (int k = 0; k < n && k < max; k++) {
            if (strcmp(out[k].joint, item) == 0) {
                snprintf(err, err_len, "joint '%s' given twice", item);
                return -1;
            }
        }
        if (n >= max) {
            snprintf(err, err_len, "more than %d joints", max);
            return -1;
        }
        out[n++] = (rtd_urdf_joint_value_t){ .joint = item, .value = v };
    }
    return n;
}
