"""check-float - floating point the core must not use on a chip (a step of make mcu-test).

For each TARGET=LIB, TARGET being CHIP-SCALAR (m4f-f32, m4f-q16, m0-q16, m0-f32) and LIB its
cross-built core archive:
  q16 builds: no floating point at all. No soft-float or conversion helper (__aeabi_d*, __aeabi_f*,
              __aeabi_*2d, __aeabi_*2f), no libm call, and on the M4F no FPU instruction. This is
              what makes RTD_C / RTD_K constants provably folded at compile time.
  f32 builds: no double. No double helper or double libm call, and on the M4F no .f64 instruction
              (the FPU has single precision only; saving d8-d15 around a call is not double use).
Objects named with --exempt are checked and reported but do not fail the check (a known problem
of that module, named in the output). Needs arm-none-eabi-nm and arm-none-eabi-objdump.
"""
import argparse
import re
import subprocess
import sys

from rtdtools.cli import Parser

FLOAT_HELPER = re.compile(r"^__aeabi_(f|d)[a-z0-9]+$|^__aeabi_[a-z]+2(f|d)$|^__aeabi_(d|f)2[a-z]+$")
DOUBLE_HELPER = re.compile(r"^__aeabi_d[a-z0-9]+$|^__aeabi_[a-z]+2d$|^__aeabi_d2[a-z]+$")
LIBM_F = {"sinf", "cosf", "sqrtf", "sincosf", "tanf", "atan2f", "expf", "logf", "powf", "fabsf"}
LIBM_D = {"sin", "cos", "sqrt", "sincos", "tan", "atan2", "exp", "log", "pow", "fabs"}
VFP = re.compile(r"\s(v[a-z]{2,6})(\.[a-z0-9.]+)?\s")
VFP_D = re.compile(r"\sv[a-z]{2,6}(\.[a-z0-9]+)?\.f64\s")


def members_needed(lib):
    out = subprocess.run(["arm-none-eabi-nm", "-A", "-u", lib], check=True, capture_output=True, text=True).stdout
    need = {}
    for line in out.splitlines():
        head, _, sym = line.rpartition(" ")
        obj = head.split(":")[1] if ":" in head else head
        need.setdefault(obj, set()).add(sym.strip())
    return need


def vfp_lines(lib, double_only):
    out = subprocess.run(["arm-none-eabi-objdump", "-d", lib], check=True, capture_output=True, text=True).stdout
    found, obj = {}, "?"
    for line in out.splitlines():
        m = re.match(r"^(\S+\.o):\s+file format", line)
        if m:
            obj = m.group(1)
            continue
        if not re.match(r"^\s+[0-9a-f]+:\t", line):
            continue
        text = line.split("\t", 2)[-1] if line.count("\t") >= 2 else line
        if (VFP_D if double_only else VFP).search(" " + text + " "):
            found.setdefault(obj, []).append(text.strip())
    return found




def main(argv):
    ap = Parser(prog="tools/mcu/check-float", formatter_class=argparse.RawDescriptionHelpFormatter,
                description=__doc__, epilog="exit status: 0 no violation (but exempt ones); 1 a violation, named; 2 a\n"
                                            "command-line error.")
    ap.add_argument("--exempt", default="", metavar="OBJ,...",
                    help="objects (e.g. mit.o) checked and reported, but not failing the check")
    ap.add_argument("specs", nargs="+", metavar="TARGET=LIB", help="a target and its core archive")
    a = ap.parse_args(argv)
    exempt = set(a.exempt.split(",")) if a.exempt else set()
    bad = False
    for spec in a.specs:
        target, lib = spec.split("=", 1)
        chip, scalar = target.split("-")
        problems = {}
        for obj, syms in members_needed(lib).items():
            for s in sorted(syms):
                if scalar == "q16" and (FLOAT_HELPER.match(s) or s in LIBM_F or s in LIBM_D):
                    problems.setdefault(obj, []).append(f"calls {s}")
                elif scalar == "f32" and (DOUBLE_HELPER.match(s) or s in LIBM_D):
                    problems.setdefault(obj, []).append(f"calls {s}")
        if chip == "m4f":
            for obj, lines in vfp_lines(lib, scalar == "f32").items():
                problems.setdefault(obj, []).append(f"{len(lines)} {'double-precision ' if scalar == 'f32' else ''}"
                                                    f"FPU instructions, e.g. '{lines[0]}'")
        what = "no floating point" if scalar == "q16" else "no double"
        hard = {o: p for o, p in problems.items() if o not in exempt}
        for obj, p in sorted(problems.items()):
            tag = "exempt" if obj in exempt else "FAIL"
            print(f"check-float: {target}: {obj}: {tag}: {'; '.join(p[:4])}{' ...' if len(p) > 4 else ''}")
        if hard:
            bad = True
        else:
            others = f" (except exempt {', '.join(sorted(o for o in problems))})" if problems else ""
            print(f"check-float: {target}: {what} in the core objects{others}")
    return 1 if bad else 0
