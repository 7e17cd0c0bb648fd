"""check-callgraph - read gcc's call graphs (-fcallgraph-info=su, one .ci file per object): the
core's no-recursion check (make check-recursion) and its stack report (make stack, make mcu).
"""
import argparse
import re
import sys

from rtdtools.cli import Parser

NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
STACK = re.compile(r"\\n(\d+) bytes \(([a-z,]+)\)")


def load(files):
    frames, calls, where = {}, {}, {}
    for path in files:
        with open(path) as f:
            text = f.read()
        for title, label in NODE.findall(text):
            m = STACK.search(label)
            if m:
                frames[title] = (int(m.group(1)), m.group(2))
                where[title] = label.split("\\n")[1] if "\\n" in label else path
            calls.setdefault(title, set())
        for src, dst in EDGE.findall(text):
            calls.setdefault(src, set()).add(dst)
    return frames, calls, where


def find_cycle(calls):
    """Iterative DFS; returns one cycle as a list of names, or None."""
    colour = {}
    for root in calls:
        if root in colour:
            continue
        stack = [(root, iter(sorted(calls.get(root, ()))))]
        path = [root]
        colour[root] = 1
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                colour[node] = 2
                stack.pop()
                path.pop()
                continue
            c = colour.get(nxt, 0)
            if c == 1:
                return path[path.index(nxt):] + [nxt]
            if c == 0:
                colour[nxt] = 1
                path.append(nxt)
                stack.append((nxt, iter(sorted(calls.get(nxt, ())))))
    return None




EPILOG = """\
exit status: 0 no recursion and no unresolved indirect call (--no-recursion), or the report printed
(--stack); 1 a recursion or a call through a pointer, named; 2 a command-line error."""


def parse_args():
    ap = Parser(prog="check-callgraph", formatter_class=argparse.RawDescriptionHelpFormatter, description=__doc__,
                epilog=EPILOG)
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--no-recursion", nargs="+", metavar="FILE.ci",
                      help="fail if any function calls itself directly or through others, or calls through a pointer "
                           "(which a static graph cannot follow) other than a table's kernels (--kernels)")
    mode.add_argument("--stack", nargs="+", metavar="FILE.ci",
                      help="print each public function's worst-case stack in bytes: its own frame plus the deepest "
                           "chain of callees in the core (library leaves such as sqrt count as 0 and are named)")
    ap.add_argument("--kernels", nargs="*", default=[], metavar="FILE.ci",
                    help="call graphs of tables generated with kernels (rtd/kernels.h): an indirect call in rtd_NAME "
                         "(the entry points' dispatch to a table's kernels) is resolved to every *_kernels_NAME "
                         "function in them, whose own graphs are then checked and measured")
    return ap.parse_args()


def find_kernels(frames):
    """NAME -> the kernel functions an indirect call in rtd_NAME may reach."""
    kernels = {}
    for title in frames:
        m = re.search(r"_kernels_(\w+)$", title)
        if m:
            kernels.setdefault(m.group(1), set()).add(title)
    return kernels


def resolve_dispatch(calls, kernels, kernel_files):
    """Replace the entry points' indirect calls by the kernels they dispatch to (in place)."""
    for src, ds in calls.items():
        name = src[4:] if src.startswith("rtd_") else None
        if name in kernels and any("indirect" in d for d in ds):
            calls[src] = {d for d in ds if "indirect" not in d} | kernels[name]
        elif kernel_files and not kernels and src.startswith("rtd_") and any("indirect" in d for d in ds):
            # every table of this build is compiled alone (RTD_TABLE_ONLY): no table has kernels,
            # so the entry points' dispatch to them is never taken
            calls[src] = {d for d in ds if "indirect" not in d}


def check_no_recursion(frames, calls, kernels, kernel_files):
    """--no-recursion: name an indirect call or a cycle (1), or print the summary (0)."""
    indirect = sorted(s for s, ds in calls.items() for d in ds if "indirect" in d)
    if indirect:
        print("check-recursion: calls through pointers in: " + ", ".join(indirect))
        return 1
    cyc = find_cycle(calls)
    if cyc:
        print("check-recursion: recursion: " + " -> ".join(cyc))
        return 1
    n_k = sum(len(v) for v in kernels.values())
    print(f"check-recursion: {len(frames)} core functions, no recursion, no indirect calls"
          + (f" but the dispatch to {n_k} kernels of {len(kernel_files)} tables" if n_k else "")
          + (" (the tables of this build carry no kernels: their dispatch is never taken)" if kernel_files and not n_k else ""))
    return 0


def print_stack(frames, calls):
    """--stack: each public function's worst-case stack bytes."""
    worst = {}

    def depth(fn):  # the graph is acyclic (checked above), so plain memoised recursion is safe
        if fn in worst:
            return worst[fn]
        own = frames.get(fn, (0, ""))[0]
        below = max((depth(c) for c in calls.get(fn, ())), default=0)
        worst[fn] = own + below
        return worst[fn]

    public = sorted(f for f in frames if ":" not in f and "_kernels_" not in f)
    print("stack: worst-case bytes per public core function (own frame + deepest callee chain)")
    for fn in public:
        kind = frames[fn][1]
        leaves = sorted(c for c in calls.get(fn, ()) if c not in frames)
        print(f"  {fn:28s} {depth(fn):6d}   own {frames[fn][0]:4d} ({kind})"
              + (f"   library: {' '.join(leaves)}" if leaves else ""))
    return 0


def main():
    a = parse_args()
    files = a.no_recursion or a.stack
    kernel_files = a.kernels
    frames, calls, where = load(files + kernel_files)
    kernels = find_kernels(frames)
    resolve_dispatch(calls, kernels, kernel_files)
    if a.no_recursion:
        return check_no_recursion(frames, calls, kernels, kernel_files)
    return print_stack(frames, calls)
