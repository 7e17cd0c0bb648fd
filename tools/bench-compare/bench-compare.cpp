// bench-compare.cpp - rtdyn against Pinocchio, same URDF files, same states, one process
// (`make bench-compare`, mk/bench-compare.mk; a report, never a test: no thresholds).
//
//   bench-compare [--rounds R] NAME URDF TIP LOCKS PINMODEL [NAME URDF TIP LOCKS PINMODEL ...]
//
// TIP and LOCKS are "-" for none. PINMODEL is Pinocchio's model of URDF (with LOCKS), written by
// pin-export.py with Pinocchio's own URDF reader; it is rebuilt here into a pinocchio::Model
// (header-only Pinocchio, g++ -O3 -march=native -DNDEBUG). rtdyn has two sides (rtd-side.c, built
// with the project's flags, linking build/f64/librtd.a as shipped): the URDF read at run time with
// rtd_urdf_load (the general code), and the same robot's table generated at build time with
// kernels (rtd-urdf2c --kernels, rtd/kernels.h: the same algorithms compiled for that table).
//
// Per robot and algorithm (rnea, gravity, crba, aba = rtd_fd, fk = tool frame pose):
//   - S random states within the joint limits (rtdyn's, from the same file), the same for all;
//     joints mapped by name (Pinocchio's q, v indices of the joint of the same name);
//   - each side is called through the same harness, a function pointer void (void *, int k);
//     an empty function through the same pointer is timed next to each side and subtracted;
//   - thread CPU time (CLOCK_THREAD_CPUTIME_ID) of batches of N calls; R interleaved rounds, the
//     three sides in an order that rotates from round to round; a ratio is the median of the
//     rounds' ratios, the ns the medians of each side's per-round ns;
//   - outputs: rtdyn into static arrays, Pinocchio into its Data fields (no per-call heap: the
//     calls are counted through malloc and the count printed);
//   - a check that they compute the same: the largest relative difference over all states
//     (max |a - b| / max |b| per output), printed for each rtdyn side against Pinocchio.
// Printed lines: "ratio ALGO ROBOT VALUE" (the run-time table's time / Pinocchio's),
// "ratio-kernels ALGO ROBOT VALUE" (the compiled table's / Pinocchio's), "ns ALGO ROBOT rtdyn X
// kernels K pinocchio Y empty E ...", "maxrel ALGO ROBOT VALUE kernels VALUE", "mallocs ALGO
// ROBOT rtdyn A pinocchio B" (both rtdyn sides together).
// Pinocchio's crba fills the upper triangle of data.M only (its API); rtd_crba both triangles.
// The check compares the upper triangle.

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include "rtd-side.h"

// ---------------------------------------------------------------- malloc counter
extern "C" void *__libc_malloc(size_t);
extern "C" void *__libc_calloc(size_t, size_t);
extern "C" void *__libc_realloc(void *, size_t);
static volatile unsigned long g_mallocs;
extern "C" void *malloc(size_t n)
{
    g_mallocs = g_mallocs + 1;
    return __libc_malloc(n);
}
extern "C" void *calloc(size_t a, size_t b)
{
    g_mallocs = g_mallocs + 1;
    return __libc_calloc(a, b);
}
extern "C" void *realloc(void *p, size_t n)
{
    g_mallocs = g_mallocs + 1;
    return __libc_realloc(p, n);
}

// ---------------------------------------------------------------- the harness
typedef void (*fn_t)(void *ctx, int k);

__attribute__((noinline)) static void empty_fn(void *ctx, int k)
{
    (void)ctx;
    (void)k;
    __asm__ volatile("" ::: "memory");
}

static double now_ns()
{
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

// N calls of f cycling over S states; the pointer goes through a volatile so the compiler
// cannot see which function it calls.
static fn_t volatile g_fn;
__attribute__((noinline)) static double time_batch(fn_t f, void *ctx, int N, int S)
{
    g_fn = f;
    fn_t fn = g_fn;
    int k = 0;
    double t0 = now_ns();
    for (int i = 0; i < N; i++) {
        fn(ctx, k);
        if (++k == S)
            k = 0;
    }
    return now_ns() - t0;
}

static double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// ---------------------------------------------------------------- the Pinocchio side
struct PinSide {
    pinocchio::Model model;
    pinocchio::Data data;
    pinocchio::FrameIndex fid = 0;
    bool has_tip = false;
    std::vector<Eigen::VectorXd> q, v, a, tau;
};

static void pin_rnea(void *c, int k)
{
    PinSide *p = static_cast<PinSide *>(c);
    pinocchio::rnea(p->model, p->data, p->q[k], p->v[k], p->a[k]);
}
static void pin_gravity(void *c, int k)
{
    PinSide *p = static_cast<PinSide *>(c);
    pinocchio::computeGeneralizedGravity(p->model, p->data, p->q[k]);
}
static void pin_crba(void *c, int k)
{
    PinSide *p = static_cast<PinSide *>(c);
    pinocchio::crba(p->model, p->data, p->q[k]);
}
static void pin_aba(void *c, int k)
{
    PinSide *p = static_cast<PinSide *>(c);
    pinocchio::aba(p->model, p->data, p->q[k], p->v[k], p->tau[k]);
}
static void pin_fk(void *c, int k)
{
    PinSide *p = static_cast<PinSide *>(c);
    pinocchio::forwardKinematics(p->model, p->data, p->q[k]);
    pinocchio::updateFramePlacement(p->model, p->data, p->fid);
}

static void die(const std::string &why)
{
    std::fprintf(stderr, "bench-compare: %s\n", why.c_str());
    std::exit(1);
}

static pinocchio::JointModel joint_of(const std::string &kind, const Eigen::Vector3d &ax, const std::string &where)
{
    using namespace pinocchio;
    int axis = -1;
    for (int i = 0; i < 3; i++)
        if (ax[i] == 1.0 && ax[(i + 1) % 3] == 0.0 && ax[(i + 2) % 3] == 0.0)
            axis = i;
    if (kind == "R") {
        if (axis == 0) return JointModelRX();
        if (axis == 1) return JointModelRY();
        if (axis == 2) return JointModelRZ();
        return JointModelRevoluteUnaligned(ax);
    }
    if (kind == "RUB") {
        if (axis == 0) return JointModelRUBX();
        if (axis == 1) return JointModelRUBY();
        if (axis == 2) return JointModelRUBZ();
        return JointModelRevoluteUnboundedUnaligned(ax);
    }
    if (kind == "P") {
        if (axis == 0) return JointModelPX();
        if (axis == 1) return JointModelPY();
        if (axis == 2) return JointModelPZ();
        return JointModelPrismaticUnaligned(ax);
    }
    die(where + ": joint type " + kind);
    return JointModelRZ();
}

// The model pin-export.py wrote: the same joints, placements and inertias Pinocchio's URDF reader
// made (the inertias are set, not appended, so no arithmetic changes a bit).
static void load_pinmodel(const std::string &path, const char *tip, PinSide &p)
{
    std::ifstream in(path);
    if (!in)
        die(path + ": cannot read");
    std::string tag;
    int ver = 0, nj = 0, nf = 0;
    in >> tag >> ver >> nj >> nf;
    if (tag != "pinmodel" || ver != 1)
        die(path + ": not a pinmodel file");
    auto rd = [&](double &x) {
        std::string s;
        in >> s;
        x = std::strtod(s.c_str(), nullptr);
    };
    auto se3 = [&]() {
        Eigen::Matrix3d R;
        Eigen::Vector3d t;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                rd(R(r, c));
        for (int i = 0; i < 3; i++)
            rd(t[i]);
        return pinocchio::SE3(R, t);
    };
    for (int j = 0; j < nj; j++) {
        std::string J, name, kind;
        unsigned long parent;
        in >> J >> name >> parent >> kind;
        if (J != "J")
            die(path + ": bad joint record");
        Eigen::Vector3d ax;
        for (int i = 0; i < 3; i++)
            rd(ax[i]);
        pinocchio::SE3 M = se3();
        double mass;
        Eigen::Vector3d c;
        Eigen::Matrix3d I;
        rd(mass);
        for (int i = 0; i < 3; i++)
            rd(c[i]);
        rd(I(0, 0)), rd(I(0, 1)), rd(I(0, 2)), rd(I(1, 1)), rd(I(1, 2)), rd(I(2, 2));
        I(1, 0) = I(0, 1), I(2, 0) = I(0, 2), I(2, 1) = I(1, 2);
        pinocchio::JointIndex id = p.model.addJoint(parent, joint_of(kind, ax, path), M, name);
        p.model.inertias[id] = pinocchio::Inertia(mass, c, pinocchio::Symmetric3(I));
    }
    for (int f = 0; f < nf; f++) {
        std::string F, name;
        unsigned long parent;
        in >> F >> name >> parent;
        if (F != "F")
            die(path + ": bad frame record");
        pinocchio::SE3 M = se3();
        if (tip && name == tip && !p.has_tip) {
            p.fid = p.model.addFrame(pinocchio::Frame(name + "#tip", parent, M, pinocchio::OP_FRAME), false);
            p.has_tip = true;
        }
    }
    if (!in)
        die(path + ": truncated");
    p.data = pinocchio::Data(p.model);
}

// ---------------------------------------------------------------- states
static unsigned long long g_rng = 0x9e3779b97f4a7c15ull;
static double uniform(double lo, double hi)
{
    unsigned long long z = (g_rng += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return lo + (hi - lo) * ((double)(z >> 11) * 0x1.0p-53);
}

struct Algo {
    const char *name;
    fn_t rtd, pin;
};

static const char help_text[] =
    "usage: bench-compare [--rounds R] NAME URDF TIP LOCKS PINMODEL [NAME URDF TIP LOCKS PINMODEL ...]\n"
    "       bench-compare -h | --help\n"
    "rtdyn against Pinocchio on the same URDF files and random states, in one process (make\n"
    "bench-compare; a report, never a test): per robot and algorithm (rnea, gravity, crba, aba, fk)\n"
    "thread CPU time of rtdyn's run-time table, of its table generated with kernels and of Pinocchio\n"
    "(header-only), an empty call subtracted, and the largest relative difference of their results.\n"
    "  --rounds R   interleaved rounds; a ratio is the median of the rounds' ratios (default 20)\n"
    "  NAME         the robot's name; its table with kernels must be compiled in (rtd_model_bc_NAME)\n"
    "  URDF         the robot file, read at run time by rtdyn's URDF reader\n"
    "  TIP, LOCKS   the tool link and the locked joints (J[=V],..., rad or m), '-' for none\n"
    "  PINMODEL     Pinocchio's model of URDF with LOCKS (tools/bench-compare/pin-export.py)\n"
    "  -h, --help   this text\n"
    "Printed: \"ratio ALGO ROBOT VALUE\" (run-time table / Pinocchio), \"ratio-kernels ALGO ROBOT VALUE\",\n"
    "\"ns ...\" (each side's ns per call), \"maxrel ...\" and \"mallocs ...\".\n"
    "Exit status: 0 done (the figures are the result: no threshold); 1 a file or model it cannot\n"
    "read; 2 a usage error.\n";

int main(int argc, char **argv)
{
    int rounds = 20;
    int a = 1;
    for (int k = 1; k < argc; k++) {
        if (!std::strcmp(argv[k], "--help") || !std::strcmp(argv[k], "-h")) {
            std::fputs(help_text, stdout);
            return 0;
        }
        if (argv[k][0] == '-' && argv[k][1] != '\0' && std::strcmp(argv[k], "--rounds")) {
            std::fprintf(stderr, "bench-compare: unknown option '%s' (bench-compare --help)\n", argv[k]);
            return 2;
        }
    }
    if (a + 1 < argc && !std::strcmp(argv[a], "--rounds"))
        rounds = std::atoi(argv[a + 1]), a += 2;
    if ((argc - a) % 5 || argc == a || rounds < 1) {
        std::fprintf(stderr, "bench-compare: give --rounds R (R >= 1) and groups of NAME URDF TIP LOCKS PINMODEL "
                             "(bench-compare --help)\n");
        return 2;
    }
    const int S = RTDB_MAX_STATES;
    const Algo algos[] = { { "rnea", rtdb_rnea, pin_rnea },
                           { "gravity", rtdb_gravity, pin_gravity },
                           { "crba", rtdb_crba, pin_crba },
                           { "aba", rtdb_aba, pin_aba },
                           { "fk", rtdb_fk, pin_fk } };
    std::printf("# bench-compare: rtdyn (build/f64/librtd.a) vs Pinocchio %s header-only (g++ -O3 -march=native), "
                "thread CPU time, %d rounds, %d states, median of per-round ratios, empty call subtracted\n",
                PINOCCHIO_VERSION, rounds, S);
    for (; a < argc; a += 5) {
        const char *robot = argv[a], *urdf = argv[a + 1];
        const char *tip = std::strcmp(argv[a + 2], "-") ? argv[a + 2] : nullptr;
        const char *locks = std::strcmp(argv[a + 3], "-") ? argv[a + 3] : "";
        char err[512];
        rtdb_t *rb = rtdb_load(urdf, tip, locks, err, sizeof err);
        if (!rb)
            die(std::string(urdf) + ": " + err);
        rtdb_t *rk = rtdb_compiled(rb, robot, err, sizeof err);
        if (!rk)
            die(std::string(robot) + ": " + err);
        const int n = rtdb_n(rb);
        const char *rtip = rtdb_tip(rb);
        PinSide *ps = new PinSide;
        load_pinmodel(argv[a + 4], rtip, *ps);
        pinocchio::Model &pm = ps->model;
        if (pm.nv != n)
            die(std::string(robot) + ": Pinocchio has " + std::to_string(pm.nv) + " dof, rtdyn " + std::to_string(n));
        std::vector<int> iq(n), nq(n), iv(n);
        std::string map;
        for (int i = 0; i < n; i++) {
            const char *jn = rtdb_joint_name(rb, i);
            if (!pm.existJointName(jn))
                die(std::string(robot) + ": Pinocchio has no joint " + jn);
            pinocchio::JointIndex j = pm.getJointId(jn);
            iq[i] = pm.idx_qs[j], nq[i] = pm.nqs[j], iv[i] = pm.idx_vs[j];
            map += std::string(i ? ", " : "") + jn + (iv[i] == i ? "" : "->v" + std::to_string(iv[i]));
        }
        std::printf("# %s: %s, %d dof%s%s, joints by name: %s\n", robot, urdf, n, locks[0] ? ", locked " : "", locks,
                    map.c_str());
        std::printf("# %s: fk reports frame %s\n", robot, rtip ? rtip : "(none)");
        // The same states for both.
        ps->q.assign(S, Eigen::VectorXd::Zero(pm.nq));
        ps->v.assign(S, Eigen::VectorXd::Zero(n));
        ps->a.assign(S, Eigen::VectorXd::Zero(n));
        ps->tau.assign(S, Eigen::VectorXd::Zero(n));
        for (int k = 0; k < S; k++) {
            double q[RTDB_MAX_N], qd[RTDB_MAX_N], qdd[RTDB_MAX_N], tau[RTDB_MAX_N];
            for (int i = 0; i < n; i++) {
                double lo, hi, vm, tm;
                rtdb_limits(rb, i, &lo, &hi, &vm, &tm);
                q[i] = uniform(lo, hi), qd[i] = uniform(-vm, vm), qdd[i] = uniform(-10, 10), tau[i] = uniform(-tm, tm);
                if (nq[i] == 2)
                    ps->q[k][iq[i]] = std::cos(q[i]), ps->q[k][iq[i] + 1] = std::sin(q[i]);
                else
                    ps->q[k][iq[i]] = q[i];
                ps->v[k][iv[i]] = qd[i], ps->a[k][iv[i]] = qdd[i], ps->tau[k][iv[i]] = tau[i];
            }
            rtdb_set_state(rb, k, q, qd, qdd, tau);
        }
        for (const Algo &al : algos) {
            const char *an = al.name;
            bool fk = !std::strcmp(an, "fk");
            if (fk && (!rtip || !ps->has_tip)) {
                std::printf("# %s %s: no tip frame, skipped\n", an, robot);
                continue;
            }
            // Agreement and heap use over every state.
            double maxrel = 0, maxrel_k = 0;
            unsigned long m_rtd = 0, m_pin = 0;
            for (int k = 0; k < 2 * S; k++) {
                rtdb_t *side = k < S ? rb : rk; // the run-time table, then the compiled one
                unsigned long m0 = g_mallocs;
                al.rtd(side, k % S);
                unsigned long m1 = g_mallocs;
                al.pin(ps, k % S);
                unsigned long m2 = g_mallocs;
                m_rtd += m1 - m0, m_pin += m2 - m1;
                std::vector<double> r, p;
                const double *ro = rtdb_out(rb);
                if (!std::strcmp(an, "crba")) {
                    for (int i = 0; i < n; i++)
                        for (int j = i; j < n; j++)
                            r.push_back(ro[i * n + j]),
                                p.push_back(iv[i] <= iv[j] ? ps->data.M(iv[i], iv[j]) : ps->data.M(iv[j], iv[i]));
                } else if (fk) {
                    double o[12];
                    rtdb_fk_out(rb, o);
                    r.assign(o, o + 12);
                    const pinocchio::SE3 &X = ps->data.oMf[ps->fid];
                    for (int i = 0; i < 3; i++)
                        p.push_back(X.translation()[i]);
                    for (int i = 0; i < 3; i++)
                        for (int j = 0; j < 3; j++)
                            p.push_back(X.rotation()(i, j));
                } else {
                    const Eigen::VectorXd &po = !std::strcmp(an, "rnea") ? ps->data.tau
                                                : !std::strcmp(an, "gravity") ? ps->data.g
                                                                               : ps->data.ddq;
                    for (int i = 0; i < n; i++)
                        r.push_back(ro[i]), p.push_back(po[iv[i]]);
                }
                double dmax = 0, bmax = 0;
                for (size_t i = 0; i < r.size(); i++)
                    dmax = std::max(dmax, std::fabs(r[i] - p[i])), bmax = std::max(bmax, std::fabs(p[i]));
                double &mr = k < S ? maxrel : maxrel_k;
                mr = std::max(mr, bmax > 0 ? dmax / bmax : dmax);
            }
            // Batch size: about 4 ms of Pinocchio per batch.
            for (int w = 0; w < 3; w++)
                time_batch(al.pin, ps, 1000, S), time_batch(al.rtd, rb, 1000, S), time_batch(al.rtd, rk, 1000, S);
            double t1 = time_batch(al.pin, ps, 2000, S) / 2000;
            int N = (int)std::max(2000.0, std::min(2e6, 4e6 / std::max(t1, 1.0)));
            // Three sides per round, in an order that rotates: the run-time table (rb), the
            // compiled one with its kernels (rk), Pinocchio; each batch followed by its empty call.
            std::vector<double> ratio, ratio_k, ns_r, ns_k, ns_p, ns_e;
            for (int r = 0; r < rounds; r++) {
                double t[3], te[3]; // rb, rk, Pinocchio
                for (int j = 0; j < 3; j++) {
                    const int side = (r + j) % 3;
                    void *ctx = side == 0 ? (void *)rb : side == 1 ? (void *)rk : (void *)ps;
                    t[side] = time_batch(side == 2 ? al.pin : al.rtd, ctx, N, S);
                    te[side] = time_batch(empty_fn, ctx, N, S);
                }
                double r_ns = (t[0] - te[0]) / N, k_ns = (t[1] - te[1]) / N, p_ns = (t[2] - te[2]) / N;
                ns_r.push_back(r_ns), ns_k.push_back(k_ns), ns_p.push_back(p_ns);
                ns_e.push_back((te[0] + te[1] + te[2]) / (3.0 * N));
                ratio.push_back(r_ns / p_ns), ratio_k.push_back(k_ns / p_ns);
            }
            std::printf("ratio %s %s %.3f\n", an, robot, median(ratio));
            std::printf("ratio-kernels %s %s %.3f\n", an, robot, median(ratio_k));
            std::printf("ns %s %s rtdyn %.1f kernels %.1f pinocchio %.1f empty %.1f calls/batch %d ratio-range %.3f..%.3f "
                        "kernels %.3f..%.3f\n",
                        an, robot, median(ns_r), median(ns_k), median(ns_p), median(ns_e), N,
                        *std::min_element(ratio.begin(), ratio.end()), *std::max_element(ratio.begin(), ratio.end()),
                        *std::min_element(ratio_k.begin(), ratio_k.end()), *std::max_element(ratio_k.begin(), ratio_k.end()));
            std::printf("maxrel %s %s %.2e kernels %.2e\n", an, robot, maxrel, maxrel_k);
            std::printf("mallocs %s %s rtdyn %lu pinocchio %lu\n", an, robot, m_rtd, m_pin);
            std::fflush(stdout);
        }
        delete ps;
        rtdb_free(rk);
        rtdb_free(rb);
    }
    return 0;
}
