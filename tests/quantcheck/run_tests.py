#!/usr/bin/env python3
"""Tests of the quantisation check, one rule in C (rtd/quant.h, src/urdf/quant.c), run two ways:
build/f64/rtd-quantcheck on URDF files (--urdf) and on the compiled-in tables (--model), and the
URDF reader inside build/f64/rtd-urdf2c --q-frac F (warning naming the worst parameter and what
to change, refusal past the second bound; no check without --q-frac). Both print the same message.

unittest cases, a check a subTest (tools/rtdtools/checks.py): a line per check, "ok    quantcheck:
WHAT" or "FAIL  quantcheck: WHAT: why".

usage: run_tests.py RESULTS_FILE   (writes "PASSED FAILED"; exit 1 on any failure)
"""
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
from rtdtools import checks  # noqa: E402

QC = os.path.join(ROOT, "build", "f64", "rtd-quantcheck")  # make builds both
URDF2C = os.path.join(ROOT, "build", "f64", "rtd-urdf2c")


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


class CompiledTablesTest(checks.CheckCase):
    """rtd-quantcheck --model NAME: the tables rtd-ctl links."""

    def test_shipped_and_generated_tables(self):
        with self.check("shipped tables pass, the worst parameter named"):
            out = run([QC, "--model", "arm5", "--model", "lecture_2link"])
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertEqual(out.stdout.count(": ok:"), 2, out.stdout + out.stderr)
            self.assertIn("joint 'wrist' inertia.zz", out.stdout, out.stderr)
        with self.check("the generated ur5 table passes"):
            out = run([QC, "--model", "ur5"])
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn("model ur5: ok: quantised to Q16.16", out.stdout, out.stderr)

    def test_the_double_pendulum(self):
        with self.check("the double pendulum (moments of 4e-4 kg m^2) warns"):
            out = run([QC, "--model", "double_pendulum"])
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            for what in ("model double_pendulum: warning:", "joint 'joint1' inertia", "QFRAC above 16"):
                self.assertIn(what, out.stderr, out.stdout)
        with self.check("... and is fine in Q12.20"):
            out = run([QC, "--frac", "20", "--model", "double_pendulum"])
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn(": ok:", out.stdout, out.stderr)
            self.assertIn("Q12.20", out.stdout, out.stderr)

    def test_an_unknown_model(self):
        with self.check("an unknown model is an error listing the compiled-in ones"):
            out = run([QC, "--model", "no_such_model"])
            self.assertEqual(out.returncode, 2, out.stderr)
            for what in ("no_such_model", "arm5", "double_pendulum"):
                self.assertIn(what, out.stderr)


class CommandLineTest(checks.CheckCase):
    """rtd-quantcheck's bad command lines and --help."""

    def test_usage_errors(self):
        for args, what in (([], "give --urdf"), (["--frac", "40", "--model", "arm5"], "14 to 24"),
                           (["--frac"], "needs a value"), (["arm5.c"], "unrecognized"),
                           (["--model", "arm5", "--tip", "x"], "--urdf only")):
            with self.check(f"rtd-quantcheck {' '.join(args)}: a usage error"):
                out = run([QC, *args])
                self.assertEqual(out.returncode, 2, out.stderr)
                self.assertIn(what, out.stderr)
                self.assertIn("usage:", out.stderr)

    def test_an_unknown_option(self):
        with self.check("rtd-quantcheck --bogus: one line naming the option"):
            out = run([QC, "--bogus"])
            self.assertEqual(out.returncode, 2, out.stderr)
            self.assertIn("unknown or incomplete option '--bogus'", out.stderr)
            self.assertIn("--help", out.stderr)
            self.assertEqual(len(out.stderr.splitlines()), 1, out.stderr)

    def test_help(self):
        with self.check("rtd-quantcheck --help: the usage on stdout, exit 0"):
            out = run([QC, "--help"])
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertTrue(out.stdout.startswith("usage: rtd-quantcheck"), out.stdout + out.stderr)
            self.assertIn("--frac F", out.stdout, out.stderr)
            self.assertEqual(out.stderr, "")


class TempDirCase(checks.CheckCase):
    def setUp(self):
        tmp = tempfile.TemporaryDirectory()
        self.addCleanup(tmp.cleanup)
        self.d = tmp.name

    def two(self, ixx, tau="30", rpy="0", mass="2.0"):
        """TWO with these values, as t2.urdf in the test's folder."""
        p = os.path.join(self.d, "t2.urdf")
        with open(p, "w") as f:
            f.write(TWO.replace("@IXX@", ixx).replace("@TAU@", tau).replace("@RPY@", rpy).replace("@MASS@", mass))
        return p


class UrdfFileTest(TempDirCase):
    """rtd-quantcheck --urdf FILE on the two-link file TWO."""

    def test_small_values_against_their_scale(self):
        with self.check("moments of 1e-2 are fine, a product of 1e-9 beside them loses nothing that matters"):
            out = run([QC, "--urdf", self.two("0.01")])
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn(": ok:", out.stdout, out.stderr)
            self.assertNotIn("inertia.xy", out.stdout)
        # rpy 1e-5: E holds sin(1e-5) = 0.66 LSB, which would lose half of itself, but a rotation's
        # entries are measured against 1; the same for p.x = 1e-6 against |p| = 0.1.
        with self.check("a rotation's entries and a vector's components are measured against its scale"):
            out = run([QC, "--urdf", self.two("0.01", rpy="1e-5")])
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn(": ok:", out.stdout, out.stderr)
            self.assertNotIn(" E[", out.stdout)
            self.assertNotIn(" p.x", out.stdout)

    def test_the_bounds(self):
        # 5e-4 kg m^2 = 32.77 LSB: rounding loses 0.23 / 32.77 = 0.71 %; 3e-4 = 19.66 LSB loses 1.7 %.
        with self.check("a moment of 5e-4 kg m^2 is fine"):
            out = run([QC, "--urdf", self.two("0.0005")])
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn(": ok:", out.stdout, out.stderr)
            self.assertIn("loses 0.71 %", out.stdout, out.stderr)
        with self.check("a moment of 3e-4 kg m^2 warns, naming file, line, joint, field and what to change"):
            out = run([QC, "--urdf", self.two("0.0003")])
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            for what in (": warning:", "joint 'joint2' inertia.xx", "1 % warning bound", "QFRAC above 16", "t2.urdf:13:"):
                self.assertIn(what, out.stderr, out.stdout)
        with self.check("the same table is fine in Q12.20"):
            out = run([QC, "--frac", "20", "--urdf", self.two("0.0003")])
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn(": ok:", out.stdout, out.stderr)
            self.assertIn("Q12.20", out.stdout, out.stderr)
        with self.check("a moment of 1e-5 kg m^2 (0.66 LSB) is refused"):
            out = run([QC, "--urdf", self.two("1e-5")])
            self.assertEqual(out.returncode, 1, out.stdout + out.stderr)
            for what in (": refused:", "joint 'joint2' inertia", "25 % refusal bound"):
                self.assertIn(what, out.stderr, out.stdout)

    def test_lock_and_tip(self):
        with self.check("--lock joint2 merges its link into joint1's (nothing small is left)"):
            out = run([QC, "--urdf", self.two("1e-5"), "--lock", "joint2"])
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn(": ok:", out.stdout, out.stderr)
            self.assertNotIn("joint2", out.stdout)
        with self.check("--tip goes to the reader (an unknown link: exit 2)"):
            out = run([QC, "--urdf", self.two("1e-5"), "--tip", "nowhere"])
            self.assertEqual(out.returncode, 2, out.stderr)
            self.assertIn("--tip nowhere", out.stderr)

    def test_saturation(self):
        with self.check("a limit beyond Q16.16's range (32768) is refused as saturating"):
            out = run([QC, "--urdf", self.two("0.01", tau="50000")])
            self.assertEqual(out.returncode, 1, out.stdout + out.stderr)
            for what in ("joint 'joint2' tau_max", "saturates", "QFRAC below 16"):
                self.assertIn(what, out.stderr, out.stdout)
        with self.check("Q12.20's range is 2048: 3000 saturates"):
            out = run([QC, "--frac", "20", "--urdf", self.two("0.01", tau="3000")])
            self.assertEqual(out.returncode, 1, out.stdout + out.stderr)
            for what in ("tau_max", "saturates", "2048"):
                self.assertIn(what, out.stderr, out.stdout)
        with self.check("... and 2000 does not"):
            out = run([QC, "--frac", "20", "--urdf", self.two("0.01", tau="2000")])
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertNotIn("saturates", out.stdout + out.stderr)

    def test_rounding(self):
        # The rounding is RTD_C's (nearest, ties away from zero; tests/test_quant.c pins it value by
        # value): a mass of 2.5 LSB becomes 3 LSB (not 2, as ties to even would) and loses 20 %.
        with self.check("rounding is RTD_C's: 2.5 LSB becomes 3 LSB (a warning)"):
            lsb = 2.0 ** -16
            out = run([QC, "--urdf", self.two("0.01", mass=repr(2.5 * lsb))])
            self.assertEqual(out.returncode, 0, out.stderr)
            m = re.search(r"joint 'joint1' mass = \S+ -> (\S+): loses 20.00 %", out.stderr)
            self.assertIsNotNone(m, out.stderr)
            self.assertLess(abs(float(m.group(1)) / (3 * lsb) - 1), 1e-5, out.stderr)

    def test_files_it_cannot_read(self):
        with self.check("an unreadable file is an error naming file and line"):
            bad = os.path.join(self.d, "bad.urdf")
            with open(bad, "w") as f:
                f.write('<?xml version="1.0"?>\n<robot name="b">\n  <link name="a">\n</robot>\n')
            out = run([QC, "--urdf", bad])
            self.assertEqual(out.returncode, 2, out.stderr)
            self.assertIn(f"{bad}:", out.stderr)
        with self.check("a missing file is an error"):
            out = run([QC, "--urdf", os.path.join(self.d, "missing.urdf")])
            self.assertEqual(out.returncode, 2, out.stderr)
            self.assertIn("missing.urdf", out.stderr)


class Urdf2cTest(TempDirCase):
    """The same rule inside rtd-urdf2c --q-frac F."""

    def test_one_implementation(self):
        # One implementation: rtd-urdf2c --q-frac says what rtd-quantcheck says, word for word.
        with self.check("rtd-urdf2c --q-frac 16 gives rtd-quantcheck's message"):
            for ixx in ("0.0003", "1e-5"):
                q = run([QC, "--urdf", self.two(ixx)]).stderr
                g = run([URDF2C, self.two(ixx), "-o", os.path.join(self.d, "g", "t2.c"), "--q-frac", "16"]).stderr
                self.assertIn("quantised to", q, f"{q} | {g}")
                msg = q[q.index("quantised to"):].strip()
                self.assertIn(msg, g, f"{q} | {g}")

    def urdf(self, moment, *extra):
        """rtd-urdf2c on URDF with MOMENT: its result, and whether it wrote the table."""
        p = os.path.join(self.d, "tiny.urdf")
        with open(p, "w") as f:
            f.write(URDF.replace("@I@", moment))
        src = os.path.join(self.d, "out", "tiny.c")
        if os.path.exists(src):
            os.remove(src)
        o = subprocess.run([URDF2C, p, "-o", src] + list(extra), capture_output=True, text=True)
        return o, os.path.exists(src)

    def test_q_frac(self):
        with self.check("rtd-urdf2c --q-frac 16: a plain arm passes quietly"):
            o, wrote = self.urdf("1e-2", "--q-frac", "16")
            self.assertEqual(o.returncode, 0, o.stderr)
            self.assertTrue(wrote, o.stderr)
            self.assertNotIn("warning", o.stderr)
        with self.check("rtd-urdf2c warns, naming file, line, joint, parameter and what to change"):
            o, wrote = self.urdf("3e-4", "--q-frac", "16")
            self.assertEqual(o.returncode, 0, o.stderr)
            self.assertTrue(wrote, o.stderr)
            for what in ("warning", "tiny.urdf:", "joint 'wrist' inertia", "QFRAC above 16"):
                self.assertIn(what, o.stderr)
        with self.check("rtd-urdf2c refuses past the second bound and writes nothing"):
            o, wrote = self.urdf("1e-5", "--q-frac", "16")
            self.assertEqual(o.returncode, 1, o.stderr)
            self.assertFalse(wrote, o.stderr)
            for what in ("joint 'wrist'", "refusal bound", "QFRAC above 16"):
                self.assertIn(what, o.stderr)

    def test_no_check_unless_asked(self):
        with self.check("rtd-urdf2c without --q-frac does not check"):
            o, wrote = self.urdf("1e-5")
            self.assertEqual(o.returncode, 0, o.stderr)
            self.assertTrue(wrote, o.stderr)
            self.assertEqual(o.stderr, "")
        with self.check("rtd-urdf2c --q-frac 0 skips the check"):
            o, wrote = self.urdf("1e-5", "--q-frac", "0")
            self.assertEqual(o.returncode, 0, o.stderr)
            self.assertTrue(wrote, o.stderr)

    def test_other_fractions(self):
        with self.check("rtd-urdf2c --q-frac 20 checks Q12.20 (warns only)"):
            o, wrote = self.urdf("1e-5", "--q-frac", "20")
            self.assertEqual(o.returncode, 0, o.stderr)
            self.assertTrue(wrote, o.stderr)
            self.assertIn("Q12.20", o.stderr)
        with self.check("rtd-urdf2c rejects a bad --q-frac"):
            o, wrote = self.urdf("1e-2", "--q-frac", "40")
            self.assertEqual(o.returncode, 2, o.stderr)
            self.assertFalse(wrote, o.stderr)
            self.assertIn("--q-frac 40", o.stderr)


def main(argv):
    if len(argv) != 1:
        print("usage: run_tests.py RESULTS_FILE", file=sys.stderr)
        return 2
    result = checks.run([CompiledTablesTest, CommandLineTest, UrdfFileTest, Urdf2cTest], "quantcheck: ", argv[0],
                        ok_detail=False)
    print(f"quantcheck: {result.passed} passed, {result.failed} failed")
    return 1 if result.failed or not result.passed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
