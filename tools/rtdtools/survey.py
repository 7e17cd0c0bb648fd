"""rtd-survey - every robot file of a folder, through rtd-compare: loaded or refused, and how
far from Pinocchio (make compare-all).

Runs tools/rtd-compare on each *.urdf below FOLDER (sorted by path) with rtdyn's defaults (no
lock, default tip) and writes one Markdown table: the file, the moving joints, whether rtdyn
loads it (or its refusal, first line), the warnings it printed, and the largest relative error
against Pinocchio per algorithm. A report, not a test: the exit status is 0 unless a file made
rtd-compare fail to run at all. Run it with a Python that has Pinocchio (build/venv-pin).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

from rtdtools import TOOLS
from rtdtools.cli import Parser

HERE = TOOLS  # rtd-compare is a command of tools/
ALGOS = ("rnea", "gravity", "crba", "aba", "fk")


def fmt(e):
    return "-" if e is None else f"{e:.1e}"




EPILOG = """\
exit status: 0 every file was loaded or refused and reported; 1 rtd-compare failed to run on a file
(its row says so); 2 a command-line error or no .urdf below FOLDER."""


def main(argv):
    ap = Parser(prog="rtd-survey", formatter_class=argparse.RawDescriptionHelpFormatter, description=__doc__,
                epilog=EPILOG)
    ap.add_argument("folder", metavar="FOLDER", help="searched recursively for *.urdf")
    ap.add_argument("--states", type=int, default=50, metavar="N",
                    help="random states per algorithm and file (default %(default)s)")
    ap.add_argument("--out", metavar="FILE.md", help="also write the table here (it always goes to standard output)")
    ap.add_argument("--dyn", metavar="PATH", help="the rtd-dyn that rtd-compare runs (default: rtd-compare's, build/f64/rtd-dyn)")
    a = ap.parse_args(argv)
    files = sorted(os.path.join(d, f) for d, _, fs in os.walk(a.folder) for f in fs if f.endswith(".urdf"))
    if not files:
        print(f"rtd-survey: no .urdf below {a.folder}", file=sys.stderr)
        return 2
    rows, broken = [], 0
    worst = {k: 0.0 for k in ALGOS}
    loaded = 0
    with tempfile.TemporaryDirectory() as tmp:
        for path in files:
            rel = os.path.relpath(path, a.folder)
            js = os.path.join(tmp, "r.json")
            if os.path.exists(js):
                os.remove(js)
            cmd = [sys.executable, os.path.join(HERE, "rtd-compare"), "--states", str(a.states), "--json", js, path]
            if a.dyn:
                cmd[2:2] = ["--dyn", a.dyn]
            out = subprocess.run(cmd, capture_output=True, text=True)
            if not os.path.exists(js):
                broken += 1
                rows.append(f"| {rel} | | rtd-compare failed: {out.stderr.strip()[:200]} | | | | | | | |")
                continue
            with open(js) as f:
                r = json.load(f)
            if r.get("refused"):
                lines = [l for l in r["refused"].splitlines() if "warning:" not in l] or r["refused"].splitlines()
                first = lines[0].replace("|", "\\|")
                first = first.replace(path, os.path.basename(path))
                rows.append(f"| {rel} | | refused: {first} | | | | | | | |")
                continue
            if r.get("failed"):
                rows.append(f"| {rel} | {r.get('n', '')} | loaded; comparison failed: {r['failed'][:200]} | | | | | | | |")
                continue
            loaded += 1
            errs = r["errors"]
            for k in ALGOS:
                if errs.get(k) is not None:
                    worst[k] = max(worst[k], errs[k])
            nw = len(r.get("warnings", []))
            rows.append(f"| {rel} | {r['n']} | loaded | {nw} | " + " | ".join(fmt(errs.get(k)) for k in ALGOS)
                        + f" | {fmt(r.get('cond'))} |")
    head = ["| file | n | rtdyn | warnings | " + " | ".join(ALGOS) + " | cond(M) |", "|---|---|---|---|" + "---|" * (len(ALGOS) + 1)]
    tail = [f"", f"{loaded} of {len(files)} files loaded; largest error over them: "
            + ", ".join(f"{k} {worst[k]:.1e}" for k in ALGOS) + f" ({a.states} random states each)."]
    text = "\n".join(head + rows + tail) + "\n"
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)
    sys.stdout.write(text)
    return 1 if broken else 0
