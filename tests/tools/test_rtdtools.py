"""Unit tests of the Python tools' package (tools/rtdtools/): what each module computes, without
the programs, buses or virtual environments it drives. make test-tools runs them (unittest)."""
import contextlib
import io
import os
import re
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))

from rtdtools import accuracy_report, callgraph, checks, cli, compare, core_symbols, dbc, demo, plot, summary  # noqa: E402

MIT_H = os.path.join(ROOT, "include", "rtd", "mit.h")
SUPERVISOR_H = os.path.join(ROOT, "include", "rtd", "supervisor.h")


def run_main(main, argv):
    """main(argv)'s exit status (returned or raised) and what it printed on stdout and stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(argv)
        except SystemExit as e:
            status = e.code
    return status, out.getvalue(), err.getvalue()


class ParserTest(unittest.TestCase):
    def parser(self):
        p = cli.Parser(prog="tool")
        p.add_argument("--rate", type=float)
        p.add_argument("file")
        return p

    def test_an_unknown_option_is_one_line_naming_it_exit_2(self):
        status, out, err = run_main(self.parser().parse_args, ["--fast"])
        self.assertEqual(status, 2)
        self.assertEqual(out, "")
        self.assertEqual(err, "tool: unknown option '--fast' (see tool --help)\n")

    def test_a_missing_argument_is_one_line_too(self):
        status, _, err = run_main(self.parser().parse_args, ["--rate", "5"])
        self.assertEqual(status, 2)
        self.assertEqual(err.count("\n"), 1)
        self.assertIn("file", err)

    def test_a_negative_number_is_a_value_not_an_option(self):
        self.assertEqual(self.parser().parse_args(["--rate", "-5", "x"]).rate, -5.0)


class DbcTest(unittest.TestCase):
    def setUp(self):
        self.proto = dbc.load_protocol(MIT_H)

    def test_the_drive_models_are_mit_h_s_list(self):
        with open(MIT_H, encoding="utf-8") as f:
            text = f.read()
        listed = re.findall(r"X\((AK[0-9A-Z_]+),", text)
        self.assertTrue(listed)
        self.assertEqual(sorted(listed), sorted(self.proto["models"]))
        generated = dbc.make_dbc(self.proto, [dbc.parse_joint(f"{k + 1}:{m}") for k, m in enumerate(listed)])
        for k, m in enumerate(listed):
            self.assertIn(f"BO_ {k + 1} ", generated, f"the command frame of joint {k + 1} ({m})")

    def test_a_bad_joint_is_refused_with_its_text(self):
        for spec in ("0:AK80_9", "1", "1:AK80_9:0:7", "0x800:AK80_9", "1:AK80_9:0:8:9"):
            with self.assertRaises(ValueError) as c:
                dbc.parse_joint(spec)
            self.assertIn(spec, str(c.exception))

    def test_a_joint_s_defaults(self):
        self.assertEqual(dbc.parse_joint("0x10:AK80_9"), {"can_id": 16, "model": "AK80_9", "reply_id": 0, "reply_len": 8})


class PlotTest(unittest.TestCase):
    def test_fault_names_are_the_supervisor_s_list(self):
        names = plot.fault_names(SUPERVISOR_H)
        with open(SUPERVISOR_H, encoding="utf-8") as f:
            text = f.read()
        listed = re.findall(r'X\((RTD_FAULT_[A-Z_]+), "([a-z_]+)"\)', text)
        self.assertEqual(sorted(names.values()), sorted(n for _, n in listed))
        self.assertIn("stop_request", names.values())
        self.assertEqual(len(names), len(listed))
        for bit in names:
            self.assertEqual(bin(bit).count("1"), 1, f"0x{bit:x} is one bit")

    def test_a_header_without_the_list_is_an_error(self):
        with tempfile.NamedTemporaryFile("w", suffix=".h", delete=False) as f:
            f.write("#define RTD_FAULT_X 0x1u\n")
        try:
            with self.assertRaises(SystemExit) as c:
                plot.fault_names(f.name)
            self.assertIn("no RTD_FAULT_LIST", str(c.exception))
        finally:
            os.unlink(f.name)


class SummaryTest(unittest.TestCase):
    def counts(self, files):
        d = tempfile.mkdtemp()
        for name, text in files.items():
            with open(os.path.join(d, name), "w") as f:
                f.write(text)
        return run_main(summary.main, [d])

    def test_counts_are_added_and_logs_skipped(self):
        status, out, _ = self.counts({"a": "3 0\n", "b": "2 0\n", "b.log": "not counts"})
        self.assertEqual(status, 0)
        self.assertEqual(out, "tests: 5 passed, 0 failed\n")

    def test_a_failure_fails(self):
        status, out, _ = self.counts({"a": "3 0\n", "b": "2 1\n"})
        self.assertEqual(status, 1)
        self.assertEqual(out, "tests: 5 passed, 1 failed\n")

    def test_nothing_passed_fails(self):
        status, out, _ = self.counts({})
        self.assertEqual(status, 1)
        self.assertEqual(out, "tests: 0 passed, 0 failed\n")


class ChecksTest(unittest.TestCase):
    """checks.run: a line and a count per check, whatever the check does."""

    def run_checks(self, *classes):
        out = io.StringIO()
        with tempfile.TemporaryDirectory() as d:
            results = os.path.join(d, "sub", "counts")
            result = checks.run(list(classes), "demo ", results, stream=out)
            with open(results) as f:
                counts = f.read()
        self.assertEqual(counts, f"{result.passed} {result.failed}\n")
        return result, out.getvalue()

    def test_each_check_counts_once_passed_or_failed(self):
        class Case(checks.CheckCase):
            def test_three(self):
                with self.check("passes", "its detail"):
                    pass
                with self.check("fails") as c:
                    c.detail = "not shown"
                    self.assertEqual(1, 2, "why")
                with self.check("raises") as c:
                    {}["key"]
                self.assertFalse(c.passed)
        result, out = self.run_checks(Case)
        self.assertEqual((result.passed, result.failed), (1, 2))
        lines = out.splitlines()
        self.assertEqual(lines[0], "ok    demo passes: its detail")
        self.assertEqual(lines[1], "FAIL  demo fails: 1 != 2 : why")
        self.assertEqual(lines[2], "FAIL  demo raises: KeyError: 'key'")
        self.assertIn("Traceback", out)
        self.assertIn('    {}["key"]', out)  # the line that raised, in the traceback shown

    def test_ok_lines_without_detail(self):
        class Case(checks.CheckCase):
            def test_one(self):
                with self.check("passes", "its detail"):
                    pass
        out = io.StringIO()
        result = checks.run([Case], "demo: ", None, ok_detail=False, stream=out)
        self.assertEqual((result.passed, result.failed, out.getvalue()), (1, 0, "ok    demo: passes\n"))

    def test_a_test_without_a_check_fails(self):
        class Case(checks.CheckCase):
            def test_a_loop_over_nothing(self):
                for name in []:
                    with self.check(name):
                        pass
        result, out = self.run_checks(Case)
        self.assertEqual((result.passed, result.failed), (0, 1))
        self.assertRegex(out, r"^FAIL  demo \S*test_a_loop_over_nothing: no check ran")

    def test_an_error_outside_the_checks_is_one_failure_and_the_run_goes_on(self):
        class Case(checks.CheckCase):
            def test_groups(self):
                for name in ("a", "b"):
                    with self.group(name):
                        with self.check(f"{name} checked"):
                            pass
                        if name == "a":
                            raise RuntimeError("after a's checks")

            def test_after(self):
                raise OSError("before any check")

        class Broken(checks.CheckCase):
            @classmethod
            def setUpClass(cls):
                raise OSError("no fixture")

            def test_never_run(self):
                with self.check("never"):
                    pass
        result, out = self.run_checks(Case, Broken)
        self.assertEqual((result.passed, result.failed), (2, 3))
        self.assertIn("FAIL  demo a: RuntimeError: after a's checks\n", out)
        self.assertIn("ok    demo b checked\n", out)
        self.assertRegex(out, r"FAIL  demo \S*test_after: OSError: before any check")
        self.assertRegex(out, r"FAIL  demo setUpClass \(\S*Broken\): OSError: no fixture")
        self.assertNotIn("never", out)

    def test_a_skip_counts_neither_way(self):
        class Case(checks.CheckCase):
            def test_skipped(self):
                self.skipTest("not in this build")
        result, out = self.run_checks(Case)
        self.assertEqual((result.passed, result.failed), (0, 0))
        self.assertRegex(out, r"^skip  demo \S*test_skipped: not in this build")

    def test_tests_run_in_the_order_written(self):
        order = []

        class Case(checks.CheckCase):
            def test_zulu(self):
                order.append("zulu")

            def test_alpha(self):
                order.append("alpha")
        self.run_checks(Case)
        self.assertEqual(order, ["zulu", "alpha"])


class CallgraphTest(unittest.TestCase):
    def test_a_cycle_is_found_and_named(self):
        cycle = callgraph.find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()})
        self.assertEqual(cycle[0], cycle[-1])
        self.assertEqual(set(cycle), {"a", "b", "c"})

    def test_no_cycle_in_a_tree(self):
        self.assertIsNone(callgraph.find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}))

    def test_a_function_calling_itself_is_a_cycle(self):
        self.assertEqual(callgraph.find_cycle({"f": {"f"}}), ["f", "f"])


class NmTest(unittest.TestCase):
    def test_needed_and_defined_symbols_by_member(self):
        text = ("librtd.a:dynamics.o:                 U sqrt\n"
                "librtd.a:dynamics.o:0000000000000000 T rtd_rnea\n"
                "librtd.a:model.o:                 U rtd_rnea\n"
                "librtd.a:model.o:0000000000000010 W weak_one\n"
                "librtd.a:model.o:                 U sqrt\n")
        needed, defined = core_symbols.parse_nm(text)
        self.assertEqual(needed, {"sqrt": {"dynamics.o", "model.o"}, "rtd_rnea": {"model.o"}})
        self.assertEqual(defined, {"rtd_rnea", "weak_one"})


class SmallFunctionsTest(unittest.TestCase):
    def test_rms_and_percentiles(self):
        self.assertAlmostEqual(accuracy_report.rms([3.0, 4.0]), (12.5) ** 0.5)
        self.assertEqual(accuracy_report.rms([]), 0.0)
        vals = sorted(float(k) for k in range(1, 101))
        self.assertEqual(accuracy_report.pct(vals, 0.99), 99.0)
        self.assertEqual(accuracy_report.pct(vals, 1.0), 100.0)
        self.assertEqual(accuracy_report.pct([], 0.5), 0.0)

    def test_compare_s_locks_and_numbers(self):
        self.assertEqual(compare.lock_items("a=0.5, b"), [("a", 0.5), ("b", 0.0)])
        self.assertEqual(compare.lock_items(None), [])
        self.assertTrue(compare.fnum("unknown") != compare.fnum("unknown"))  # nan
        self.assertEqual(compare.fnum("1.5"), 1.5)

    def test_demo_reads_a_record(self):
        with tempfile.NamedTemporaryFile("w", delete=False) as f:
            f.write("# header\n0.0 1 0.1 0.2\n\n0.001 1 0.1 0.25\n")
        try:
            self.assertEqual(demo.read_rows(f.name), [[0.0, 1.0, 0.1, 0.2], [0.001, 1.0, 0.1, 0.25]])
        finally:
            os.unlink(f.name)



def main(argv):
    """make test-tools: run every test, write "PASSED FAILED" into argv[0] (tools/test-summary)."""
    result = unittest.TextTestRunner(verbosity=2, stream=sys.stdout).run(
        unittest.defaultTestLoader.loadTestsFromModule(sys.modules[__name__]))
    bad = len(result.failures) + len(result.errors)
    if argv:
        with open(argv[0], "w") as f:
            f.write(f"{result.testsRun - bad} {bad}\n")
    return 0 if result.wasSuccessful() and result.testsRun else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
