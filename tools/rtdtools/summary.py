"""test-summary - add up the per-program counts that tools/run-tests and the other test steps
wrote (one file per program or step: "PASSED FAILED"; *.log files are skipped) and print the
closing line of make test, 'tests: N passed, N failed'."""
import argparse
import pathlib
import sys

from rtdtools.cli import Parser




def main(argv=None):
    ap = Parser(prog="test-summary", formatter_class=argparse.RawDescriptionHelpFormatter, description=__doc__,
                epilog="exit status: 0 something passed and nothing failed; 1 a failure, or nothing passed;\n"
                       "2 a command-line error.")
    ap.add_argument("dir", metavar="DIR", help="the folder of counts (build/test-results)")
    d = pathlib.Path(ap.parse_args(argv).dir)
    passed = failed = 0
    for f in sorted(d.glob("*")):
        if f.suffix == ".log" or not f.is_file():
            continue
        p, q = f.read_text().split()[:2]
        passed += int(p)
        failed += int(q)
    print(f"tests: {passed} passed, {failed} failed")
    sys.exit(1 if failed or not passed else 0)
