#!/usr/bin/env python3
"""Tests of the quantisation check, one rule in C (rtd/quant.h, src/urdf/quant.c), run two ways:
build/f64/rtd-quantcheck on URDF files (--urdf) and on the compiled-in tables (--model), and the
URDF reader inside build/f64/rtd-urdf2c --q-frac F (warning naming the worst parameter and what
to change, refusal past the second bound; no check without --q-frac). Both print the same message.

usage: run_tests.py RESULTS_FILE   (writes "PASSED FAILED"; exit 1 on any failure)
"""
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
QC = os.path.join(ROOT, "build", "f64", "rtd-quantcheck")  # make builds both
URDF2C = os.path.join(ROOT, "build", "f64", "rtd-urdf2c")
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
    return subprocess.run(args, capture_output=True, text=True)


# Two links, in the place of the C table the Python tool read: joint2's moments @IXX@ next to a
# product of inertia of 1e-9, its effort limit @TAU@; joint1's mass @MASS@, its frame turned by
# @RPY@ about z (rotation entries of @RPY@ itself) and offset by 1e-6 m next to 0.1 m (vector
# components).
TWO = """<?xml version="1.0"?>
<robot name="t2">
  <link name="base"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="1e-6 0 0.1" rpy="0 0 @RPY@"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="50" velocity="10"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.3 0 0"/><mass value="@MASS@"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.6 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="@TAU@" velocity="10"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.2 0 0"/><mass value="1.5"/>
      <inertia ixx="@IXX@" ixy="1e-9" ixz="0" iyy="@IXX@" iyz="0" izz="@IXX@"/></inertial>
  </link>
</robot>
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
    out = run([QC, "--model", "arm5", "--model", "lecture_2link"])
    report(out.returncode == 0 and out.stdout.count(": ok:") == 2 and "joint 'wrist' inertia.zz" in out.stdout,
           "shipped tables pass, the worst parameter named", out.stdout + out.stderr)
    out = run([QC, "--model", "ur5"])
    report(out.returncode == 0 and "model ur5: ok: quantised to Q16.16" in out.stdout, "the generated ur5 table passes",
           out.stdout + out.stderr)
    out = run([QC, "--model", "double_pendulum"])
    report(out.returncode == 0 and "model double_pendulum: warning:" in out.stderr and "joint 'joint1' inertia" in out.stderr
           and "QFRAC above 16" in out.stderr, "the double pendulum (moments of 4e-4 kg m^2) warns", out.stdout + out.stderr)
    out = run([QC, "--frac", "20", "--model", "double_pendulum"])
    report(out.returncode == 0 and ": ok:" in out.stdout and "Q12.20" in out.stdout, "... and is fine in Q12.20",
           out.stdout + out.stderr)
    out = run([QC, "--model", "no_such_model"])
    report(out.returncode == 2 and "no_such_model" in out.stderr and "arm5" in out.stderr and "double_pendulum" in out.stderr,
           "an unknown model is an error listing the compiled-in ones", out.stderr)
    for args, what in (([], "give --urdf"), (["--frac", "40", "--model", "arm5"], "14 to 24"),
                       (["--frac"], "needs a value"), (["arm5.c"], "unrecognized"),
                       (["--model", "arm5", "--tip", "x"], "--urdf only")):
        out = run([QC, *args])
        report(out.returncode == 2 and what in out.stderr and "usage:" in out.stderr,
               f"rtd-quantcheck {' '.join(args)}: a usage error", out.stderr)
    out = run([QC, "--bogus"])
    report(out.returncode == 2 and "unknown or incomplete option '--bogus'" in out.stderr and "--help" in out.stderr
           and len(out.stderr.splitlines()) == 1, "rtd-quantcheck --bogus: one line naming the option", out.stderr)
    out = run([QC, "--help"])
    report(out.returncode == 0 and out.stdout.startswith("usage: rtd-quantcheck") and "--frac F" in out.stdout
           and not out.stderr, "rtd-quantcheck --help: the usage on stdout, exit 0", out.stdout + out.stderr)

    with tempfile.TemporaryDirectory() as d:
        def two(ixx, tau="30", rpy="0", mass="2.0"):
            p = os.path.join(d, "t2.urdf")
            with open(p, "w") as f:
                f.write(TWO.replace("@IXX@", ixx).replace("@TAU@", tau).replace("@RPY@", rpy).replace("@MASS@", mass))
            return p
        out = run([QC, "--urdf", two("0.01")])
        report(out.returncode == 0 and ": ok:" in out.stdout and "inertia.xy" not in out.stdout,
               "moments of 1e-2 are fine, a product of 1e-9 beside them loses nothing that matters", out.stdout + out.stderr)
        # rpy 1e-5: E holds sin(1e-5) = 0.66 LSB, which would lose half of itself, but a rotation's
        # entries are measured against 1; the same for p.x = 1e-6 against |p| = 0.1.
        out = run([QC, "--urdf", two("0.01", rpy="1e-5")])
        report(out.returncode == 0 and ": ok:" in out.stdout and " E[" not in out.stdout and " p.x" not in out.stdout,
               "a rotation's entries and a vector's components are measured against its scale", out.stdout + out.stderr)
        # 5e-4 kg m^2 = 32.77 LSB: rounding loses 0.23 / 32.77 = 0.71 %; 3e-4 = 19.66 LSB loses 1.7 %.
        out = run([QC, "--urdf", two("0.0005")])
        report(out.returncode == 0 and ": ok:" in out.stdout and "loses 0.71 %" in out.stdout, "a moment of 5e-4 kg m^2 is fine",
               out.stdout + out.stderr)
        out = run([QC, "--urdf", two("0.0003")])
        report(out.returncode == 0 and ": warning:" in out.stderr and "joint 'joint2' inertia.xx" in out.stderr
               and "1 % warning bound" in out.stderr and "QFRAC above 16" in out.stderr and "t2.urdf:13:" in out.stderr,
               "a moment of 3e-4 kg m^2 warns, naming file, line, joint, field and what to change", out.stdout + out.stderr)
        out = run([QC, "--frac", "20", "--urdf", two("0.0003")])
        report(out.returncode == 0 and ": ok:" in out.stdout and "Q12.20" in out.stdout, "the same table is fine in Q12.20",
               out.stdout + out.stderr)
        out = run([QC, "--urdf", two("1e-5")])
        report(out.returncode == 1 and ": refused:" in out.stderr and "joint 'joint2' inertia" in out.stderr
               and "25 % refusal bound" in out.stderr, "a moment of 1e-5 kg m^2 (0.66 LSB) is refused", out.stdout + out.stderr)
        out = run([QC, "--urdf", two("1e-5"), "--lock", "joint2"])
        report(out.returncode == 0 and ": ok:" in out.stdout and "joint2" not in out.stdout,
               "--lock joint2 merges its link into joint1's (nothing small is left)", out.stdout + out.stderr)
        out = run([QC, "--urdf", two("1e-5"), "--tip", "nowhere"])
        report(out.returncode == 2 and "--tip nowhere" in out.stderr, "--tip goes to the reader (an unknown link: exit 2)",
               out.stderr)
        out = run([QC, "--urdf", two("0.01", tau="50000")])
        report(out.returncode == 1 and "joint 'joint2' tau_max" in out.stderr and "saturates" in out.stderr
               and "QFRAC below 16" in out.stderr, "a limit beyond Q16.16's range (32768) is refused as saturating",
               out.stdout + out.stderr)
        out = run([QC, "--frac", "20", "--urdf", two("0.01", tau="3000")])
        report(out.returncode == 1 and "tau_max" in out.stderr and "saturates" in out.stderr and "2048" in out.stderr,
               "Q12.20's range is 2048: 3000 saturates", out.stdout + out.stderr)
        out = run([QC, "--frac", "20", "--urdf", two("0.01", tau="2000")])
        report(out.returncode == 0 and "saturates" not in out.stdout + out.stderr, "... and 2000 does not",
               out.stdout + out.stderr)
        # The rounding is RTD_C's (nearest, ties away from zero; tests/test_quant.c pins it value by
        # value): a mass of 2.5 LSB becomes 3 LSB (not 2, as ties to even would) and loses 20 %.
        lsb = 2.0 ** -16
        out = run([QC, "--urdf", two("0.01", mass=repr(2.5 * lsb))])
        m = re.search(r"joint 'joint1' mass = \S+ -> (\S+): loses 20.00 %", out.stderr)
        report(out.returncode == 0 and m is not None and abs(float(m.group(1)) / (3 * lsb) - 1) < 1e-5,
               "rounding is RTD_C's: 2.5 LSB becomes 3 LSB (a warning)", out.stderr)
        # One implementation: rtd-urdf2c --q-frac says what rtd-quantcheck says, word for word.
        same = True
        for ixx in ("0.0003", "1e-5"):
            q = run([QC, "--urdf", two(ixx)]).stderr
            g = run([URDF2C, two(ixx), "-o", os.path.join(d, "g", "t2.c"), "--q-frac", "16"]).stderr
            msg = q[q.index("quantised to"):].strip() if "quantised to" in q else None
            same = same and msg is not None and msg in g
        report(same, "rtd-urdf2c --q-frac 16 gives rtd-quantcheck's message", f"{q} | {g}")
        bad = os.path.join(d, "bad.urdf")
        with open(bad, "w") as f:
            f.write('<?xml version="1.0"?>\n<robot name="b">\n  <link name="a">\n</robot>\n')
        out = run([QC, "--urdf", bad])
        report(out.returncode == 2 and f"{bad}:" in out.stderr, "an unreadable file is an error naming file and line", out.stderr)
        out = run([QC, "--urdf", os.path.join(d, "missing.urdf")])
        report(out.returncode == 2 and "missing.urdf" in out.stderr, "a missing file is an error", out.stderr)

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
