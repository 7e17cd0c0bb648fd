#!/usr/bin/env python3
"""Tests of the quantisation check: tools/rtd-quantcheck on C tables, and the same rule inside the
URDF reader, run by build/f64/rtd-urdf2c --q-frac F (warning naming the worst parameter and what
to change, refusal past the second bound; no check without --q-frac).

usage: run_tests.py RESULTS_FILE   (writes "PASSED FAILED"; exit 1 on any failure)
"""
import importlib.machinery
import importlib.util
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
QC = os.path.join(ROOT, "tools", "rtd-quantcheck")
URDF2C = os.path.join(ROOT, "build", "f64", "rtd-urdf2c")  # the C generator (make builds it)
passed = failed = 0


def report(ok, what, detail=""):
    global passed, failed
    if ok:
        passed += 1
        print(f"ok    quantcheck: {what}")
    else:
        failed += 1
        print(f"FAIL  quantcheck: {what}: {detail}")


def run(args):
    return subprocess.run([sys.executable] + args, capture_output=True, text=True)


def load_qc():
    loader = importlib.machinery.SourceFileLoader("rtd_quantcheck", QC)
    spec = importlib.util.spec_from_loader("rtd_quantcheck", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


TABLE = """#include "rtd/models.h"
#define M1 2.0
static const rtd_link_t links[2] = {
    {
        .name = "joint1", .parent = -1, .type = RTD_JOINT_REVOLUTE,
        .E = RTD_MAT3_IDENTITY, .p = RTD_VEC3(0, 0, 0),
        .mass = RTD_C(M1), .com = RTD_VEC3(0.6 / 2, 0, 0), .inertia = RTD_SYM3(0.02, 0.03, 0.04, 0, 0, 0),
        .qd_max = RTD_C(10), .tau_max = RTD_C(50),
    },
    {
        .name = "joint2", .parent = 0, .type = RTD_JOINT_REVOLUTE,
        .E = RTD_MAT3_IDENTITY, .p = RTD_VEC3(0.6, 0, 0),
        .mass = RTD_C(1.5), .com = RTD_VEC3(0.2, 0, 0), .inertia = RTD_SYM3(@IXX@, @IXX@, @IXX@, 1e-9, 0, 0),
        .qd_max = RTD_C(10), .tau_max = RTD_C(@TAU@),
    },
};
const rtd_model_t rtd_model_t2 = {
    .name = "t2", .n = 2, .links = links, .gravity = RTD_VEC3(0, -9.81, 0), .coulomb_v = RTD_C(0.01),
    .tool_link = 1, .tool_R = RTD_MAT3_IDENTITY, .tool_p = RTD_VEC3(0.4, 0, 0),
};
"""

URDF = """<?xml version="1.0"?>
<robot name="tiny">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="20" velocity="3"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0 0 0.05"/><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="5" velocity="3"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0 0 0.01"/><mass value="0.05"/>
      <inertia ixx="@I@" ixy="0" ixz="0" iyy="@I@" iyz="0" izz="@I@"/></inertial>
  </link>
</robot>
"""


def main():
    results = sys.argv[1]
    qc = load_qc()
    # The rounding is RTD_C's (tests/test_q16.c pins the C side to the same values).
    lsb = 2.0 ** -16
    cases = [(1.5 * lsb, 2 * lsb), (-1.5 * lsb, -2 * lsb), (0.49 * lsb, 0.0), (-0.51 * lsb, -lsb), (1.0, 1.0)]
    report(all(qc.quantise(x, 16) == (q, False) for x, q in cases), "quantise rounds like RTD_C (nearest, ties away)",
           str([qc.quantise(x, 16) for x, _ in cases]))
    report(qc.quantise(1e6, 16)[1] and qc.quantise(-40000.0, 16)[1] and not qc.quantise(2000.0, 20)[1]
           and qc.quantise(3000.0, 20)[1], "quantise saturates at the format's range (Q16.16 32768, Q12.20 2048)")

    out = run([QC, os.path.join(ROOT, "src/models/arm5.c"), os.path.join(ROOT, "src/models/lecture_2link.c")])
    report(out.returncode == 0 and out.stdout.count(": ok:") == 2 and "joint 'wrist' inertia.zz" in out.stdout,
           "shipped tables pass, the worst parameter named", out.stdout + out.stderr)

    with tempfile.TemporaryDirectory() as d:
        def table(ixx, tau="30"):
            p = os.path.join(d, "t.c")
            with open(p, "w") as f:
                f.write(TABLE.replace("@IXX@", ixx).replace("@TAU@", tau))
            return p
        out = run([QC, table("0.01")])
        report(out.returncode == 0 and ": ok:" in out.stdout, "a table with moments of 1e-2 is fine", out.stdout + out.stderr)
        # 5e-4 kg m^2 = 32.8 LSB: rounding loses 0.2 / 32.8 = 0.6 %; 3e-4 = 19.66 LSB loses 1.7 %.
        out = run([QC, table("0.0003")])
        report(out.returncode == 0 and "warning" in out.stderr and "joint 'joint2' inertia.xx" in out.stderr
               and "1 % warning bound" in out.stderr, "a moment of 3e-4 kg m^2 warns, naming joint and field",
               out.stdout + out.stderr)
        out = run([QC, "--frac", "20", table("0.0003")])
        report(out.returncode == 0 and ": ok:" in out.stdout, "the same table is fine in Q12.20", out.stdout + out.stderr)
        out = run([QC, table("1e-5")])
        report(out.returncode == 1 and "refused" in out.stderr and "joint 'joint2' inertia" in out.stderr
               and "25 % refusal bound" in out.stderr, "a moment of 1e-5 kg m^2 (0.66 LSB) is refused", out.stdout + out.stderr)
        out = run([QC, table("0.01", tau="50000")])
        report(out.returncode == 1 and "joint 'joint2' tau_max" in out.stderr and "saturates" in out.stderr,
               "a limit beyond the range is refused as saturating", out.stdout + out.stderr)
        bad = os.path.join(d, "bad.c")
        with open(bad, "w") as f:
            f.write('static const rtd_link_t l[1] = {{ .name = "j",\n .mass = RTD_C(foo(2)), }};\n')
        out = run([QC, bad])
        report(out.returncode == 2 and f"{bad}:2" in out.stderr and "foo(2)" in out.stderr,
               "an unreadable value is an error naming file and line", out.stderr)
        out = run([QC, os.path.join(d, "missing.c")])
        report(out.returncode == 2 and "missing.c" in out.stderr, "a missing file is an error", out.stderr)

        def urdf(moment, *extra):
            p = os.path.join(d, "tiny.urdf")
            with open(p, "w") as f:
                f.write(URDF.replace("@I@", moment))
            src = os.path.join(d, "out", "tiny.c")
            if os.path.exists(src):
                os.remove(src)
            o = subprocess.run([URDF2C, p, "-o", src] + list(extra), capture_output=True, text=True)
            return o, os.path.exists(src)
        o, wrote = urdf("1e-2", "--q-frac", "16")
        report(o.returncode == 0 and wrote and "warning" not in o.stderr, "rtd-urdf2c --q-frac 16: a plain arm passes quietly", o.stderr)
        o, wrote = urdf("3e-4", "--q-frac", "16")
        report(o.returncode == 0 and wrote and "warning" in o.stderr and "tiny.urdf:" in o.stderr
               and "joint 'wrist' inertia" in o.stderr and "QFRAC above 16" in o.stderr,
               "rtd-urdf2c warns, naming file, line, joint, parameter and what to change", o.stderr)
        o, wrote = urdf("1e-5", "--q-frac", "16")
        report(o.returncode == 1 and not wrote and "joint 'wrist'" in o.stderr and "refusal bound" in o.stderr
               and "QFRAC above 16" in o.stderr, "rtd-urdf2c refuses past the second bound and writes nothing", o.stderr)
        o, wrote = urdf("1e-5")
        report(o.returncode == 0 and wrote and not o.stderr, "rtd-urdf2c without --q-frac does not check", o.stderr)
        o, wrote = urdf("1e-5", "--q-frac", "0")
        report(o.returncode == 0 and wrote, "rtd-urdf2c --q-frac 0 skips the check", o.stderr)
        o, wrote = urdf("1e-5", "--q-frac", "20")
        report(o.returncode == 0 and wrote and "Q12.20" in o.stderr, "rtd-urdf2c --q-frac 20 checks Q12.20 (warns only)", o.stderr)
        o, wrote = urdf("1e-2", "--q-frac", "40")
        report(o.returncode == 2 and not wrote and "--q-frac 40" in o.stderr, "rtd-urdf2c rejects a bad --q-frac", o.stderr)

    with open(results, "w") as f:
        f.write(f"{passed} {failed}\n")
    print(f"quantcheck: {passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
