"""checks - the runner of the test programs written as unittest cases whose checks are counted one
by one (tests/urdf/run_tests.py, tests/quantcheck/run_tests.py).

A check is a subTest opened by CheckCase.check(NAME): its assertions decide it, and as it ends it
prints one line, "ok    PREFIX NAME: detail" or "FAIL  PREFIX NAME: why", and counts once,
passed or failed, in the "PASSED FAILED" file that tools/test-summary adds up. Checks do not nest;
CheckCase.group(NAME) gathers the checks of one subject (a corpus file, a robot).

    class ArmTest(checks.CheckCase):
        def test_info(self):
            with self.check("arm info: six joints") as c:
                out = run(["rtd-dyn", "info"])
                c.detail = out.stdout  # what the ok line shows (the runner may leave it out)
                self.assertEqual(len(out.stdout.splitlines()), 6, out.stderr)

    result = checks.run([ArmTest], "arm ", "build/test-results/arm")

A failed assertion fails its check (the line gives the assertion's message); any other exception
does too, its traceback shown under the line, and the run goes on. An exception outside every
check (in a test's own code between checks, in a group, in setUpClass) counts as one failed check
named after the test or group. A test that ends without having run a check fails: nothing was
checked (a loop over files that found none). A test with nothing to check in this build calls
self.skipTest(why): a line "skip  ...", counted neither way.
"""
import contextlib
import os
import sys
import traceback
import unittest

__unittest = True  # unittest leaves this module's frames out of the tracebacks it shows


class Check:
    """One check: its name, the detail its ok line shows (set it while the check runs), and
    whether it passed (set when it ends)."""

    def __init__(self, name, detail=""):
        self.name, self.detail, self.passed = name, detail, False

    def __repr__(self):
        return repr(self.name)


class CheckCase(unittest.TestCase):
    @contextlib.contextmanager
    def check(self, name, detail=""):
        """A check named NAME: `with self.check(NAME) as c:`; c.passed tells afterwards whether
        it passed (the exception that failed it does not leave the with statement)."""
        c = Check(name, detail)
        with self.subTest(check=c):
            yield c
            c.passed = True

    @contextlib.contextmanager
    def group(self, name):
        """The checks of one subject: an exception between them fails as NAME, and the test goes
        on with the next subject."""
        with self.subTest(group=name):
            yield


def _why(err):
    """A failed assertion: its message; another exception: itself, then its traceback indented."""
    exc_type, exc, tb = err
    if issubclass(exc_type, AssertionError):
        return str(exc)
    # leave out the frames of unittest, contextlib and this module that ran the test
    while tb is not None and (tb.tb_frame.f_globals.get("__unittest")
                              or tb.tb_frame.f_code.co_filename == contextlib.__file__):
        tb = tb.tb_next
    lines = "".join(traceback.format_exception(exc_type, exc, tb)).rstrip("\n").split("\n")
    return f"{exc_type.__name__}: {exc}\n" + "\n".join("    " + line for line in lines)


class CheckResult(unittest.TestResult):
    """Prints a line per check as it ends and counts them: passed, failed."""

    def __init__(self, prefix, ok_detail=True, stream=None):
        super().__init__()
        self.prefix, self.ok_detail, self.stream = prefix, ok_detail, stream or sys.stdout
        self.passed = self.failed = 0
        self._checked = set()  # the tests that ran a check

    def _print(self, text):
        print(text, file=self.stream, flush=True)

    def _ok(self, name, detail):
        self.passed += 1
        self._print(f"ok    {self.prefix}{name}{': ' + detail if detail and self.ok_detail else ''}")

    def _fail(self, name, why):
        self.failed += 1
        self._print(f"FAIL  {self.prefix}{name}: {why}")

    @staticmethod
    def _name(test):
        return test.id().removeprefix("__main__.").replace("(__main__.", "(")

    def addSubTest(self, test, subtest, err):
        super().addSubTest(test, subtest, err)
        c = subtest.params.get("check")
        if isinstance(c, Check):
            self._checked.add(test.id())
            if err is None:
                self._ok(c.name, c.detail)
            else:
                self._fail(c.name, _why(err))
        elif err is not None:  # a group (or another subTest) that failed outside its checks
            self._fail(str(subtest.params.get("group", self._name(subtest))), _why(err))

    def addSuccess(self, test):
        super().addSuccess(test)
        if test.id() not in self._checked:
            self.failures.append((test, "no check ran"))
            self._fail(self._name(test), "no check ran (nothing was checked)")

    def addError(self, test, err):
        super().addError(test, err)
        self._fail(self._name(test), _why(err))

    def addFailure(self, test, err):
        super().addFailure(test, err)
        self._fail(self._name(test), _why(err))

    def addSkip(self, test, reason):
        super().addSkip(test, reason)
        self._print(f"skip  {self.prefix}{self._name(test)}: {reason}")

    def addUnexpectedSuccess(self, test):
        super().addUnexpectedSuccess(test)
        self._fail(self._name(test), "passed, expected to fail")

    def addExpectedFailure(self, test, err):
        super().addExpectedFailure(test, err)
        self._ok(self._name(test), "failed, as expected")


def suite(classes):
    """The tests of CLASSES, classes in the order given and each one's tests in the order of its
    source (unittest's loader sorts them by name)."""
    loader = unittest.TestLoader()
    tests = []
    for cls in classes:
        names = loader.getTestCaseNames(cls)
        tests += [cls(n) for n in sorted(names, key=lambda n: getattr(cls, n).__code__.co_firstlineno)]
    return unittest.TestSuite(tests)


def run(classes, prefix, results=None, ok_detail=True, stream=None):
    """Runs the tests of CLASSES (a list of CheckCase classes, or a TestSuite), a line per check
    on STREAM (stdout) starting "ok    PREFIX" or "FAIL  PREFIX" (ok lines without their detail
    unless OK_DETAIL); writes "PASSED FAILED" into the file RESULTS. Returns the CheckResult:
    .passed, .failed."""
    tests = classes if isinstance(classes, unittest.TestSuite) else suite(classes)
    result = CheckResult(prefix, ok_detail, stream)
    result.startTestRun()
    try:
        tests.run(result)
    finally:
        result.stopTestRun()
    if results:
        os.makedirs(os.path.dirname(results) or ".", exist_ok=True)
        with open(results, "w") as f:
            f.write(f"{result.passed} {result.failed}\n")
    return result
