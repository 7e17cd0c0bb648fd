"""report - the figures of `make mcu` (a report, no thresholds), for targets built by make mcu-images.

For each target (build/mcu/TARGET/, CHIP-SCALAR):
  size         text, data and bss of the core objects and of the model tables in the target's
               librtd.a (arm-none-eabi-size), and the library functions the core calls (libgcc
               helpers for soft float and 64-bit arithmetic, libm, memset)
  stack        worst-case bytes per public algorithm from gcc's call graph (tools/check-callgraph
               --stack on the .ci files; library helpers count 0), and the bytes really used,
               measured by painting the stack in measure.elf (helpers included)
  instructions per call of each algorithm on each model, counted exactly in QEMU: the image is
               run with -singlestep -d exec,nochain (one translation block per instruction, no
               chaining, so QEMU logs every executed instruction), and the lines between the two
               rtd_mcu_mark() calls around the algorithm are counted; the harness's own cost (the
               same marks around a call that does nothing) is subtracted. QEMU is not cycle-
               accurate: these are instructions, not cycles (an M0 multiply or a taken branch
               costs more cycles than an add; flash wait states are not modelled).
Needs arm-none-eabi-gcc's binutils and qemu-system-arm (make mcu installs them).
"""
import argparse
import re
import subprocess
import sys

from rtdtools.cli import Parser
from rtdtools.core_symbols import parse_nm

ALGOS = ["rnea", "gravity", "crba", "fd", "fk"]
QEMU = ["qemu-system-arm", "-nographic", "-monitor", "none", "-serial", "none",
        "-semihosting-config", "enable=on,target=native"]
TRACE = re.compile(rb"^Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/")


def sh(args):
    return subprocess.run(args, check=True, capture_output=True, text=True).stdout


def sizes(t):
    out = sh(["arm-none-eabi-size", f"build/mcu/{t}/librtd.a"])
    core, tables = [0, 0, 0], [0, 0, 0]
    per_obj = {}
    for line in out.splitlines()[1:]:
        f = line.split()
        obj = f[5]
        dst = tables if obj in model_objs(t) else core
        for k in range(3):
            dst[k] += int(f[k])
        if obj not in model_objs(t):
            per_obj[obj] = int(f[0])
    _per_obj[t] = per_obj
    need, defined = parse_nm(sh(["arm-none-eabi-nm", "-A", f"build/mcu/{t}/librtd.a"]))
    calls = sorted(s for s, objs in need.items() if s not in defined and objs - {"mit.o"})
    mit_only = sorted(s for s, objs in need.items() if s not in defined and objs == {"mit.o"})
    return core, tables, calls, mit_only


_models = {}
_per_obj = {}


def model_objs(t):
    if t not in _models:
        import glob
        import os
        objs = {os.path.basename(p) for p in glob.glob(f"build/mcu/{t}/obj/src/models/*.o")}
        objs |= {os.path.basename(p) for p in glob.glob(f"build/mcu/{t}/obj/build/models/*/*.o")}
        _models[t] = objs
    return _models[t]


def static_stack(t):
    import glob
    cis = sorted(glob.glob(f"build/mcu/{t}/obj/src/core/*.ci"))
    out = sh([sys.executable, "tools/check-callgraph", "--stack"] + cis)
    worst = {}
    for line in out.splitlines():
        f = line.split()
        if f and f[0].startswith("rtd_") and len(f) > 1 and f[1].isdigit():
            worst[f[0]] = int(f[1])
    return worst


def measure(t, machine, timeout):
    mark = None
    for line in sh(["arm-none-eabi-nm", f"build/mcu/{t}/measure.elf"]).splitlines():
        f = line.split()
        if len(f) == 3 and f[2] == "rtd_mcu_mark":
            mark = int(f[0], 16) & ~1
    p = subprocess.Popen(["timeout", str(timeout)] + QEMU[:1] + ["-M", machine] + QEMU[1:] +
                         ["-singlestep", "-d", "exec,nochain", "-D", "/dev/stdout",
                          "-kernel", f"build/mcu/{t}/measure.elf"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    marks, n = [], 0
    for line in p.stdout:
        m = TRACE.match(line)
        if not m:
            continue
        if int(m.group(1), 16) == mark:
            marks.append(n)
        n += 1
    err = p.stderr.read().decode()
    rc = p.wait()
    if rc != 0:
        sys.exit(f"report: {t}: measure.elf exit {rc}: {err}")
    calls = [ln.split() for ln in err.splitlines() if ln.startswith("call ")]
    if len(marks) != 2 * len(calls):
        sys.exit(f"report: {t}: {len(marks)} marks for {len(calls)} calls")
    res = {}
    for k, c in enumerate(calls):
        res[(c[1], c[2])] = (marks[2 * k + 1] - marks[2 * k], int(c[4]))
    counts, stack = {}, {}
    for (model, algo), (cnt, st) in res.items():
        if algo == "none":
            continue
        base_n, base_s = res[(model, "none")]
        counts[(model, algo)] = cnt - base_n
        stack[(model, algo)] = st - base_s
    models = list(dict.fromkeys(c[1] for c in calls))
    return models, counts, stack, n




def main(argv):
    ap = Parser(prog="tools/mcu/report", formatter_class=argparse.RawDescriptionHelpFormatter, description=__doc__,
                epilog="exit status: 0 the report printed; 1 a tool or an image failed (named); 2 a command-line\n"
                       "error.")
    ap.add_argument("--timeout", type=int, default=300, metavar="S",
                    help="seconds each measurement image may run under QEMU (default %(default)s)")
    ap.add_argument("targets", nargs="+", metavar="TARGET:MACHINE",
                    help="a target of build/mcu (CHIP-SCALAR: m4f-f32, m4f-q16, m0-q16, m0-f32) and the QEMU machine "
                         "that runs it (mps2-an386, microbit)")
    a = ap.parse_args(argv)
    timeout = a.timeout
    targets = [t.split(":") for t in a.targets]
    print("mcu: arm-none-eabi-gcc 12; M4F = -O2 -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard on QEMU mps2-an386,")
    print("     M0 = -Os -mcpu=cortex-m0 (soft float) on QEMU microbit (nRF51, Cortex-M0)")
    print("\nsize of the core (src/core objects) and of the model tables (bytes; the whole archive, before --gc-sections)")
    print(f"  {'target':8s} {'core text':>9s} {'data':>5s} {'bss':>5s}   {'tables text':>11s} {'data':>5s}   library calls")
    notes = []
    for t, _ in targets:
        core, tables, libs, mit_only = sizes(t)
        print(f"  {t:8s} {core[0]:9d} {core[1]:5d} {core[2]:5d}   {tables[0]:11d} {tables[1]:5d}   {' '.join(libs)}")
        if mit_only:
            notes.append(f"  {t}: src/core/mit.c (MIT frame codec, double arithmetic) adds {' '.join(mit_only)}")
    print("  (core = every src/core object, the MIT frame codec included; library calls of the dynamics core)")
    objs = sorted({o for t, _ in targets for o in _per_obj[t]})
    print("  text per core object:")
    print(f"    {'object':14s}" + "".join(f"{t:>9s}" for t, _ in targets))
    for o in objs:
        print(f"    {o:14s}" + "".join(f"{_per_obj[t].get(o, 0):9d}" for t, _ in targets))
    print("\n".join(notes))
    print("\nC library and libm objects linked into each golden test image (from its link map):")
    for t, _ in targets:
        with open(f"build/mcu/{t}/golden.map") as f:
            objs = sorted(set(re.findall(r"/(lib(?:c_nano|m)\.a)\(lib_a-([\w-]+)\.o\)", f.read())))
        print(f"  {t:8s} " + " ".join(f"{o}" for _, o in objs))
    results = {}
    for t, machine in targets:
        results[t] = measure(t, machine, timeout)
    models = results[targets[0][0]][0]
    print("\ninstructions per call (exact count under QEMU, harness cost subtracted; instructions, not cycles)")
    for model in models:
        print(f"  {model}")
        print(f"    {'algorithm':10s}" + "".join(f"{t:>11s}" for t, _ in targets))
        for a in ALGOS:
            print(f"    {a:10s}" + "".join(f"{results[t][1][(model, a)]:11d}" for t, _ in targets))
    print("\nstack bytes per call: static worst case from gcc's call graph (library helpers count 0) / measured by")
    print("stack painting in measure.elf (helpers included; the largest over the models)")
    print(f"    {'algorithm':10s}" + "".join(f"{t:>15s}" for t, _ in targets))
    statics = {t: static_stack(t) for t, _ in targets}
    for a in ALGOS:
        fn = "rtd_" + a
        row = ""
        for t, _ in targets:
            meas = max(results[t][2][(m, a)] for m in results[t][0])
            row += f"{statics[t].get(fn, 0):>8d} / {meas:<4d}"
        print(f"    {a:10s}" + row)
    row = "".join(f"{statics[t].get('rtd_model_check', 0):>8d} / -   " for t, _ in targets)
    print(f"    {'model_check':10s}" + row)
    return 0
