"""check-core-symbols - no heap in the core, checked on its objects (make check-heap).

Lists the symbols that the archive's objects need from outside the archive (nm -u) and fails
if any is not in ALLOWED, naming the object; malloc, calloc, realloc and free are called out.
Sanitizer runtime hooks (__asan_*, __ubsan_*) are ignored: they come from SAN=1 builds.
"""
import argparse
import subprocess
import sys

from rtdtools.cli import Parser




def parse_nm(text):
    """nm -A's lines, "lib.a:member.o:        U sqrt" or "lib.a:member.o:0000 T rtd_rnea": the
    symbols each member needs ({symbol: {member, ...}}) and the set of those defined (text, data,
    bss, read-only, common, weak)."""
    needed, defined = {}, set()
    for line in text.splitlines():
        head, _, rest = line.rpartition(":")
        member = head.split(":")[-1]
        parts = rest.split()
        if len(parts) == 2 and parts[0] == "U":
            needed.setdefault(parts[1], set()).add(member)
        elif len(parts) == 3 and parts[1] in "TtDdBbRrCcWwVv":
            defined.add(parts[2])
    return needed, defined


def main(argv=None):
    ap = Parser(prog="check-core-symbols", formatter_class=argparse.RawDescriptionHelpFormatter, description=__doc__,
                epilog="exit status: 0 only allowed symbols needed; 1 another one (each named with its object);\n"
                       "2 a command-line error.")
    ap.add_argument("lib", metavar="LIB[+LIB...]",
                    help="the archive (or object) to check; several joined by + are checked as one (a table's kernels "
                         "with the core they need: a symbol one of them defines is not needed from outside)")
    ap.add_argument("allowed", nargs="*", metavar="ALLOWED", help="a symbol the objects may need from outside (sqrt, memcpy, ...)")
    args = ap.parse_args(argv)
    lib, allowed = args.lib, set(args.allowed)
    defined = set()
    needed = {}
    out = "".join(subprocess.run(["nm", "-A", f], check=True, capture_output=True, text=True).stdout for f in lib.split("+"))
    needed, defined = parse_nm(out)
    bad = {}
    for sym, members in needed.items():
        if sym in defined or sym in allowed or sym.startswith(("__asan", "__ubsan", "__sanitizer")):
            continue
        bad[sym] = members
    heap = sorted(s for s in bad if s in ("malloc", "calloc", "realloc", "free"))
    if bad:
        for sym in sorted(bad):
            print(f"check-heap: {lib}: {', '.join(sorted(bad[sym]))} references '{sym}'"
                  + (" (heap allocation is not allowed in the core)" if sym in heap else " (not in the allowed list)"))
        sys.exit(1)
    print(f"check-heap: core needs only {', '.join(sorted(s for s in needed if s not in defined)) or 'nothing'} from outside: no heap")
