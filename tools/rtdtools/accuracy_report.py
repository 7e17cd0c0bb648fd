"""report - accuracy of the f32 and fixed-point builds against f64 (make accuracy), and the golden
vectors (make golden).

  report accuracy N SEED MODEL=F64BIN,SCALAR:BIN,... ...
      For each MODEL: N random states from the f64 evaluator (tools/accuracy/eval.c), the f64
      results, then every other scalar's results on the same states (its FD given the f64
      torques). Prints per joint the largest and the 99th-percentile torque error in N m and in
      LSBs of the MIT protocol's 12-bit torque field with the joint's tau_max as its +- range
      (LSB = 2 tau_max / 4095), and the largest errors of g, M, FD and the tool position.
      A report: it asserts nothing (tests/test_q16_golden.c and the MCU tests do).

  report golden N SEED OUT.c MODEL:SYMBOL:HEADER=F64BIN ...
      Write N states per model and their f64 results as C arrays (tests/support/golden.h), for
      the fixed-point unit test and the test images that run under QEMU.

F64BIN and BIN are the evaluators of one model in a scalar (build/VARIANT/accuracy/eval-MODEL,
tools/accuracy/eval.c); SCALAR names that scalar in the report (f32, q16, q12.20).
"""
import argparse
import math
import subprocess
import sys

from rtdtools.cli import Parser


def run(binary, args, stdin=None):
    p = subprocess.run([binary] + args, input=stdin, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"report: {binary} {' '.join(args)} failed ({p.returncode}): {p.stderr.strip()}")
    return p.stdout


def parse_run(text, n):
    lines = text.splitlines()
    head = lines[0].split()
    tau_max = [float(v) for v in head[head.index("tau_max") + 1:]]
    rows = []
    for ln in lines[1:]:
        v = [float(x) for x in ln.split()]
        k = 0
        r = {}
        for key, cnt in (("tau", n), ("g", n), ("M", n * n), ("qdd", n), ("tool", 3), ("sat", 1)):
            r[key] = v[k:k + cnt]
            k += cnt
        rows.append(r)
    return head, tau_max, rows


def states(f64bin, n_states, seed):
    text = run(f64bin, ["states", str(n_states), str(seed)])
    return [[float(x) for x in ln.split()] for ln in text.splitlines()]


def model_n(f64bin):
    return int(run(f64bin, ["run"], "").split()[4])


def rms(vals):
    """The root mean square: steadier than the maximum, an extreme of one seed's states."""
    return math.sqrt(sum(v * v for v in vals) / len(vals)) if vals else 0.0


def pct(sorted_vals, p):
    if not sorted_vals:
        return 0.0
    k = min(len(sorted_vals) - 1, int(math.ceil(p * len(sorted_vals))) - 1)
    return sorted_vals[max(k, 0)]


def accuracy(n_states, seed, specs):
    print(f"accuracy: {n_states} random states per model, seed {seed}; q uniform within the joint limits, "
          "qd within +-qd_max, qdd within +-10 rad/s^2 (m/s^2); rtd_rnea with friction; errors against f64.")
    print("MIT LSB: 12-bit torque field over +-tau_max of the joint (LSB = 2 tau_max / 4095).")
    for spec in specs:
        name, rest = spec.split("=", 1)
        parts = rest.split(",")
        f64bin = parts[0]
        others = [p.split(":", 1) for p in parts[1:]]
        n = model_n(f64bin)
        st = states(f64bin, n_states, seed)
        st_text = "".join(" ".join("%.17g" % x for x in s) + "\n" for s in st)
        _, tau_max, ref = parse_run(run(f64bin, ["run"], st_text), n)
        with_tau = "".join(" ".join("%.17g" % x for x in s + r["tau"]) + "\n" for s, r in zip(st, ref))
        print(f"\nmodel {name} ({n} joints)")
        print("  scalar  joint  tau_max   max |dtau| N m   p99 N m     RMS N m     max LSB  p99 LSB")
        summary = []
        for scalar, binary in others:
            _, _, got = parse_run(run(binary, ["run"], with_tau), n)
            worst_lsb = 0.0
            for i in range(n):
                e = sorted(abs(a["tau"][i] - b["tau"][i]) for a, b in zip(got, ref))
                # tau_max 0: unknown (rtd/model.h); 10 N m as tests/support/golden_check.c assumes
                lsb = 2 * (tau_max[i] if tau_max[i] > 0 else 10.0) / 4095
                worst_lsb = max(worst_lsb, e[-1] / lsb)
                print(f"  {scalar:6s}  {i:5d}  {tau_max[i]:7.1f}   {e[-1]:14.3e}   {pct(e, 0.99):9.3e}   "
                      f"{rms(e):9.3e}   {e[-1] / lsb:7.4f}  {pct(e, 0.99) / lsb:7.4f}")
            eg = [abs(x - y) for a, b in zip(got, ref) for x, y in zip(a["g"], b["g"])]
            eM = [abs(x - y) for a, b in zip(got, ref) for x, y in zip(a["M"], b["M"])]
            eq = sorted(max(abs(x - y) for x, y in zip(a["qdd"], s[2 * n:3 * n])) for a, s in zip(got, st))
            ep = max(abs(x - y) for a, b in zip(got, ref) for x, y in zip(a["tool"], b["tool"]))
            sat = sum(int(a["sat"][0] > 0) for a in got)
            summary.append(f"  {scalar:6s}  worst {worst_lsb:.4f} LSB; |dg| max {max(eg):.2e} RMS {rms(eg):.2e} N m, "
                           f"|dM| max {max(eM):.2e} RMS {rms(eM):.2e}, "
                           f"FD |dqdd| max {eq[-1]:.2e} p99 {pct(eq, 0.99):.2e}, tool |dp| {ep:.2e} m, "
                           f"states with a saturation: {sat}")
        print("\n".join(summary))


def c_array(name, rows):
    body = ",\n".join("    " + ", ".join("%.17g" % x for x in r) for r in rows)
    return f"static const double {name}[] = {{\n{body}\n}};\n"


def golden(n_states, seed, out, specs):
    parts = ["/* Generated by tools/accuracy/report golden: f64 results of the host build. Do not edit. */",
             '#include "golden.h"']
    headers, entries = [], []
    for spec in specs:
        desc, f64bin = spec.split("=", 1)
        name, sym, header = desc.split(":")[:3]
        headers.append(header)
        n = model_n(f64bin)
        st = states(f64bin, n_states, seed)
        st_text = "".join(" ".join("%.17g" % x for x in s) + "\n" for s in st)
        _, tau_max, ref = parse_run(run(f64bin, ["run"], st_text), n)
        parts.append(c_array(f"{name}_in", st))
        parts.append(c_array(f"{name}_tau", [r["tau"] for r in ref]))
        parts.append(c_array(f"{name}_g", [r["g"] for r in ref]))
        parts.append(c_array(f"{name}_M", [r["M"] for r in ref]))
        parts.append(c_array(f"{name}_tool", [r["tool"] for r in ref]))
        entries.append(f'    {{ "{name}", &{sym}, {n_states}, {name}_in, {name}_tau, {name}_g, {name}_M, {name}_tool }},')
        parts.append(f'_Static_assert({n} <= RTD_GOLDEN_MAX_N, "model {name} has {n} links: raise RTD_GOLDEN_MAX_N '
                     f'(tests/support/golden.h)");')
    inc = "".join(f'#include "{h}"\n' for h in dict.fromkeys(headers))
    parts.insert(2, inc)
    parts.append("const rtd_golden_t rtd_golden[] = {\n" + "\n".join(entries) + "\n};")
    parts.append(f"const int rtd_golden_count = {len(entries)};\n")
    with open(out + ".tmp", "w") as f:
        f.write("\n".join(parts))
    import os
    os.replace(out + ".tmp", out)




def main(argv):
    ap = Parser(prog="tools/accuracy/report", formatter_class=argparse.RawDescriptionHelpFormatter,
                description=__doc__, epilog="exit status: 0 the report printed or the file written; 1 an evaluator\n"
                                            "failed (its message is printed); 2 a command-line error.")
    sub = ap.add_subparsers(dest="command", required=True, metavar="accuracy|golden")
    acc = sub.add_parser("accuracy", help="print the errors of every other scalar against f64")
    acc.add_argument("n", type=int, metavar="N", help="random states per model")
    acc.add_argument("seed", type=int, metavar="SEED", help="their seed")
    acc.add_argument("specs", nargs="+", metavar="MODEL=F64BIN,SCALAR:BIN,...",
                     help="a model: its f64 evaluator, then each other scalar's")
    gold = sub.add_parser("golden", help="write the golden vectors as C")
    gold.add_argument("n", type=int, metavar="N", help="states per model")
    gold.add_argument("seed", type=int, metavar="SEED", help="their seed")
    gold.add_argument("out", metavar="OUT.c", help="the C file to write")
    gold.add_argument("specs", nargs="+", metavar="MODEL:SYMBOL:HEADER=F64BIN",
                      help="a model: its name, its table's symbol and header, its f64 evaluator")
    a = ap.parse_args(argv)
    if a.command == "accuracy":
        accuracy(a.n, a.seed, a.specs)
    else:
        golden(a.n, a.seed, a.out, a.specs)
    return 0
