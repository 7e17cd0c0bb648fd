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

unittest cases, a class per subject, each check a subTest (tools/rtdtools/checks.py): a line per
check, "ok    urdf NAME: detail" or "FAIL  urdf NAME: why", and at the end the largest errors
against Pinocchio. The seed is printed ("seed N"); RTD_SEED=N replays it (each subject draws its
states from the seed and its own name). Counts go to --results as "PASSED FAILED".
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
import zlib

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
# make compare's tool: its Pinocchio side (reduced models, joints by name, each algorithm's
# reference) is the one these tests compare against
sys.path.insert(0, os.path.join(ROOT, "tools"))
from rtdtools import checks  # noqa: E402
from rtdtools import compare as RTD_COMPARE  # noqa: E402
URDF2C = os.path.join(ROOT, "build", "f64", "rtd-urdf2c")  # --urdf2c
DYN_URDF = os.path.join(ROOT, "build", "f64", "rtd-dyn")  # --dyn-urdf: rtd-dyn --urdf FILE
TOL = 1e-9
TOL_F32 = 1e-4
ALGOS = ("rnea", "gravity", "crba", "aba", "fk")

VARIANT_SUFFIX = ""  # "-clang", "-san": the build variant that make runs this step in
ARGS = None  # the command line (main)
SEED = 0
UR5 = DP = ""  # example-robot-data's files (--robots)
# the corpus files' directives (<!-- rtd-test: ... -->): a key not here is a mistake, not ignored
FEATURE_KEYS = {"tip", "lock", "opts", "info-lower", "info-upper", "info-velocity", "info-effort", "warn", "strict",
                "joints", "types", "q_soft_min", "q_soft_max", "q_min", "q_max", "damping", "coulomb", "mass",
                "pinocchio", "pin-tip", "friction"}
REJECT_KEYS = {"status", "opts", "file", "line", "element", "reason"}


def dyn_path(name, scalar="f64"):
    """[build/models/NAME/[VARIANT/]rtd-dyn], as mk/urdf.mk lays it out (a command: a list)."""
    variant = scalar + VARIANT_SUFFIX
    return [os.path.join(ROOT, "build", "models", name, *([] if variant == "f64" else [variant]), "rtd-dyn")]
worst = {}  # (robot, algo) -> largest relative error


def rng_for(label):
    """The random states of one subject: from the seed and the subject's name (the same whichever
    tests run, in whatever order)."""
    return np.random.default_rng([SEED, zlib.crc32(label.encode())])


def run(cmd, stdin=None):
    return subprocess.run(cmd, input=stdin, capture_output=True, text=True, cwd=ROOT)


def corpus(prefix, suffixes):
    """The corpus files tests/urdf/PREFIX*SUFFIX, sorted."""
    return [os.path.join(HERE, f) for f in sorted(os.listdir(HERE)) if f.startswith(prefix) and f.endswith(suffixes)]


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
        if len(q) == 0:
            return math.inf, "no states to compare"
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


# ---------------------------------------------------------------- the corpus
def directives(path, known):
    with open(path) as f:
        text = f.read()
    m = re.search(r"<!--\s*rtd-test:(.*?)-->", text, re.S)
    if not m:
        raise RuntimeError(f"{path}: no <!-- rtd-test: ... --> comment")
    out = {}
    for item in shlex.split(m.group(1)):
        k, _, v = item.partition("=")
        out[k] = v
    unknown = sorted(set(out) - known)
    if unknown:
        raise RuntimeError(f"{path}: unknown rtd-test keys {unknown} (known: {' '.join(sorted(known))})")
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


class UrdfCase(checks.CheckCase):
    """The checks that several subjects make: a model against Pinocchio, rtd-dyn --urdf against
    the generated table."""

    def compare_all(self, robot, rng, count, label, algos=ALGOS):
        states = robot.sample(rng, count)
        for algo in algos:
            with self.check(f"{label} {algo} vs pinocchio ({count} states)") as c:
                err, detail = robot.compare(algo, states)
                worst[(label, algo)] = err
                c.detail = f"max rel err {err:.3g} ({detail})"
                self.assertLessEqual(err, TOL, c.detail)

    def dyn_urdf_same(self, label, path, d, compiled, kernels=False):
        """rtd-dyn --urdf FILE and the rtd-dyn compiled from the generated table: the same bytes; for a
        table with kernels (rtd/kernels.h, other roundings) the same numbers to 1e-13."""
        if not os.path.exists(DYN_URDF):
            with self.check(f"{label}: rtd-dyn --urdf"):
                self.fail(f"{DYN_URDF} is missing")
            return
        if any(not o.startswith(("tip=", "lock=")) for o in d.get("opts", "").split()):
            return  # armature and the like: options of the generator only
        what = "the same numbers to 1e-13 as the generated table's kernels" if kernels else "byte for byte what the generated table's rtd-dyn prints"
        with self.check(f"{label}: rtd-dyn --urdf prints {what}"):
            cmd = [DYN_URDF, "--urdf", path]
            if d.get("tip"):
                cmd += ["--tip", d["tip"]]
            if d.get("lock"):
                cmd += ["--lock", d["lock"]]
            info = run([*compiled, "info"])
            n = len(info.stdout.splitlines())
            self.assertGreater(n, 0, f"{compiled[0]} info: exit {info.returncode}, no joints: {info.stderr.strip()[:200]}")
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
            if problems:
                self.fail("; ".join(problems[:3]))


# ---------------------------------------------------------------- 1. the reference robots
class ReferenceRobotsTest(UrdfCase):
    """example-robot-data's UR5 and double pendulum against Pinocchio, in double and in float."""

    def robot(self, name, path, tip):
        dyn = dyn_path(name)
        model = pin.buildModelFromUrdf(path)
        with self.check(f"{name}: Pinocchio's model has no armature (its rnea adds it)", f"armature {model.armature}") as c:
            self.assertTrue(np.all(model.armature == 0), c.detail)
        robot = Robot(name, dyn, model, tip)
        with self.check(f"{name} info: the same moving joints as Pinocchio", f"{[j[0] for j in robot.joints]}") as c:
            names = [model.names[k] for k in robot.ref.jid]
            self.assertEqual(names, [j[0] for j in robot.joints], c.detail)
            self.assertEqual(robot.n, model.nv, c.detail)
        self.compare_all(robot, rng_for(name), ARGS.states, name)
        with open(os.path.join(ROOT, f"build/models/{name}/rtd_model_{name}.c")) as f:
            kernels = "RTD_DYN_KERNELS" in f.read()
        self.dyn_urdf_same(name, path, {"tip": tip}, dyn, kernels=kernels)

    def test_ur5(self):
        self.robot("ur5", UR5, "tool0")

    def test_double_pendulum(self):
        self.robot("double_pendulum", DP, "link2")

    def test_ur5_in_float(self):
        """The float build against the same reference: a report of its accuracy, with a loose bound."""
        f32_dyn = dyn_path("ur5", "f32")
        out = run(shlex.split(ARGS.make) + ["--no-print-directory", "-s", "SCALAR=f32", os.path.relpath(f32_dyn[0], ROOT)])
        if out.returncode != 0:
            with self.check("ur5 builds with SCALAR=f32"):
                self.fail(out.stderr.strip()[-300:])
            return
        model = pin.buildModelFromUrdf(UR5)
        robot = Robot("ur5", f32_dyn, model, "tool0")
        states = robot.sample(rng_for("ur5 f32"), ARGS.states)
        for algo in ALGOS:
            with self.check(f"ur5 f32 {algo} vs pinocchio ({ARGS.states} states)") as c:
                # float's rounding is relative to the arm's typical sizes, not to a result that
                # happens to be small in one pose: errors relative to max(|result|, 1)
                err, detail = robot.compare(algo, states, floor=1.0)
                worst[("ur5 f32", algo)] = err
                c.detail = f"max rel err {err:.3g} ({detail})"
                self.assertLessEqual(err, TOL_F32, c.detail)


# ---------------------------------------------------------------- 4. rtd-dyn's own input handling
class DynCliTest(UrdfCase):
    """The UR5's rtd-dyn (six joints): bad input lines, usage errors, what each mode writes."""
    n = 6

    def setUp(self):
        self.dyn = dyn_path("ur5")

    def test_bad_lines(self):
        n, dyn = self.n, self.dyn
        good = " ".join(["0.1"] * n)
        five = " ".join(["0.1"] * (n - 1))
        lines = [good, five, five + " x", five + " nan", five + " 1e999", "", good, good + " 0.1"]
        out = run([*dyn, "gravity"], "\n".join(lines) + "\n")
        rows = out.stdout.splitlines()
        errs = out.stderr.splitlines()
        with self.check("rtd-dyn bad lines: message per line number, no output for them, exit 1",
                        f"exit {out.returncode}, {len(rows)} rows, stderr {errs}") as c:
            self.assertEqual(out.returncode, 1, c.detail)
            self.assertEqual(len(rows), 2, c.detail)
            self.assertEqual(rows[0], rows[1], c.detail)
            self.assertEqual(len(rows[0].split()), n, c.detail)
            self.assertEqual([re.search(r"line (\d+)", e).group(1) for e in errs], ["2", "3", "4", "5", "6", "8"], c.detail)
        with self.check("rtd-dyn bad lines: each message says what is wrong", out.stderr.replace("\n", " | ")) as c:
            for what in ("5 numbers, need 6", "'x'", "'nan' is not finite", "more than 6 numbers", "0 numbers"):
                self.assertIn(what, out.stderr, c.detail)

    def test_usage_errors(self):
        dyn = self.dyn
        for args, what in (([], "no mode"), (["bogus"], "unknown mode"), (["rnea", "crba"], "more than one mode")):
            with self.check(f"rtd-dyn usage error: {what}") as c:
                o = run([*dyn, *args], "")
                c.detail = f"exit {o.returncode}, stderr {o.stderr.strip()!r}"
                self.assertEqual(o.returncode, 2, c.detail)
                self.assertIn("usage:", o.stderr, c.detail)
                self.assertIn(what, o.stderr, c.detail)
                self.assertEqual(o.stdout, "", c.detail)
        with self.check("rtd-dyn usage error: an unknown option, one line naming it") as c:
            o = run([*dyn, "--fast", "rnea"], "")
            c.detail = f"exit {o.returncode}, stderr {o.stderr.strip()!r}"
            self.assertEqual(o.returncode, 2, c.detail)
            self.assertIn("unknown or incomplete option '--fast'", o.stderr, c.detail)
            self.assertIn("--help", o.stderr, c.detail)
            self.assertEqual(len(o.stderr.splitlines()), 1, c.detail)
            self.assertEqual(o.stdout, "", c.detail)
        with self.check("rtd-dyn --help: the usage on stdout, exit 0") as c:
            o = run([*dyn, "--help"], "")
            c.detail = f"exit {o.returncode}, stderr {o.stderr.strip()!r}"
            self.assertEqual(o.returncode, 0, c.detail)
            self.assertTrue(o.stdout.startswith("usage: rtd-dyn"), c.detail)
            self.assertIn("--friction", o.stdout, c.detail)
            self.assertEqual(o.stderr, "", c.detail)

    def test_modes(self):
        n, dyn = self.n, self.dyn
        good = " ".join(["0.1"] * n)
        with self.check("rtd-dyn info reads no input") as c:
            o = run([*dyn, "info"], "garbage\n")
            c.detail = f"exit {o.returncode}"
            self.assertEqual(o.returncode, 0, c.detail)
            self.assertEqual(len(o.stdout.splitlines()), n, c.detail)
        with self.check("rtd-dyn crba writes n*n numbers") as c:
            o = run([*dyn, "crba"], good + "\n")
            c.detail = f"{len(o.stdout.split())} numbers"
            self.assertEqual(o.returncode, 0, c.detail)
            self.assertEqual(len(o.stdout.split()), n * n, c.detail)
        with self.check("rtd-dyn fk writes 12 numbers") as c:
            o = run([*dyn, "fk"], good + "\n")
            c.detail = f"{len(o.stdout.split())} numbers"
            self.assertEqual(o.returncode, 0, c.detail)
            self.assertEqual(len(o.stdout.split()), 12, c.detail)


# ---------------------------------------------------------------- 3. what rtd-urdf2c writes, and refuses
class GeneratedFilesTest(UrdfCase):
    """The output is a function of the input alone, and two models link into one program."""

    def test_generated_files(self):
        cc, cflags, lib = ARGS.cc, ARGS.cflags, ARGS.lib
        with tempfile.TemporaryDirectory() as tmp:
            with self.check("rtd-urdf2c writes the same files for the same input"):
                texts = []
                for k in range(2):
                    src = os.path.join(tmp, f"run{k}", "m.c")
                    out = run([URDF2C, UR5, "--tip", "tool0", "--name", "ur5", "-o", src])
                    self.assertEqual(out.returncode, 0, out.stderr.strip()[:300])
                    with open(src) as f, open(src[:-2] + ".h") as h:
                        texts.append(f.read() + h.read())
                self.assertTrue(texts[0] == texts[1], "the two runs' files differ")
            exe = os.path.join(tmp, "two")
            with self.check("two generated models link into one program") as c:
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
                # UR5's table carries kernels (rtd/kernels.h): it includes the core's src/core/dynamics.c
                built = run([*shlex.split(cc), *shlex.split(cflags), "-std=c11", "-O2", "-Wall", "-Werror", "-Iinclude", "-Isrc/core",
                          "-Ibuild/models/ur5", "-Ibuild/models/double_pendulum",
                          prog, "build/models/ur5/rtd_model_ur5.c", "build/models/double_pendulum/rtd_model_double_pendulum.c",
                          lib, "-lm", "-o", exe])
                out = run([exe]) if built.returncode == 0 else built
                c.detail = (out.stdout + out.stderr).strip()[:300]
                self.assertEqual(out.returncode, 0, c.detail)
                self.assertEqual(out.stdout.split(), ["ur5", "6", "double_pendulum", "2"], c.detail)
            # names are the file author's text: a name that would end a C comment, start one, or
            # make a trigraph compiles cleanly and comes back unchanged
            with self.check("a joint name with a comment end, a comment start, a trigraph and a quote: compiles, "
                            "comes back unchanged") as c:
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
                c.detail = (got.stdout + got.stderr).strip()[:300]
                self.assertEqual(got.returncode, 0, c.detail)
                self.assertEqual(got.stdout, evil + "\n", c.detail)


class Urdf2cCliTest(UrdfCase):
    """rtd-urdf2c's bad command lines on the UR5, and options that leave its table as it is."""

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

    def test_rejected(self):
        for args, rc, element, reason in self.cases:
            with self.check(f"rtd-urdf2c {' '.join(args)} rejected") as c:
                with tempfile.TemporaryDirectory() as tmp:
                    out = run([URDF2C, UR5, "-o", os.path.join(tmp, "x.c"), *args])
                    wrote = os.listdir(tmp)
                c.detail = out.stderr.strip().replace("\n", " | ")[:300]
                self.assertEqual(out.returncode, rc, c.detail)
                self.assertIn(element, out.stderr, c.detail)
                self.assertIn(reason, out.stderr, c.detail)
                self.assertEqual(wrote, [], c.detail)
                self.assertTrue(out.stderr.startswith("rtd-urdf2c: "), c.detail)

    def test_accepted(self):
        for args, what in ((["--lock", "ee_fixed_joint"], "a lock of a fixed joint is accepted silently"),
                           (["--strict"], "--strict accepts a file without warnings"),
                           (["--q-frac", "16"], "--q-frac 16 passes ur5 quietly")):
            with self.check(f"rtd-urdf2c {' '.join(args)}: {what} (the same table)") as c:
                with tempfile.TemporaryDirectory() as tmp:
                    src = os.path.join(tmp, "rtd_model_ur5.c")
                    out = run([URDF2C, UR5, "--tip", "tool0", "--kernels", "--name", "ur5", "-o", src, *args])
                    c.detail = out.stderr.strip()[:300]
                    self.assertEqual(out.returncode, 0, c.detail)
                    with open(src) as f, open(os.path.join(ROOT, "build/models/ur5/rtd_model_ur5.c")) as b:
                        self.assertTrue(f.read() == b.read(), "not the table of build/models/ur5/rtd_model_ur5.c")
                self.assertEqual(out.stderr, "", c.detail)


class DynUrdfCliTest(UrdfCase):
    """rtd-dyn --urdf's own errors, and a model larger than the workspace."""

    def test_errors(self):
        ur5 = UR5
        for args, rc, what in (([], 2, "no --urdf FILE given"), (["--urdf", "/nonexistent.urdf"], 3, "cannot read"),
                               (["--urdf", ur5, "--lock", "=2"], 2, "names no joint"),
                               (["--urdf", ur5, "--tip", "nowhere"], 3, "--tip nowhere: no link of this name"),
                               (["--urdf", os.path.join(HERE, "reject_floating.urdf")], 3, "floating joints are not supported")):
            with self.check(f"rtd-dyn --urdf error: {what}") as c:
                o = run([DYN_URDF, *args, "info"])
                c.detail = f"exit {o.returncode}: {o.stderr.strip()[:300]}"
                self.assertEqual(o.returncode, rc, c.detail)
                self.assertIn(what, o.stderr, c.detail)
                self.assertEqual(o.stdout, "", c.detail)

    def test_lock(self):
        with self.check("rtd-dyn --urdf --lock: the locked joints are gone") as c:
            o = run([DYN_URDF, "--urdf", UR5, "--lock", "elbow_joint=0.5,wrist_3_joint", "info"])
            c.detail = o.stdout + o.stderr
            self.assertEqual(o.returncode, 0, c.detail)
            self.assertEqual([r.split()[0] for r in o.stdout.splitlines()],
                             ["shoulder_pan_joint", "shoulder_lift_joint", "wrist_1_joint", "wrist_2_joint"], c.detail)

    def test_overflow(self):
        # finite numbers whose products overflow: no inf printed as a result
        with self.check("rtd-dyn: a result that overflows is an error of its line, not an inf") as c:
            with tempfile.TemporaryDirectory() as tmp:
                with open(os.path.join(HERE, "feature_tree.urdf")) as f:
                    text = f.read().replace('<origin xyz="0 0.2 0.4"', '<origin xyz="0 1e200 0.4"')
                p = os.path.join(tmp, "far.urdf")
                with open(p, "w") as f:
                    f.write(text)
                o = run([DYN_URDF, "--urdf", p, "crba"], "0 0 0 0 0\n")
            c.detail = o.stdout[:100] + o.stderr.strip()
            self.assertIn("1e200", text, "feature_tree.urdf has no origin 0 0.2 0.4 to move")
            self.assertEqual(o.returncode, 1, c.detail)
            self.assertEqual(o.stdout, "", c.detail)
            self.assertIn("stdin line 1: result 1 is not finite", o.stderr, c.detail)

    def test_a_long_chain(self):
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
            with self.check(f"rtd-dyn --urdf info on a {n}-joint chain") as c:
                o = run([DYN_URDF, "--urdf", p, "info"])
                c.detail = o.stderr.strip()
                self.assertEqual(o.returncode, 0, c.detail)
                self.assertEqual(len(o.stdout.splitlines()), n, c.detail)
            with self.check(f"rtd-dyn --urdf gravity on a {n}-joint chain matches Pinocchio") as c:
                rng = np.random.default_rng(64)
                q = rng.uniform(-1, 1, n)
                o = run([DYN_URDF, "--urdf", p, "gravity"], " ".join(repr(float(v)) for v in q) + "\n")
                pm = pin.buildModelFromUrdf(p)
                want = pin.computeGeneralizedGravity(pm, pm.createData(), q)
                got = np.array([float(x) for x in o.stdout.split()]) if o.returncode == 0 else np.zeros(0)
                err = np.max(np.abs(got - want)) / np.max(np.abs(want)) if got.shape == want.shape else math.inf
                c.detail = f"max rel err {err:.3g} {o.stderr.strip()}"
                self.assertLess(err, 1e-12, c.detail)
            with self.check(f"rtd-urdf2c accepts a {n}-joint chain (no --max-links)") as c:
                g = run([URDF2C, p, "-o", os.path.join(tmp, "chain.c")])
                c.detail = g.stderr.strip()
                self.assertEqual(g.returncode, 0, c.detail)


class CompareToolTest(UrdfCase):
    """make compare's tool: the mapping, a figure per algorithm, its exit statuses."""

    def test_compare_tool(self):
        ur5 = UR5
        tool = os.path.join(ROOT, "tools", "rtd-compare")
        o = run([sys.executable, tool, "--dyn", DYN_URDF, "--states", "20", "--tip", "tool0", ur5])
        lines = o.stdout.splitlines()
        with self.check("rtd-compare on the UR5: a figure per algorithm, all below 1e-13, exit 0",
                        o.stdout[-400:] + o.stderr[-200:]) as c:
            algos = {l.split()[0]: float(l.split()[1]) for l in lines if l.split() and l.split()[0] in ALGOS}
            self.assertEqual(o.returncode, 0, c.detail)
            self.assertEqual(set(algos), set(ALGOS), c.detail)
            for algo, err in algos.items():
                self.assertLess(err, 1e-13, f"{algo}: {c.detail}")
        with self.check("rtd-compare prints the joint mapping", o.stdout[:300]) as c:
            self.assertEqual(sum(bool(re.match(r"\s+\d+ \S+\s+->", l)) for l in lines), 6, c.detail)
            self.assertIn("shoulder_pan_joint", o.stdout, c.detail)
        with self.check("rtd-compare on a refused file: the reason, exit 3") as c:
            o = run([sys.executable, tool, "--dyn", DYN_URDF, os.path.join(HERE, "reject_floating.urdf")])
            c.detail = o.stdout + o.stderr
            self.assertEqual(o.returncode, 3, c.detail)
            self.assertIn("floating joints are not supported", o.stdout, c.detail)
        # a model that differs from Pinocchio's is caught: the UR5's table as built, against a file
        # whose forearm is 10 % heavier
        with self.check("rtd-compare: a model that differs from Pinocchio's exits 1") as c:
            with tempfile.TemporaryDirectory() as tmp:
                with open(ur5) as f:
                    text = f.read()
                heavier = re.sub(r'(<link name="forearm_link">.*?<mass value=")([0-9.]+)"',
                                 lambda m: f'{m.group(1)}{float(m.group(2)) * 1.1!r}"', text, count=1, flags=re.S)
                p = os.path.join(tmp, "ur5_heavier.urdf")
                with open(p, "w") as f:
                    f.write(heavier)
                o = run([sys.executable, tool, "--linked", "--dyn", dyn_path("ur5")[-1], "--states", "5", "--tip", "tool0", p])
            c.detail = o.stdout[-300:] + o.stderr[-300:]
            self.assertNotEqual(heavier, text, "no forearm_link mass to change in the UR5's file")
            self.assertEqual(o.returncode, 1, c.detail)


# ---------------------------------------------------------------- 2. the corpus
class FeatureCorpusTest(UrdfCase):
    """tests/urdf/feature_*.urdf: `make model` in each scalar, the file's expectations, Pinocchio."""

    def test_feature_files(self):
        files = corpus("feature_", (".urdf",))
        self.assertTrue(files, f"no feature_*.urdf in {HERE}")
        for path in files:
            stem = os.path.splitext(os.path.basename(path))[0]
            with self.group(stem):
                self.feature(path, stem, rng_for(stem), ARGS.corpus_states)

    def feature(self, path, stem, rng, count):
        name = "t_" + stem.replace("-", "_")
        d = directives(path, FEATURE_KEYS)
        with self.check(f"{stem} generates and builds") as c:
            out = make_model(ARGS.make, path, name, d)
            c.detail = out.stderr.strip()[-300:]
            self.assertEqual(out.returncode, 0, c.detail)
        if not c.passed:
            return
        dyn = dyn_path(name)
        info = run([*dyn, "info"])
        rows = [line.split() for line in info.stdout.splitlines()]
        for key, col in (("info-lower", 2), ("info-upper", 3), ("info-velocity", 4), ("info-effort", 5)):
            if key in d:
                with self.check(f"{stem} info {key[5:]} (an unknown limit is nan)") as c:
                    got = ",".join(f"{float(r[col]):g}" for r in rows)
                    c.detail = f"got {got}, expected {d[key]}"
                    self.assertEqual(got, d[key], c.detail)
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
            with self.check(f"{stem} warnings", f"expected {want!r}, got {warns}") as c:
                self.assertEqual(g.returncode, 0, c.detail)
                if want:
                    self.assertTrue(any(want in w and os.path.relpath(path, ROOT) + ":" in w for w in warns), c.detail)
                else:
                    self.assertEqual(warns, [], c.detail)
        if "strict" in d:
            with self.check(f"{stem} refused with --strict") as c:
                with tempfile.TemporaryDirectory() as tmp:
                    g = run(gen_args + ["--strict", "-o", os.path.join(tmp, "m.c")])
                    wrote = os.listdir(tmp)
                c.detail = g.stderr.strip()
                self.assertEqual(g.returncode, 1, c.detail)
                self.assertIn(d["strict"], g.stderr, c.detail)
                self.assertEqual(wrote, [], c.detail)
                self.assertNotIn("warning", g.stderr, c.detail)
            if os.path.exists(DYN_URDF):
                with self.check(f"{stem} refused by rtd-dyn --urdf --strict") as c:
                    o = run([DYN_URDF, "--urdf", path, "--strict", "info"])
                    c.detail = o.stderr.strip()
                    self.assertEqual(o.returncode, 3, c.detail)
                    self.assertIn(d["strict"], o.stderr, c.detail)
                    self.assertEqual(o.stdout, "", c.detail)
        self.dyn_urdf_same(stem, path, d, dyn)
        if "joints" in d:
            with self.check(f"{stem} joint order") as c:
                got = ",".join(r[0] for r in rows)
                c.detail = f"got {got}, expected {d['joints']}"
                self.assertEqual(got, d["joints"], c.detail)
        if "types" in d:
            with self.check(f"{stem} joint types") as c:
                got = ",".join(r[1] for r in rows)
                c.detail = f"got {got}, expected {d['types']}"
                self.assertEqual(got, d["types"], c.detail)
        source = os.path.join(ROOT, "build", "models", name, f"rtd_model_{name}.c")
        for field in ("q_soft_min", "q_soft_max", "q_min", "q_max", "damping", "coulomb", "mass"):
            if field in d:
                with self.check(f"{stem} table {field}") as c:
                    want = [float(x) for x in d[field].split(",")]
                    got = table_values(source, field)
                    c.detail = f"got {got}, expected {want}"
                    self.assertEqual(len(got), len(want), c.detail)
                    for a, b in zip(got, want):
                        self.assertLessEqual(abs(a - b), 1e-12 * max(1, abs(b)), c.detail)
        for scalar in ("f32", "q16", "struct"):
            with self.check(f"{stem} builds with SCALAR={scalar}") as c:
                o = make_model(ARGS.make, path, name, d, scalar)
                c.detail = o.stderr.strip()[-300:]
                self.assertEqual(o.returncode, 0, c.detail)
                if scalar != "struct":
                    info = run([*dyn_path(name, scalar), "info"])
                    c.detail = info.stderr.strip() or f"rtd_model_check passes in {scalar}"
                    self.assertEqual(info.returncode, 0, c.detail)
        if d.get("pinocchio", "yes") == "no":
            return
        robot = Robot(stem, dyn, pin_model_for(path, d), d.get("tip") or d["pin-tip"])
        self.compare_all(robot, rng, count, stem)
        if d.get("friction") == "yes":
            states = robot.sample(rng, count)
            damping, coulomb = table_values(source, "damping"), table_values(source, "coulomb")
            with open(source) as f:
                cv = float(re.search(r"\.coulomb_v = RTD_C\(([^)]*)\)", f.read()).group(1))

            def with_friction(algo, q, qd, qdd, tau):
                f = np.array([damping[i] * qd[i] + coulomb[i] * qd[i] / math.sqrt(qd[i] ** 2 + cv ** 2)
                              for i in range(robot.n)])
                if algo == "rnea":
                    return robot.reference("rnea", q, qd, qdd, tau) + f
                return robot.reference("aba", q, qd, qdd, tau - f)

            for algo in ("rnea", "aba"):
                with self.check(f"{stem} {algo} --friction vs pinocchio + damping + smooth Coulomb") as c:
                    err, detail = robot.compare(algo, states, ("--friction",), with_friction)
                    c.detail = f"max rel err {err:.3g} ({detail})"
                    self.assertLessEqual(err, TOL, c.detail)


class RejectionCorpusTest(UrdfCase):
    """tests/urdf/reject_*.urdf: exit 1 (or the file's status=), a message naming the file, its
    line, the element and the reason, nothing written."""

    def test_rejection_files(self):
        files = corpus("reject_", (".urdf", ".xacro"))
        self.assertTrue(files, f"no reject_*.urdf in {HERE}")
        for path in files:
            stem = os.path.splitext(os.path.basename(path))[0]
            with self.check(f"{stem} rejected") as c:
                d = directives(path, REJECT_KEYS)
                with tempfile.TemporaryDirectory() as tmp:
                    src = os.path.join(tmp, "out.c")
                    rel = os.path.relpath(path, ROOT)
                    out = run([URDF2C, rel, "-o", src, *shlex.split(opts_of(d))])
                    msg = out.stderr.strip()
                    wrote = os.listdir(tmp)
                c.detail = msg
                want_rc = int(d.get("status", "1"))
                self.assertEqual(out.returncode, want_rc, f"exit {out.returncode}, expected {want_rc} [{msg}]")
                self.assertEqual(wrote, [], f"wrote {wrote} [{msg}]")
                if d.get("file", "yes") == "yes":
                    self.assertRegex(msg, re.escape(rel) + r":(\d+:)? ", "message does not name the file")
                if "line" in d:
                    self.assertIn(f"{rel}:{d['line']}:", msg, f"message does not name line {d['line']}")
                self.assertIn(d["element"], msg, f"message does not name the element {d['element']!r}")
                self.assertIn(d["reason"].lower(), msg.lower(), f"message does not give the reason {d['reason']!r}")
                self.assertNotIn("Traceback", msg, "a Python traceback")


# ---------------------------------------------------------------- 5. mutated corpus files
class MutationTest(UrdfCase):
    """Corpus files with attributes garbled or removed and lines dropped or repeated: the generator
    (the C program) must end with 0, or with status 1 and a last line "rtd-urdf2c: FILE...", never
    with a signal or a sanitizer report."""

    def mutations(self, seed, count, gen, label):
        with self.check(f"{label} on {count} mutated corpus files: a message or a table, never a crash") as c:
            rng = random.Random(seed)
            files = corpus("", (".urdf",))
            self.assertTrue(files, f"no *.urdf in {HERE}")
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
            c.detail = f"{accepted} accepted, {count - accepted} rejected with a message"
            if problems:
                self.fail("; ".join(problems[:3]))

    def test_generator(self):
        self.mutations(SEED, 500, URDF2C, "rtd-urdf2c")

    def test_generator_with_sanitizers(self):
        if not ARGS.urdf2c_san:
            self.skipTest("no --urdf2c-san (make test-urdf passes it in SAN=1 f64 builds)")
        self.mutations(SEED + 1, 300, os.path.abspath(ARGS.urdf2c_san), "rtd-urdf2c (sanitizers)")


SUBJECTS = [ReferenceRobotsTest, DynCliTest, GeneratedFilesTest, Urdf2cCliTest, DynUrdfCliTest, CompareToolTest,
            FeatureCorpusTest, RejectionCorpusTest, MutationTest]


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
    global ARGS, SEED, VARIANT_SUFFIX, URDF2C, DYN_URDF, UR5, DP
    ARGS = args
    VARIANT_SUFFIX = args.variant_suffix
    URDF2C = os.path.abspath(args.urdf2c)
    DYN_URDF = os.path.abspath(args.dyn_urdf)
    UR5 = os.path.join(args.robots, "ur_description/urdf/ur5_robot.urdf")
    DP = os.path.join(args.robots, "double_pendulum_description/urdf/double_pendulum.urdf")
    SEED = int(os.environ.get("RTD_SEED") or np.random.SeedSequence().entropy % 2**32)
    print(f"urdf: seed {SEED}", flush=True)

    result = checks.run(SUBJECTS, "urdf ", args.results)

    print("urdf: largest relative errors against Pinocchio:")
    for label in ("ur5", "double_pendulum", "ur5 f32"):
        for algo in ALGOS:
            if (label, algo) in worst:
                print(f"  {label:16s} {algo:8s} {worst[(label, algo)]:.3g}")
    print(f"urdf: {result.passed} passed, {result.failed} failed")
    return 1 if result.failed or not result.passed else 0


if __name__ == "__main__":
    sys.exit(main())
