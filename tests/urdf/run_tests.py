#!/usr/bin/env python3
"""The URDF reference tests (mk/urdf.mk runs them with the venv's Python, Pinocchio installed).

1. example-robot-data's UR5 and double pendulum: rtd-dyn's rnea, gravity, crba, aba and the tool
   frame's placement against Pinocchio over random states within the joint limits (relative
   error at most 1e-9 in double), and info against the URDF.
2. The corpus tests/urdf/feature_*.urdf: each is generated with `make model` (f64, f32, q16, struct),
   checked against its own expectations, and compared with Pinocchio like the robots.
   A feature file may expect warnings (warn=TEXT: in the generator's stderr, "" for none) and a
   refusal under --strict (strict=REASON).
3. The rejections tests/urdf/reject_*.urdf and bad command lines of rtd-urdf2c (the C program
   build/f64/rtd-urdf2c): exit status 1 (2 for usage), a message naming the file, the element and
   the reason, nothing written.
4. rtd-dyn's input handling: bad lines, usage errors; rtd-dyn --urdf FILE (the model read at run
   time) prints byte for byte what the rtd-dyn built from the generated table prints.
5. Mutated corpus files through the generator (and its sanitizer build under SAN=1): a message
   or a table, never a crash.

Each corpus file states what it expects in a comment: <!-- rtd-test: key=value ... -->.
The seed is printed ("seed N"); RTD_SEED=N replays it. Counts go to --results as "PASSED FAILED".
"""
import argparse
import math
import os
import random
import re
import shlex
import subprocess
import sys
import tempfile

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
# make compare's tool: its Pinocchio side (reduced models, joints by name, each algorithm's
# reference) is the one these tests compare against
sys.path.insert(0, os.path.join(ROOT, "tools"))
from rtdtools import compare as RTD_COMPARE  # noqa: E402
URDF2C = os.path.join(ROOT, "build", "f64", "rtd-urdf2c")  # --urdf2c
DYN_URDF = os.path.join(ROOT, "build", "f64", "rtd-dyn")  # --dyn-urdf: rtd-dyn --urdf FILE
TOL = 1e-9
TOL_F32 = 1e-4
ALGOS = ("rnea", "gravity", "crba", "aba", "fk")

passed, failed = 0, 0
VARIANT_SUFFIX = ""  # "-clang", "-san": the build variant that make runs this step in


def dyn_path(name, scalar="f64"):
    """[build/models/NAME/[VARIANT/]rtd-dyn], as mk/urdf.mk lays it out (a command: a list)."""
    variant = scalar + VARIANT_SUFFIX
    return [os.path.join(ROOT, "build", "models", name, *([] if variant == "f64" else [variant]), "rtd-dyn")]
worst = {}  # (robot, algo) -> largest relative error


def report(ok, name, detail=""):
    global passed, failed
    if ok:
        passed += 1
        print(f"ok    urdf {name}{': ' + detail if detail else ''}")
    else:
        failed += 1
        print(f"FAIL  urdf {name}: {detail}")


def run(cmd, stdin=None):
    return subprocess.run(cmd, input=stdin, capture_output=True, text=True, cwd=ROOT)


# ---------------------------------------------------------------- rtd-dyn and Pinocchio side by side
class Robot:
    """rtd-dyn for one model and the Pinocchio model of the same URDF, joints matched by name."""

    def __init__(self, name, dyn, pin_model, tip):
        self.name, self.dyn, self.model, self.tip = name, dyn, pin_model, tip
        out = run([*dyn, "info"])
        if out.returncode != 0:
            raise RuntimeError(f"{dyn} info failed: {out.stderr}")
        self.joints = []
        for line in out.stdout.splitlines():
            jn, jt, lo, hi, vel, eff = line.split()
            self.joints.append((jn, jt, float(lo), float(hi), float(vel), float(eff)))
        self.n = len(self.joints)
        self.ref = RTD_COMPARE.Pin(pin, np, pin_model, [j[0] for j in self.joints], tip)
        self.reference = self.ref.reference

    def sample(self, rng, count):
        lo = np.array([j[2] if math.isfinite(j[2]) else -math.pi for j in self.joints])
        hi = np.array([j[3] if math.isfinite(j[3]) else math.pi for j in self.joints])
        # an unknown limit (info: nan) samples within 1
        vel = np.array([j[4] if math.isfinite(j[4]) else 1.0 for j in self.joints])
        eff = np.array([j[5] if math.isfinite(j[5]) else 1.0 for j in self.joints])
        q = rng.uniform(lo, hi, (count, self.n))
        qd = rng.uniform(-vel, vel, (count, self.n))
        qdd = rng.uniform(-10.0, 10.0, (count, self.n))
        tau = rng.uniform(-eff, eff, (count, self.n))
        return q, qd, qdd, tau

    def inputs(self, algo, q, qd, qdd, tau):
        return {"rnea": (q, qd, qdd), "gravity": (q,), "crba": (q,), "aba": (q, qd, tau), "fk": (q,)}[algo]

    def compare(self, algo, states, flags=(), ref_fn=None, floor=1e-6):
        """Largest relative error (infinity norm per state) of rtd-dyn ALGO against Pinocchio;
        below `floor` the reference's size counts as `floor` (an absolute error there)."""
        q, qd, qdd, tau = states
        lines = []
        for k in range(len(q)):
            vals = np.concatenate(self.inputs(algo, q[k], qd[k], qdd[k], tau[k]))
            lines.append(" ".join(repr(float(v)) for v in vals))
        out = run([*self.dyn, *flags, algo], "\n".join(lines) + "\n")
        if out.returncode != 0:
            return math.inf, f"rtd-dyn {algo} exit {out.returncode}: {out.stderr.strip()[:200]}"
        rows = out.stdout.splitlines()
        if len(rows) != len(q):
            return math.inf, f"{len(rows)} result lines for {len(q)} states"
        err, where = 0.0, -1
        for k, row in enumerate(rows):
            got = np.array([float(x) for x in row.split()])
            want = (ref_fn or self.reference)(algo, q[k], qd[k], qdd[k], tau[k])
            if got.shape != want.shape:
                return math.inf, f"state {k}: {got.size} numbers, expected {want.size}"
            # relative to the result's size; where the reference vanishes (a joint that gravity
            # cannot turn) the floor makes it an absolute error (1e-15 in double)
            scale = max(np.max(np.abs(want)), floor)
            e = np.max(np.abs(got - want)) / scale
            if not e <= err:
                err, where = e, k
        return err, f"worst state {where}"


def compare_all(robot, rng, count, label, algos=ALGOS):
    states = robot.sample(rng, count)
    for algo in algos:
        err, detail = robot.compare(algo, states)
        worst[(label, algo)] = err
        report(err <= TOL, f"{label} {algo} vs pinocchio ({count} states)", f"max rel err {err:.3g} ({detail})")


# ---------------------------------------------------------------- the corpus
def directives(path):
    with open(path) as f:
        text = f.read()
    m = re.search(r"<!--\s*rtd-test:(.*?)-->", text, re.S)
    if not m:
        raise RuntimeError(f"{path}: no <!-- rtd-test: ... --> comment")
    out = {}
    for item in shlex.split(m.group(1)):
        k, _, v = item.partition("=")
        out[k] = v
    return out


def opts_of(d):
    """Generator options of a directive: written without their leading -- (an XML comment
    cannot hold --)."""
    return " ".join("--" + o for o in d.get("opts", "").split())


def make_model(make, path, name, d, scalar="f64"):
    cmd = shlex.split(make) + ["--no-print-directory", "-s", "model", f"URDF={path}", f"NAME={name}", f"SCALAR={scalar}"]
    if d.get("tip"):
        cmd.append(f"TIP={d['tip']}")
    if d.get("lock"):
        cmd.append(f"LOCK={d['lock']}")
    if d.get("opts"):
        cmd.append(f"URDF2C_FLAGS={opts_of(d)}")
    return run(cmd)


def table_values(source, field):
    """Every `.field = RTD_C(x)` of a generated source, in link order."""
    with open(source) as f:
        return [float(x) for x in re.findall(r"\." + field + r" = RTD_C\(([^)]*)\)", f.read())]


def pin_model_for(path, d):
    """Pinocchio's model of a corpus file, reduced by the locked joints at their values, with the
    armature the generator was given."""
    locks = [(jn, float(v or 0)) for jn, _, v in (item.partition("=") for item in d["lock"].split(","))] if d.get("lock") else []
    model = RTD_COMPARE.reduced_model(pin, path, locks)
    for o in d.get("opts", "").split():
        if o.startswith("armature="):
            for item in o[len("armature="):].split(","):
                jn, _, v = item.partition("=")
                model.armature[model.joints[model.getJointId(jn)].idx_v] = float(v)
    return model


def test_feature(make, path, rng, count):
    stem = os.path.splitext(os.path.basename(path))[0]
    name = "t_" + stem.replace("-", "_")
    d = directives(path)
    out = make_model(make, path, name, d)
    report(out.returncode == 0, f"{stem} generates and builds", out.stderr.strip()[-300:])
    if out.returncode != 0:
        return
    dyn = dyn_path(name)
    info = run([*dyn, "info"])
    rows = [line.split() for line in info.stdout.splitlines()]
    for key, col in (("info-lower", 2), ("info-upper", 3), ("info-velocity", 4), ("info-effort", 5)):
        if key in d:
            got = ",".join(f"{float(r[col]):g}" for r in rows)
            report(got == d[key], f"{stem} info {key[5:]} (an unknown limit is nan)", f"got {got}, expected {d[key]}")
    gen_args = [URDF2C, os.path.relpath(path, ROOT), *shlex.split(opts_of(d))]
    if d.get("tip"):
        gen_args += ["--tip", d["tip"]]
    if d.get("lock"):
        gen_args += ["--lock", d["lock"]]
    with tempfile.TemporaryDirectory() as tmp:
        g = run(gen_args + ["-o", os.path.join(tmp, "m.c")])
    warns = [line for line in g.stderr.splitlines() if line.startswith("rtd-urdf2c: warning: ")]
    if "warn" in d:
        want = d["warn"]
        ok = g.returncode == 0 and (any(want in w and os.path.relpath(path, ROOT) + ":" in w for w in warns) if want else not warns)
        report(ok, f"{stem} warnings", f"expected {want!r}, got {warns}")
    if "strict" in d:
        with tempfile.TemporaryDirectory() as tmp:
            g = run(gen_args + ["--strict", "-o", os.path.join(tmp, "m.c")])
            wrote = os.listdir(tmp)
        report(g.returncode == 1 and d["strict"] in g.stderr and not wrote and "warning" not in g.stderr,
               f"{stem} refused with --strict", g.stderr.strip())
        if os.path.exists(DYN_URDF):
            o = run([DYN_URDF, "--urdf", path, "--strict", "info"])
            report(o.returncode == 3 and d["strict"] in o.stderr and not o.stdout, f"{stem} refused by rtd-dyn --urdf --strict",
                   o.stderr.strip())
    test_dyn_urdf_same(stem, path, d, dyn)
    if "joints" in d:
        got = ",".join(r[0] for r in rows)
        report(got == d["joints"], f"{stem} joint order", f"got {got}, expected {d['joints']}")
    if "types" in d:
        got = ",".join(r[1] for r in rows)
        report(got == d["types"], f"{stem} joint types", f"got {got}, expected {d['types']}")
    source = os.path.join(ROOT, "build", "models", name, f"rtd_model_{name}.c")
    for field in ("q_soft_min", "q_soft_max", "q_min", "q_max", "damping", "coulomb", "mass"):
        if field in d:
            want = [float(x) for x in d[field].split(",")]
            got = table_values(source, field)
            ok = len(got) == len(want) and all(abs(a - b) <= 1e-12 * max(1, abs(b)) for a, b in zip(got, want))
            report(ok, f"{stem} table {field}", f"got {got}, expected {want}")
    for scalar in ("f32", "q16", "struct"):
        o = make_model(make, path, name, d, scalar)
        ok = o.returncode == 0
        detail = o.stderr.strip()[-300:]
        if ok and scalar != "struct":
            info = run([*dyn_path(name, scalar), "info"])
            ok, detail = info.returncode == 0, info.stderr.strip() or f"rtd_model_check passes in {scalar}"
        report(ok, f"{stem} builds with SCALAR={scalar}", detail)
    if d.get("pinocchio", "yes") == "no":
        return
    robot = Robot(stem, dyn, pin_model_for(path, d), d.get("tip") or d["pin-tip"])
    compare_all(robot, rng, count, stem)
    if d.get("friction") == "yes":
        states = robot.sample(rng, count)
        damping, coulomb = table_values(source, "damping"), table_values(source, "coulomb")
        cv = float(re.search(r"\.coulomb_v = RTD_C\(([^)]*)\)", open(source).read()).group(1))

        def with_friction(algo, q, qd, qdd, tau):
            f = np.array([damping[i] * qd[i] + coulomb[i] * qd[i] / math.sqrt(qd[i] ** 2 + cv ** 2)
                          for i in range(robot.n)])
            if algo == "rnea":
                return robot.reference("rnea", q, qd, qdd, tau) + f
            return robot.reference("aba", q, qd, qdd, tau - f)

        for algo in ("rnea", "aba"):
            err, detail = robot.compare(algo, states, ("--friction",), with_friction)
            report(err <= TOL, f"{stem} {algo} --friction vs pinocchio + damping + smooth Coulomb",
                   f"max rel err {err:.3g} ({detail})")


def test_rejection(path):
    stem = os.path.splitext(os.path.basename(path))[0]
    d = directives(path)
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "out.c")
        rel = os.path.relpath(path, ROOT)
        out = run([URDF2C, rel, "-o", src, *shlex.split(opts_of(d))])
        msg = out.stderr.strip()
        wrote = os.listdir(tmp)
    want_rc = int(d.get("status", "1"))
    problems = []
    if out.returncode != want_rc:
        problems.append(f"exit {out.returncode}, expected {want_rc}")
    if wrote:
        problems.append(f"wrote {wrote}")
    if d.get("file", "yes") == "yes" and not re.search(re.escape(rel) + r":(\d+:)? ", msg):
        problems.append("message does not name the file")
    if "line" in d and f"{rel}:{d['line']}:" not in msg:
        problems.append(f"message does not name line {d['line']}")
    if d["element"] not in msg:
        problems.append(f"message does not name the element {d['element']!r}")
    if d["reason"].lower() not in msg.lower():
        problems.append(f"message does not give the reason {d['reason']!r}")
    if "Traceback" in msg:
        problems.append("a Python traceback")
    report(not problems, f"{stem} rejected", "; ".join(problems) + f" [{msg}]" if problems else msg)


def test_mutations(seed, count, gen=None, label="rtd-urdf2c"):
    """Corpus files with attributes garbled or removed and lines dropped or repeated: the generator
    (the C program) must end with 0, or with status 1 and a last line "rtd-urdf2c: FILE...", never
    with a signal or a sanitizer report."""
    gen = gen or URDF2C
    rng = random.Random(seed)
    files = [os.path.join(HERE, f) for f in sorted(os.listdir(HERE)) if f.endswith(".urdf")]
    junk = ["", "x", "1e999", "-1", "0", "nan", " ", "1 2", "1 2 3 4", "<", "&amp;", "${a}", "1..2", "-0", "0x10"]
    problems, accepted = [], 0
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "m.urdf")
        for k in range(count):
            with open(rng.choice(files)) as f:
                text = f.read()
            for _ in range(rng.randint(1, 3)):
                attrs = list(re.finditer(r'(\w+)="([^"]*)"', text))
                lines = text.split("\n")
                op = rng.random()
                if op < 0.5 and attrs:
                    m = rng.choice(attrs)
                    text = text[:m.start(2)] + rng.choice(junk) + text[m.end(2):]
                elif op < 0.7 and attrs:
                    m = rng.choice(attrs)
                    text = text[:m.start()] + text[m.end():]
                elif op < 0.85:
                    del lines[rng.randrange(len(lines))]
                    text = "\n".join(lines)
                else:
                    lines.insert(rng.randrange(len(lines)), rng.choice(lines))
                    text = "\n".join(lines)
            with open(path, "w") as f:
                f.write(text)
            out = subprocess.run([gen, path, "-o", os.path.join(tmp, "o.c")], capture_output=True, text=True)
            err = out.stderr.strip().splitlines()
            last = err[-1] if err else ""
            bad_report = "Sanitizer" in out.stderr or "runtime error" in out.stderr
            if out.returncode == 0 and not bad_report:
                accepted += 1
            elif out.returncode != 1 or not last.startswith(f"rtd-urdf2c: {path}") or bad_report:
                problems.append(f"mutation {k}: exit {out.returncode}: {out.stderr.strip()[-300:]}")
    report(not problems, f"{label} on {count} mutated corpus files: a message or a table, never a crash",
           "; ".join(problems[:3]) or f"{accepted} accepted, {count - accepted} rejected with a message")


def same_numbers(a, b, rel):
    """Two outputs of rtd-dyn: the same lines, the same numbers within rel of each line's largest."""
    la, lb = a.splitlines(), b.splitlines()
    if len(la) != len(lb):
        return False
    for x, y in zip(la, lb):
        try:
            u, v = [float(t) for t in x.split()], [float(t) for t in y.split()]
        except ValueError:
            if x != y:
                return False
            continue
        scale = max([1.0] + [abs(t) for t in v])
        if len(u) != len(v) or any(not abs(p - q) <= rel * scale for p, q in zip(u, v)):
            return False
    return True


def test_dyn_urdf_same(label, path, d, compiled, kernels=False):
    """rtd-dyn --urdf FILE and the rtd-dyn compiled from the generated table: the same bytes; for a
    table with kernels (rtd/kernels.h, other roundings) the same numbers to 1e-13."""
    if not os.path.exists(DYN_URDF):
        report(False, f"{label}: rtd-dyn --urdf", f"{DYN_URDF} is missing")
        return
    if any(not o.startswith(("tip=", "lock=")) for o in d.get("opts", "").split()):
        return  # armature and the like: options of the generator only
    cmd = [DYN_URDF, "--urdf", path]
    if d.get("tip"):
        cmd += ["--tip", d["tip"]]
    if d.get("lock"):
        cmd += ["--lock", d["lock"]]
    info = run([*compiled, "info"])
    n = len(info.stdout.splitlines())
    rng = random.Random(n)
    problems = []
    for mode, k in (("info", 0), ("rnea", 3), ("gravity", 1), ("crba", 1), ("aba", 3), ("fk", 1)):
        lines = "\n".join(" ".join(repr(rng.uniform(-1.5, 1.5)) for _ in range(k * n)) for _ in range(20)) + "\n"
        for flags in ([], ["--friction"]) if mode in ("rnea", "aba") else ([],):
            a, b = run([*cmd, *flags, mode], lines), run([*compiled, *flags, mode], lines)
            same = same_numbers(a.stdout, b.stdout, 1e-13) if kernels else a.stdout == b.stdout
            if a.returncode != 0 or not same or b.returncode != 0 or not a.stdout:
                diff = next(((i, x, y) for i, (x, y) in enumerate(zip(a.stdout.splitlines(), b.stdout.splitlines())) if x != y), None)
                problems.append(f"{mode} {' '.join(flags)}: exit {a.returncode}/{b.returncode} {a.stderr.strip()[:200]}"
                                + (f" first difference, state {diff[0]}: {diff[1][:120]} | {diff[2][:120]}" if diff else ""))
    what = "the same numbers to 1e-13 as the generated table's kernels" if kernels else "byte for byte what the generated table's rtd-dyn prints"
    report(not problems, f"{label}: rtd-dyn --urdf prints {what}", "; ".join(problems[:3]))


# ---------------------------------------------------------------- rtd-dyn's own input handling
def test_dyn_cli(dyn):
    n = 6
    good = " ".join(["0.1"] * n)
    five = " ".join(["0.1"] * (n - 1))
    lines = [good, five, five + " x", five + " nan", five + " 1e999", "", good, good + " 0.1"]
    out = run([*dyn, "gravity"], "\n".join(lines) + "\n")
    rows = out.stdout.splitlines()
    errs = out.stderr.splitlines()
    ok = (out.returncode == 1 and len(rows) == 2 and rows[0] == rows[1] and len(rows[0].split()) == n and
          [re.search(r"line (\d+)", e).group(1) for e in errs] == ["2", "3", "4", "5", "6", "8"])
    report(ok, "rtd-dyn bad lines: message per line number, no output for them, exit 1",
           f"exit {out.returncode}, {len(rows)} rows, stderr {errs}")
    report("5 numbers, need 6" in out.stderr and "'x'" in out.stderr and "'nan' is not finite" in out.stderr
           and "more than 6 numbers" in out.stderr and "0 numbers" in out.stderr,
           "rtd-dyn bad lines: each message says what is wrong", out.stderr.replace("\n", " | "))
    for args, what in (([], "no mode"), (["bogus"], "unknown mode"), (["rnea", "crba"], "more than one mode")):
        o = run([*dyn, *args], "")
        report(o.returncode == 2 and "usage:" in o.stderr and what in o.stderr and not o.stdout,
               f"rtd-dyn usage error: {what}", f"exit {o.returncode}, stderr {o.stderr.strip()!r}")
    o = run([*dyn, "--fast", "rnea"], "")
    report(o.returncode == 2 and "unknown or incomplete option '--fast'" in o.stderr and "--help" in o.stderr
           and len(o.stderr.splitlines()) == 1 and not o.stdout,
           "rtd-dyn usage error: an unknown option, one line naming it", f"exit {o.returncode}, stderr {o.stderr.strip()!r}")
    o = run([*dyn, "--help"], "")
    report(o.returncode == 0 and o.stdout.startswith("usage: rtd-dyn") and "--friction" in o.stdout and not o.stderr,
           "rtd-dyn --help: the usage on stdout, exit 0", f"exit {o.returncode}, stderr {o.stderr.strip()!r}")
    o = run([*dyn, "info"], "garbage\n")
    report(o.returncode == 0 and len(o.stdout.splitlines()) == n, "rtd-dyn info reads no input",
           f"exit {o.returncode}")
    o = run([*dyn, "crba"], good + "\n")
    report(o.returncode == 0 and len(o.stdout.split()) == n * n, "rtd-dyn crba writes n*n numbers",
           f"{len(o.stdout.split())} numbers")
    o = run([*dyn, "fk"], good + "\n")
    report(o.returncode == 0 and len(o.stdout.split()) == 12, "rtd-dyn fk writes 12 numbers",
           f"{len(o.stdout.split())} numbers")


def test_generated_files(ur5, cc, cflags, lib):
    """The output is a function of the input alone, and two models link into one program."""
    with tempfile.TemporaryDirectory() as tmp:
        texts = []
        for k in range(2):
            src = os.path.join(tmp, f"run{k}", "m.c")
            out = run([URDF2C, ur5, "--tip", "tool0", "--name", "ur5", "-o", src])
            texts.append(open(src).read() + open(src[:-2] + ".h").read() if out.returncode == 0 else out.stderr)
        report(texts[0] == texts[1], "rtd-urdf2c writes the same files for the same input")
        prog = os.path.join(tmp, "two.c")
        with open(prog, "w") as f:
            f.write('#include <stdio.h>\n#include "rtd/dynamics.h"\n#include "rtd_model_ur5.h"\n'
                    '#include "rtd_model_double_pendulum.h"\n'
                    "int main(void) {\n"
                    "    const rtd_model_t *m[2] = { &rtd_model_ur5, &rtd_model_double_pendulum };\n"
                    "    for (int k = 0; k < 2; k++) {\n"
                    "        if (rtd_model_check(m[k], 0) != RTD_OK) return 1;\n"
                    '        printf("%s %d\\n", m[k]->name, m[k]->n);\n'
                    "    }\n    return 0;\n}\n")
        exe = os.path.join(tmp, "two")
        # UR5's table carries kernels (rtd/kernels.h): it includes the core's src/core/dynamics.c
        built = run([*shlex.split(cc), *shlex.split(cflags), "-std=c11", "-O2", "-Wall", "-Werror", "-Iinclude", "-Isrc/core",
                  "-Ibuild/models/ur5", "-Ibuild/models/double_pendulum",
                  prog, "build/models/ur5/rtd_model_ur5.c", "build/models/double_pendulum/rtd_model_double_pendulum.c",
                  lib, "-lm", "-o", exe])
        out = run([exe]) if built.returncode == 0 else built
        report(out.returncode == 0 and out.stdout.split() == ["ur5", "6", "double_pendulum", "2"],
               "two generated models link into one program", (out.stdout + out.stderr).strip()[:300])
        # names are the file author's text: a name that would end a C comment, start one, or
        # make a trigraph compiles cleanly and comes back unchanged
        evil = 'torso */ int pwned; /* ??/" x'
        with open(os.path.join(HERE, "feature_tree.urdf")) as f:
            text = f.read().replace('name="torso"', 'name="%s"' % evil.replace('"', "&quot;"))
        src = os.path.join(tmp, "evil", "rtd_model_evil.c")
        with open(os.path.join(tmp, "evil.urdf"), "w") as f:
            f.write(text)
        out = run([URDF2C, os.path.join(tmp, "evil.urdf"), "--name", "evil", "-o", src])
        prog = os.path.join(tmp, "evil.c")
        with open(prog, "w") as f:
            f.write('#include <stdio.h>\n#include "rtd_model_evil.h"\n'
                    'int main(void) { puts(rtd_model_evil.links[0].name); return 0; }\n')
        cc2 = run([*shlex.split(cc), *shlex.split(cflags), "-std=c11", "-Wall", "-Wextra", "-Werror", "-Iinclude",
                   "-I" + os.path.dirname(src), prog, src, lib, "-lm", "-o", exe + "_evil"]) if out.returncode == 0 else out
        got = run([exe + "_evil"]) if cc2.returncode == 0 else cc2
        report(got.returncode == 0 and got.stdout == evil + "\n",
               "a joint name with a comment end, a comment start, a trigraph and a quote: compiles, comes back unchanged",
               (got.stdout + got.stderr).strip()[:300])


def test_urdf2c_cli(ur5):
    cases = [
        (["--lock", "no_such_joint"], 1, "--lock no_such_joint", "no joint of this name"),
        (["--lock", "elbow_joint=abc"], 2, "--lock", "not a number"),
        (["--lock", "elbow_joint=4"], 1, "joint 'elbow_joint'", "outside the limits"),
        (["--tip", "no_such_link"], 1, "--tip no_such_link", "no link of this name"),
        (["--tip", "base"], 1, "link 'base'", "fixed to the base"),
        (["--fill-limits", "1,1"], 2, "--fill-limits", "unknown or incomplete option"),
        (["--max-links", "4"], 2, "--max-links", "unknown or incomplete option"),
        (["--bogus"], 2, "", "unknown or incomplete option"),
        (["--q-frac", "40"], 2, "--q-frac 40", "14 to 24"),
        (["--coulomb-v", "0"], 2, "--coulomb-v", "need a number > 0"),
        (["--lock", "=1"], 2, "--lock", "names no joint"),
        (["--lock", "elbow_joint,elbow_joint=1"], 2, "--lock", "given twice"),
        (["--armature", "elbow_joint=-1"], 2, "--armature", "negative"),
        (["--armature", "no_such_joint=1"], 1, "--armature no_such_joint", "no joint of this name"),
        (["--armature", "wrist_1_joint=0.1", "--lock", "wrist_1_joint"], 1, "joint 'wrist_1_joint'", "does not move"),
    ]
    for args, rc, element, reason in cases:
        with tempfile.TemporaryDirectory() as tmp:
            out = run([URDF2C, ur5, "-o", os.path.join(tmp, "x.c"), *args])
            wrote = os.listdir(tmp)
        ok = (out.returncode == rc and element in out.stderr and reason in out.stderr and not wrote
              and out.stderr.startswith("rtd-urdf2c: "))
        report(ok, f"rtd-urdf2c {' '.join(args)} rejected", out.stderr.strip().replace("\n", " | ")[:300])
    for args, what in ((["--lock", "ee_fixed_joint"], "a lock of a fixed joint is accepted silently"),
                       (["--strict"], "--strict accepts a file without warnings"),
                       (["--q-frac", "16"], "--q-frac 16 passes ur5 quietly")):
        with tempfile.TemporaryDirectory() as tmp:
            src = os.path.join(tmp, "rtd_model_ur5.c")
            out = run([URDF2C, ur5, "--tip", "tool0", "--kernels", "--name", "ur5", "-o", src, *args])
            same = out.returncode == 0 and open(src).read() == open(os.path.join(ROOT, "build/models/ur5/rtd_model_ur5.c")).read()
        report(same and not out.stderr, f"rtd-urdf2c {' '.join(args)}: {what} (the same table)", out.stderr.strip()[:300])


def test_dyn_urdf_cli(ur5):
    """rtd-dyn --urdf's own errors, and a model larger than the workspace."""
    for args, rc, what in (([], 2, "no --urdf FILE given"), (["--urdf", "/nonexistent.urdf"], 3, "cannot read"),
                           (["--urdf", ur5, "--lock", "=2"], 2, "names no joint"),
                           (["--urdf", ur5, "--tip", "nowhere"], 3, "--tip nowhere: no link of this name"),
                           (["--urdf", os.path.join(HERE, "reject_floating.urdf")], 3, "floating joints are not supported")):
        o = run([DYN_URDF, *args, "info"])
        report(o.returncode == rc and what in o.stderr and not o.stdout, f"rtd-dyn --urdf error: {what}",
               f"exit {o.returncode}: {o.stderr.strip()[:300]}")
    o = run([DYN_URDF, "--urdf", ur5, "--lock", "elbow_joint=0.5,wrist_3_joint", "info"])
    report(o.returncode == 0 and [r.split()[0] for r in o.stdout.splitlines()] ==
           ["shoulder_pan_joint", "shoulder_lift_joint", "wrist_1_joint", "wrist_2_joint"],
           "rtd-dyn --urdf --lock: the locked joints are gone", o.stdout + o.stderr)
    # finite numbers whose products overflow: no inf printed as a result
    with tempfile.TemporaryDirectory() as tmp:
        with open(os.path.join(HERE, "feature_tree.urdf")) as f:
            text = f.read().replace('<origin xyz="0 0.2 0.4"', '<origin xyz="0 1e200 0.4"')
        p = os.path.join(tmp, "far.urdf")
        with open(p, "w") as f:
            f.write(text)
        o = run([DYN_URDF, "--urdf", p, "crba"], "0 0 0 0 0\n")
        report("1e200" in text and o.returncode == 1 and not o.stdout and "stdin line 1: result 1 is not finite" in o.stderr,
               "rtd-dyn: a result that overflows is an error of its line, not an inf", o.stdout[:100] + o.stderr.strip())
    n = 64  # no fixed size: the workspace is sized for the model
    links = ['<link name="l0"/>']
    joints = []
    for k in range(1, n + 1):
        links.append(f'<link name="l{k}"><inertial><origin xyz="0.1 0 0"/><mass value="1"/>'
                     f'<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>')
        joints.append(f'<joint name="j{k}" type="revolute"><parent link="l{k - 1}"/><child link="l{k}"/>'
                      f'<origin xyz="0.2 0 0"/><axis xyz="{("0 1 0", "0 0 1", "1 0 0")[k % 3]}"/>'
                      '<limit lower="-1" upper="1" effort="10" velocity="2"/></joint>')
    with tempfile.TemporaryDirectory() as tmp:
        p = os.path.join(tmp, "chain.urdf")
        with open(p, "w") as f:
            f.write('<robot name="chain">' + "".join(links + joints) + "</robot>\n")
        o = run([DYN_URDF, "--urdf", p, "info"])
        report(o.returncode == 0 and len(o.stdout.splitlines()) == n, f"rtd-dyn --urdf info on a {n}-joint chain", o.stderr.strip())
        rng = np.random.default_rng(64)
        q = rng.uniform(-1, 1, n)
        o = run([DYN_URDF, "--urdf", p, "gravity"], " ".join(repr(float(v)) for v in q) + "\n")
        pm = pin.buildModelFromUrdf(p)
        want = pin.computeGeneralizedGravity(pm, pm.createData(), q)
        got = np.array([float(x) for x in o.stdout.split()]) if o.returncode == 0 else np.zeros(0)
        err = np.max(np.abs(got - want)) / np.max(np.abs(want)) if got.shape == want.shape else math.inf
        report(err < 1e-12, f"rtd-dyn --urdf gravity on a {n}-joint chain matches Pinocchio", f"max rel err {err:.3g} {o.stderr.strip()}")
        g = run([URDF2C, p, "-o", os.path.join(tmp, "chain.c")])
        report(g.returncode == 0, f"rtd-urdf2c accepts a {n}-joint chain (no --max-links)", g.stderr.strip())


def test_compare_tool(ur5):
    """make compare's tool: the mapping, a figure per algorithm, its exit statuses."""
    tool = os.path.join(ROOT, "tools", "rtd-compare")
    o = run([sys.executable, tool, "--dyn", DYN_URDF, "--states", "20", "--tip", "tool0", ur5])
    lines = o.stdout.splitlines()
    algos = {l.split()[0]: float(l.split()[1]) for l in lines if l.split() and l.split()[0] in ALGOS}
    report(o.returncode == 0 and set(algos) == set(ALGOS) and all(v < 1e-13 for v in algos.values()),
           "rtd-compare on the UR5: a figure per algorithm, all below 1e-13, exit 0", o.stdout[-400:] + o.stderr[-200:])
    report(sum(bool(re.match(r"\s+\d+ \S+\s+->", l)) for l in lines) == 6 and "shoulder_pan_joint" in o.stdout,
           "rtd-compare prints the joint mapping", o.stdout[:300])
    o = run([sys.executable, tool, "--dyn", DYN_URDF, os.path.join(HERE, "reject_floating.urdf")])
    report(o.returncode == 3 and "floating joints are not supported" in o.stdout,
           "rtd-compare on a refused file: the reason, exit 3", o.stdout + o.stderr)
    # a model that differs from Pinocchio's is caught: the UR5's table as built, against a file
    # whose forearm is 10 % heavier
    with tempfile.TemporaryDirectory() as tmp:
        with open(ur5) as f:
            text = f.read()
        heavier = re.sub(r'(<link name="forearm_link">.*?<mass value=")([0-9.]+)"',
                         lambda m: f'{m.group(1)}{float(m.group(2)) * 1.1!r}"', text, count=1, flags=re.S)
        p = os.path.join(tmp, "ur5_heavier.urdf")
        with open(p, "w") as f:
            f.write(heavier)
        o = run([sys.executable, tool, "--linked", "--dyn", dyn_path("ur5")[-1], "--states", "5", "--tip", "tool0", p])
        report(heavier != text and o.returncode == 1, "rtd-compare: a model that differs from Pinocchio's exits 1",
               o.stdout[-300:] + o.stderr[-300:])

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--make", default="make")
    ap.add_argument("--robots", required=True, help="example-robot-data's robots folder")
    ap.add_argument("--results", required=True)
    ap.add_argument("--states", type=int, default=1000)
    ap.add_argument("--corpus-states", type=int, default=200)
    ap.add_argument("--variant-suffix", default="")
    ap.add_argument("--cc", default="gcc")
    ap.add_argument("--cflags", default="")
    ap.add_argument("--lib", default="build/f64/librtd.a")
    ap.add_argument("--urdf2c", default=os.path.join(ROOT, "build", "f64", "rtd-urdf2c"))
    ap.add_argument("--urdf2c-san", default="")
    ap.add_argument("--dyn-urdf", default=os.path.join(ROOT, "build", "f64", "rtd-dyn"))
    args = ap.parse_args()
    global VARIANT_SUFFIX, URDF2C, DYN_URDF
    VARIANT_SUFFIX = args.variant_suffix
    URDF2C = os.path.abspath(args.urdf2c)
    DYN_URDF = os.path.abspath(args.dyn_urdf)
    seed = int(os.environ.get("RTD_SEED") or np.random.SeedSequence().entropy % 2**32)
    print(f"urdf: seed {seed}")
    rng = np.random.default_rng(seed)

    ur5 = os.path.join(args.robots, "ur_description/urdf/ur5_robot.urdf")
    dp = os.path.join(args.robots, "double_pendulum_description/urdf/double_pendulum.urdf")
    for name, path, tip in (("ur5", ur5, "tool0"), ("double_pendulum", dp, "link2")):
        dyn = dyn_path(name)
        model = pin.buildModelFromUrdf(path)
        report(np.all(model.armature == 0), f"{name}: Pinocchio's model has no armature (its rnea adds it)",
               f"armature {model.armature}")
        robot = Robot(name, dyn, model, tip)
        names = [model.names[k] for k in robot.ref.jid]
        report(names == [j[0] for j in robot.joints] and robot.n == model.nv,
               f"{name} info: the same moving joints as Pinocchio", f"{[j[0] for j in robot.joints]}")
        compare_all(robot, rng, args.states, name)
        source = os.path.join(ROOT, f"build/models/{name}/rtd_model_{name}.c")
        test_dyn_urdf_same(name, path, {"tip": tip}, dyn, kernels="RTD_DYN_KERNELS" in open(source).read())

    # The float build against the same reference: a report of its accuracy, with a loose bound.
    f32_dyn = dyn_path("ur5", "f32")
    out = run(shlex.split(args.make) + ["--no-print-directory", "-s", "SCALAR=f32", os.path.relpath(f32_dyn[0], ROOT)])
    if out.returncode != 0:
        report(False, "ur5 builds with SCALAR=f32", out.stderr.strip()[-300:])
    else:
        model = pin.buildModelFromUrdf(ur5)
        robot = Robot("ur5", f32_dyn, model, "tool0")
        states = robot.sample(rng, args.states)
        for algo in ALGOS:
            # float's rounding is relative to the arm's typical sizes, not to a result that
            # happens to be small in one pose: errors relative to max(|result|, 1)
            err, detail = robot.compare(algo, states, floor=1.0)
            worst[("ur5 f32", algo)] = err
            report(err <= TOL_F32, f"ur5 f32 {algo} vs pinocchio ({args.states} states)",
                   f"max rel err {err:.3g} ({detail})")

    test_dyn_cli(dyn_path("ur5"))
    test_generated_files(ur5, args.cc, args.cflags, args.lib)
    test_urdf2c_cli(ur5)
    test_dyn_urdf_cli(ur5)
    test_compare_tool(ur5)
    for f in sorted(os.listdir(HERE)):
        if f.startswith("feature_") and f.endswith(".urdf"):
            test_feature(args.make, os.path.join(HERE, f), rng, args.corpus_states)
    for f in sorted(os.listdir(HERE)):
        if f.startswith("reject_") and (f.endswith(".urdf") or f.endswith(".xacro")):
            test_rejection(os.path.join(HERE, f))

    test_mutations(seed, 500)
    if args.urdf2c_san:
        test_mutations(seed + 1, 300, os.path.abspath(args.urdf2c_san), "rtd-urdf2c (sanitizers)")

    print("urdf: largest relative errors against Pinocchio:")
    for (label, algo), err in worst.items():
        if label in ("ur5", "double_pendulum", "ur5 f32"):
            print(f"  {label:16s} {algo:8s} {err:.3g}")
    print(f"urdf: {passed} passed, {failed} failed")
    os.makedirs(os.path.dirname(args.results), exist_ok=True)
    with open(args.results, "w") as f:
        f.write(f"{passed} {failed}\n")
    return 1 if failed or not passed else 0


if __name__ == "__main__":
    sys.exit(main())
