"""rtd-compare - one robot file, rtdyn against Pinocchio, side by side (make compare URDF=FILE [LOCK=...] [TIP=...]).

For rnea, gravity, crba, aba and fk it prints the largest relative error over N random states:
positions uniform within each joint's limits ([-pi, pi] where a limit is unknown or the joint is
continuous), velocities within the velocity limit (2 rad/s where unknown), accelerations within
+-10, torques within the effort limit (10 where unknown). An error is max|rtd - pin| over one
result divided by max|pin| (at least 1e-6, so a vanishing result counts absolutely). Joints are
matched by their URDF names: the table it prints is that mapping (rtdyn index -> Pinocchio
joint id, q index, v index), so where the two orders differ (they can: see rtd/urdf.h) it says
so. fk compares the tip frame's position and rotation in the base frame. Needs Pinocchio (`make
compare` runs it in the project's virtual environment, build/venv-pin).
"""
import argparse
import json
import math
import os
import subprocess
import sys

from rtdtools.cli import Parser

from rtdtools import ROOT  # noqa: E402
ALGOS = ("rnea", "gravity", "crba", "aba", "fk")
TOL = 1e-12
UNKNOWN_VEL, UNKNOWN_EFF = 2.0, 10.0


def fnum(text):
    try:
        return float(text)
    except ValueError:
        return math.nan  # "unknown"


def lock_items(spec):
    out = []
    for item in filter(None, (spec or "").split(",")):
        name, _, value = item.partition("=")
        out.append((name.strip(), float(value) if value.strip() else 0.0))
    return out


class Rtd:
    """rtd-dyn on one file: its joints and one run per algorithm."""

    def __init__(self, dyn, urdf, lock, tip, snapped=False):
        self.cmd = [dyn] + (["--urdf", urdf] if urdf else []) + (["--exact-frames"] if urdf and not snapped else [])
        if lock:
            self.cmd += ["--lock", lock]
        if tip:
            self.cmd += ["--tip", tip]
        out = subprocess.run(self.cmd + ["info"], capture_output=True, text=True)
        self.refusal = None if out.returncode == 0 else (out.stderr.strip() or f"exit {out.returncode}")
        self.tip = tip
        if self.refusal is None and urdf and not tip:
            t = subprocess.run(self.cmd + ["tip"], capture_output=True, text=True)
            self.tip = t.stdout.strip() if t.returncode == 0 and t.stdout.strip() != "-" else None
        self.warnings = [l for l in out.stderr.splitlines() if l.strip()] if out.returncode == 0 else []
        self.joints = []
        if self.refusal is None:
            for line in out.stdout.splitlines():
                f = line.split()
                self.joints.append({"name": f[0], "type": f[1], "lo": fnum(f[2]), "hi": fnum(f[3]),
                                    "vel": fnum(f[4]), "eff": fnum(f[5])})

    def run(self, algo, rows):
        text = "\n".join(" ".join(repr(float(v)) for v in r) for r in rows) + "\n"
        out = subprocess.run(self.cmd + [algo], input=text, capture_output=True, text=True)
        if out.returncode != 0:
            raise RuntimeError(f"rtd-dyn {algo}: exit {out.returncode}: {out.stderr.strip()[:300]}")
        return [[float(x) for x in l.split()] for l in out.stdout.splitlines()]


def reduced_model(pin, urdf, locks):
    """Pinocchio's model of a file, with the joints of `locks` ((name, value) pairs) fixed at their
    values by buildReducedModel. A lock of a joint Pinocchio has not (a fixed joint) is skipped."""
    model = pin.buildModelFromUrdf(urdf)
    if not locks:
        return model
    q0 = pin.neutral(model)
    ids = []
    for name, v in locks:
        if not model.existJointName(name):
            continue  # a fixed joint that rtdyn accepted as a lock: nothing to reduce
        jid = model.getJointId(name)
        ids.append(jid)
        j = model.joints[jid]
        if j.nq == 2:
            q0[j.idx_q], q0[j.idx_q + 1] = math.cos(v), math.sin(v)
        else:
            q0[j.idx_q] = v
    return pin.buildReducedModel(model, ids, q0)


class Pin:
    """Pinocchio's side of a comparison: its model, joints matched to rtdyn's by name, and each
    algorithm's result in rtdyn's joint order (tests/urdf/run_tests.py uses it too)."""

    def __init__(self, pin, np, model, names, tip):
        self.pin, self.np = pin, np
        self.model, self.data = model, model.createData()
        missing = [n for n in names if not model.existJointName(n)]
        if missing:
            raise RuntimeError(f"Pinocchio has no joint named {', '.join(missing)}")
        self.jid = [model.getJointId(n) for n in names]
        self.iq = [model.joints[k].idx_q for k in self.jid]
        self.nq = [model.joints[k].nq for k in self.jid]
        self.iv = [model.joints[k].idx_v for k in self.jid]
        extra = model.nv - len(names)
        if extra:
            raise RuntimeError(f"Pinocchio's model has {model.nv} degrees of freedom, rtdyn's {len(names)}")
        self.fid = model.getFrameId(tip) if tip and model.existFrame(tip) else None

    def q(self, q):
        out = self.np.zeros(self.model.nq)
        for i, v in enumerate(q):
            if self.nq[i] == 2:  # a continuous joint in Pinocchio: (cos, sin)
                out[self.iq[i]], out[self.iq[i] + 1] = math.cos(v), math.sin(v)
            else:
                out[self.iq[i]] = v
        return out

    def v(self, v):
        out = self.np.zeros(self.model.nv)
        for i, x in enumerate(v):
            out[self.iv[i]] = x
        return out

    def back(self, v):
        return self.np.array([v[k] for k in self.iv])

    def reference(self, algo, q, qd, qdd, tau):
        pin, m, d = self.pin, self.model, self.data
        pq = self.q(q)
        if algo == "rnea":
            return self.back(pin.rnea(m, d, pq, self.v(qd), self.v(qdd)))
        if algo == "gravity":
            return self.back(pin.computeGeneralizedGravity(m, d, pq))
        if algo == "aba":
            return self.back(pin.aba(m, d, pq, self.v(qd), self.v(tau)))
        if algo == "crba":
            M = pin.crba(m, d, pq)
            M = self.np.triu(M) + self.np.triu(M, 1).T
            return self.np.array([[M[r, c] for c in self.iv] for r in self.iv]).ravel()
        pin.framesForwardKinematics(m, d, pq)
        X = d.oMf[self.fid]
        return self.np.concatenate([X.translation, X.rotation.ravel()])


def sample(np, joints, rng, count):
    def lim(j, key, default):
        v = j[key]
        return v if math.isfinite(v) and v > 0 else default
    lo = np.array([j["lo"] if math.isfinite(j["lo"]) and j["lo"] < j["hi"] else -math.pi for j in joints])
    hi = np.array([j["hi"] if math.isfinite(j["hi"]) and j["lo"] < j["hi"] else math.pi for j in joints])
    vel = np.array([lim(j, "vel", UNKNOWN_VEL) for j in joints])
    eff = np.array([lim(j, "eff", UNKNOWN_EFF) for j in joints])
    n = len(joints)
    return (rng.uniform(lo, hi, (count, n)), rng.uniform(-vel, vel, (count, n)),
            rng.uniform(-10.0, 10.0, (count, n)), rng.uniform(-eff, eff, (count, n)))


def compare(np, rtd, ref, algo, states, tip_ok):
    q, qd, qdd, tau = states
    if algo == "fk" and not tip_ok:
        return None, "no tip frame to compare", None
    ins = {"rnea": (q, qd, qdd), "gravity": (q,), "crba": (q,), "aba": (q, qd, tau), "fk": (q,)}[algo]
    rows = [np.concatenate([x[k] for x in ins]) for k in range(len(q))]
    got = rtd.run(algo, rows)
    if len(got) != len(q):
        raise RuntimeError(f"rtd-dyn {algo}: {len(got)} result lines for {len(q)} states")
    worst, where = 0.0, -1
    cond = 0.0
    if algo == "aba":  # what any algorithm's relative error is bounded by: about 1e-16 cond(M)
        for k in range(len(q)):
            M = ref.reference("crba", q[k], qd[k], qdd[k], tau[k]).reshape(len(q[k]), len(q[k]))
            cond = max(cond, float(np.linalg.cond(M)))
    for k in range(len(q)):
        want = ref.reference(algo, q[k], qd[k], qdd[k], tau[k])
        g = np.array(got[k])
        if g.shape != want.shape:
            raise RuntimeError(f"rtd-dyn {algo}: {g.size} numbers, Pinocchio {want.size}")
        e = float(np.max(np.abs(g - want)) / max(float(np.max(np.abs(want))), 1e-6))
        if not e <= worst:
            worst, where = e, k
    if algo == "aba":
        return worst, f"worst state {where}; mass matrix condition number up to {cond:.1e}", cond
    return worst, f"worst state {where}", None


EPILOG = """\
exit status: 0 when every error is below 1e-12 (aba: 1e-12 times the condition number, when that
is larger than 1), 1 when one is not, 3 when rtdyn refuses the file (its message is printed),
2 for a usage error or Pinocchio missing."""




def main(argv):
    ap = Parser(prog="rtd-compare", formatter_class=argparse.RawDescriptionHelpFormatter, description=__doc__,
                epilog=EPILOG)
    ap.add_argument("urdf", metavar="FILE.urdf", help="the robot file")
    ap.add_argument("--lock", default="", metavar="J[=V],...",
                    help="joints fixed at V (rad or m, default 0), in both rtdyn and Pinocchio (Pinocchio: "
                         "buildReducedModel at the same values)")
    ap.add_argument("--tip", default="", metavar="LINK",
                    help="the link whose frame fk reports (default: rtdyn's default tip, which rtd-dyn tip names)")
    ap.add_argument("--states", type=int, default=200, metavar="N", help="random states per algorithm (default %(default)s)")
    ap.add_argument("--seed", type=int, default=1, metavar="S", help="random seed (default %(default)s)")
    ap.add_argument("--dyn", default=os.path.join(ROOT, "build", "f64", "rtd-dyn"), metavar="PATH",
                    help="the rtd-dyn to run (default build/f64/rtd-dyn, loading FILE at run time)")
    ap.add_argument("--linked", action="store_true",
                    help="the rtd-dyn of --dyn has the model linked in (make model): no --urdf")
    ap.add_argument("--snapped", action="store_true",
                    help="load FILE as rtd-dyn does by default: joint frames within 1e-9 of a signed permutation "
                         "snapped to it (rtd/urdf.h). Without it the comparison runs on the file's exact numbers "
                         "(--exact-frames), as Pinocchio reads them; snapping moves a file that writes pi/2 as "
                         "1.57079632679 by about 5e-12.")
    ap.add_argument("--json", metavar="FILE",
                    help="also write the figures as JSON (the survey over example-robot-data uses it)")
    a = ap.parse_args(argv)
    if a.states < 1:
        ap.error("--states must be at least 1")
    if not os.path.isfile(a.urdf):
        ap.error(f"{a.urdf}: no such file")
    try:
        import numpy as np
        import pinocchio as pin
    except ImportError as e:
        print(f"rtd-compare: needs Pinocchio and numpy ({e}); run it as `make compare URDF=...`", file=sys.stderr)
        return 2
    result = {"file": a.urdf, "lock": a.lock, "tip": a.tip, "errors": {}, "refused": None}
    rtd = Rtd(a.dyn, None, None, None) if a.linked else Rtd(a.dyn, a.urdf, a.lock, a.tip, a.snapped)
    print(f"rtd-compare: {a.urdf}" + (f"  lock {a.lock}" if a.lock else "") + (f"  tip {a.tip}" if a.tip else ""))
    status = 0
    if rtd.refusal is not None:
        print(f"rtdyn refuses it:\n  {rtd.refusal}")
        result["refused"] = rtd.refusal
        status = 3
    else:
        for w in rtd.warnings:
            print(f"  {w}")
        result["warnings"] = rtd.warnings
        names = [j["name"] for j in rtd.joints]
        result["n"] = len(names)
        try:
            tip = a.tip or rtd.tip  # rtdyn's default tip, as rtd-dyn names it
            ref = Pin(pin, np, reduced_model(pin, a.urdf, lock_items(a.lock)), names, tip)
            if tip:
                print(f"fk: the frame of link {tip}" + ("" if a.tip else " (rtdyn's default tip)"))
            same = all(ref.iv[i] == i for i in range(len(names)))
            print(f"joints ({len(names)}): rtdyn index -> Pinocchio joint id (q index, v index)"
                  + ("" if same else "   [the orders differ]"))
            for i, nme in enumerate(names):
                print(f"  {i:3d} {nme:32s} -> {ref.jid[i]:3d} (q {ref.iq[i]}, v {ref.iv[i]})")
            result["same_order"] = same
            rng = np.random.default_rng(a.seed)
            states = sample(np, rtd.joints, rng, a.states)
            print(f"{'algorithm':10s} {'largest relative error':>24s}   ({a.states} states, seed {a.seed})")
            for algo in ALGOS:
                err, detail, cond = compare(np, rtd, ref, algo, states, ref.fid is not None)
                result["errors"][algo] = err
                if cond is not None:
                    result["cond"] = cond
                if err is None:
                    print(f"{algo:10s} {'-':>24s}   {detail}")
                    continue
                print(f"{algo:10s} {err:24.3g}   {detail}")
                if not err <= TOL * max(1.0, cond or 1.0):
                    status = 1
        except RuntimeError as e:
            print(f"rtd-compare: {e}", file=sys.stderr)
            result["failed"] = str(e)
            status = 1
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=1)
    return status
