"""rtd-plot - PNG plots of an rtdyn run from an LCM log (lcm-logger's file; make lcm-plot LOG=...).

Writes into DIR (default: LOG's name without extension, plus '-plots'):
  tracking.png  q and q_des of every joint against the period index (rtd.controller_status_t)
  torques.png   the torque sent (t_ff) and the measured torque of every joint
  timing.png    histogram of the intervals between the controller's joint commands (the
                loop period as it went out, when the run used the LCM joint transport) or
                between status messages, and the loop's own p50 / p99 / max over time
  events.png    supervisor state, latched faults, and the counters (missing periods, rejected
                commands, monitor drops) against the period index
and prints one summary line per channel. The log is read here (28-byte big-endian event
header: sync 0xEDA1DA01, event number, timestamp in us, channel length, data length; then
channel and data); messages are decoded with the Python types lcm-gen writes into
build/lcm/python (`make lcm-plot` builds them and the matplotlib venv). Events of other
types are counted and skipped; a truncated last event is reported, not fatal.
"""
import argparse
import os
import re
import struct
import sys

from rtdtools import ROOT, TOOLS
from rtdtools.cli import Parser

SYNC = 0xEDA1DA01
HEADER = struct.Struct(">IqqII")
STATE_NAMES = ["INIT", "RUN", "SOFT_STOP", "DISABLED"]
SUPERVISOR_H = os.path.join(ROOT, "include", "rtd", "supervisor.h")


def fault_names(header=SUPERVISOR_H):
    """{bit: short name} from the supervisor's one list of faults (RTD_FAULT_LIST in rtd/supervisor.h),
    so that the names here are the controller's (rtd_sup_fault_name)."""
    try:
        with open(header, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        sys.exit(f"rtd-plot: the fault names come from {header}: {e.strerror}")
    bits = {m.group(1): int(m.group(2), 16) for m in re.finditer(r"#define (RTD_FAULT_[A-Z_]+)\s+0x([0-9a-fA-F]+)u", text)}
    names = {}
    for m in re.finditer(r'X\((RTD_FAULT_[A-Z_]+), "([a-z_]+)"\)', text):
        if m.group(1) not in bits:
            sys.exit(f"rtd-plot: {header}: RTD_FAULT_LIST names {m.group(1)}, which has no #define")
        names[bits[m.group(1)]] = m.group(2)
    if not names:
        sys.exit(f"rtd-plot: {header}: no RTD_FAULT_LIST entries")
    return names


FAULT_NAMES = fault_names()


def read_events(path):
    """Yield (timestamp_us, channel, data); stops with a message at a broken or short event."""
    with open(path, "rb") as f:
        blob = f.read()
    pos = 0
    n = 0
    while pos + HEADER.size <= len(blob):
        sync, _num, t_us, ch_len, data_len = HEADER.unpack_from(blob, pos)
        if sync != SYNC:
            sys.stderr.write(f"rtd-plot: {path}: byte {pos}: no event sync word (0x{sync:08x}); stopping\n")
            return
        start = pos + HEADER.size
        end = start + ch_len + data_len
        if ch_len > 255 or end > len(blob):
            sys.stderr.write(f"rtd-plot: {path}: event {n} at byte {pos} is truncated; stopping\n")
            return
        yield t_us, blob[start:start + ch_len].decode("utf-8", "replace"), blob[start + ch_len:end]
        pos = end
        n += 1
    if pos != len(blob):
        sys.stderr.write(f"rtd-plot: {path}: {len(blob) - pos} bytes after the last whole event ignored\n")




EPILOG = """\
Needs the types (build/lcm/python) and, for the plots, matplotlib: `make lcm-plot LOG=...` builds
both and runs it with build/venv-lcm/bin/python.
exit status: 0 the summary (and the plots) written, also for a log whose last event is truncated;
1 no types, no such file, no events or (without --summary) no status messages to plot; 2 a
command-line error."""


def joint_panels(plt, t, n, series, status, title, path):
    """One panel per joint, each of `series` (label, value of message m for joint j, line style)
    against the period, written to path."""
    fig, axes = plt.subplots(n, 1, sharex=True, figsize=(9, 1.8 * n + 1), squeeze=False)
    for j in range(n):
        ax = axes[j][0]
        for label, value, style in series:
            ax.plot(t, [value(m, j) for _, m in status], label=label, **style)
        ax.set_ylabel(f"joint {j}")
        ax.grid(True, alpha=0.3)
    axes[0][0].legend(loc="upper right")
    axes[-1][0].set_xlabel("period")
    fig.suptitle(title)
    fig.savefig(path, dpi=80)
    plt.close(fig)


def parse_args():
    ap = Parser(prog="rtd-plot", formatter_class=argparse.RawDescriptionHelpFormatter, description=__doc__,
                epilog=EPILOG)
    ap.add_argument("log", metavar="LOG", help="the LCM log (lcm-logger -f)")
    ap.add_argument("-o", "--out", metavar="DIR", help="output folder (default: LOG without its extension, plus '-plots')")
    ap.add_argument("--types", metavar="DIR", help="folder with lcm-gen's Python types (default: build/lcm/python)")
    ap.add_argument("--summary", action="store_true", help="print the summary only, no plots")
    return ap.parse_args()


def load_decoders(types_dir):
    """{fingerprint: class} of lcm-gen's Python types in types_dir (default build/lcm/python)."""
    here = TOOLS
    types = types_dir or os.path.join(here, "..", "build", "lcm", "python")
    if not os.path.isdir(os.path.join(types, "rtd")):
        sys.exit(f"rtd-plot: no generated Python types in {types} (run: make lcm-plot LOG=..., or lcm-gen -p)")
    sys.path.insert(0, types)
    import rtd  # noqa: E402  (generated)

    decoders = {}
    for name in ("controller_status_t", "joint_state_t", "joint_command_t", "trajectory_t", "setpoint_t",
                 "mode_command_t"):
        cls = getattr(rtd, name)
        decoders[cls._get_packed_fingerprint()] = cls
    return decoders


def decode_log(path, decoders):
    """Decode the log: per channel [type name, decoded, not decoded], the status and the command messages
    (each as (timestamp_us, message))."""
    per_channel = {}
    status, commands = [], []
    for t_us, ch, data in read_events(path):
        cls = decoders.get(data[:8])
        entry = per_channel.setdefault(ch, [None, 0, 0])
        if cls is None:
            entry[2] += 1
            continue
        try:
            msg = cls.decode(data)
        except Exception:  # a malformed message in the log: count it
            entry[2] += 1
            continue
        entry[0] = cls.__name__
        entry[1] += 1
        if cls.__name__ == "controller_status_t":
            status.append((t_us, msg))
        elif cls.__name__ == "joint_command_t":
            commands.append((t_us, msg))
    return per_channel, status, commands


def state_name(s):
    return STATE_NAMES[s] if 0 <= s < 4 else s


def first_faults(status):
    """{fault name: the period it was first seen latched}."""
    first = {}
    for _, m in status:
        for bit, nm in FAULT_NAMES.items():
            if m.faults & bit and nm not in first:
                first[nm] = m.period
    return first


def print_summary(per_channel, status):
    """One line per channel, then the faults, states and counters of the status messages."""
    for ch, (tname, ok, bad) in sorted(per_channel.items()):
        print(f"{ch}: {tname or '?'}: {ok} decoded, {bad} not decoded")
    if not status:
        return
    last = status[-1][1]
    faults = [nm for bit, nm in FAULT_NAMES.items() if last.faults & bit]
    first = first_faults(status)
    print("faults first seen: " + (", ".join(f"{nm} at period {k}" for nm, k in sorted(first.items(), key=lambda x: x[1]))
                                   or "none"))
    seen = sorted({m.state for _, m in status})
    print("states seen: " + ",".join(str(state_name(s)) for s in seen))
    print(f"status: {len(status)} messages, periods {status[0][1].period}..{last.period}, final state "
          f"{state_name(last.state)}, faults {faults or 'none'}, "
          f"monitor dropped {last.mon_dropped}, commands rejected {last.cmd_rejected}")


def loop_intervals(status, commands):
    """The intervals in ms to histogram, and what they are: between the joint commands sent when the
    log has them, else between status messages per period."""
    if len(commands) > 2:
        iv = [(commands[i][1].utime - commands[i - 1][1].utime) * 1e-3 for i in range(1, len(commands))]
        return iv, "interval between joint commands sent"
    iv = []
    for i in range(1, len(status)):
        dk = status[i][1].period - status[i - 1][1].period
        if dk > 0:
            iv.append((status[i][1].utime - status[i - 1][1].utime) * 1e-3 / dk)
    return iv, "interval between status messages / periods between them"


def plot_timing(plt, t, status, commands, path):
    """timing.png: the histogram of the loop's intervals and its p50 / p99 / max over time."""
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 7))
    iv, what = loop_intervals(status, commands)
    if iv:
        ax1.hist(iv, bins=100, log=True)
    ax1.set_xlabel(f"{what}, ms")
    ax1.set_ylabel("count")
    ax1.grid(True, alpha=0.3)
    for field, style in (("p50", "-"), ("p99", "--"), ("max", ":")):
        ax2.plot(t, [getattr(m, f"compute_{field}_ns") * 1e-3 for _, m in status], style, label=f"compute {field}")
        ax2.plot(t, [getattr(m, f"latency_{field}_ns") * 1e-3 for _, m in status], style, label=f"wake-up {field}")
    ax2.set_xlabel("period")
    ax2.set_ylabel("us")
    ax2.legend(fontsize=7, ncol=2)
    ax2.grid(True, alpha=0.3)
    fig.suptitle("loop timing")
    fig.savefig(path, dpi=80)
    plt.close(fig)


def plot_events(plt, t, status, path):
    """events.png: the supervisor's state with each new fault named, and the counters."""
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(9, 6))
    ax1.step(t, [m.state for _, m in status], where="post")
    ax1.set_yticks(range(4))
    ax1.set_yticklabels(STATE_NAMES)
    prev = 0
    for ti, (_, m) in zip(t, status):
        new = m.faults & ~prev
        if new:
            names = ",".join(nm for bit, nm in FAULT_NAMES.items() if new & bit)
            ax1.annotate(names, (ti, m.state), textcoords="offset points", xytext=(3, 6), fontsize=7, color="red")
        prev = m.faults
    ax1.set_ylabel("supervisor")
    ax1.grid(True, alpha=0.3)
    for field in ("miss_periods", "hold_periods", "overruns", "cmd_rejected", "traj_rejected", "mon_dropped"):
        ax2.plot(t, [getattr(m, field) for _, m in status], label=field)
    ax2.set_xlabel("period")
    ax2.set_ylabel("count")
    ax2.legend(fontsize=7, ncol=3)
    ax2.grid(True, alpha=0.3)
    fig.suptitle("supervisor events and counters")
    fig.savefig(path, dpi=80)
    plt.close(fig)


def write_plots(out, status, commands):
    """The four PNG files into out."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(out, exist_ok=True)
    # x axis: the period index (the loop's own time: a lockstep run goes faster than real time)
    t = [m.period for _, m in status]
    n = max(m.n for _, m in status)

    joint_panels(plt, t, n, [("q_des", lambda m, j: m.q_des[j], {"linestyle": "--"}),
                             ("q", lambda m, j: m.q[j], {})], status, "tracking: q and q_des (rad or m)",
                 os.path.join(out, "tracking.png"))
    joint_panels(plt, t, n, [("sent (t_ff)", lambda m, j: m.tau_cmd[j], {}),
                             ("measured", lambda m, j: m.tau_meas[j], {"alpha": 0.7})], status, "torques, N m (N)",
                 os.path.join(out, "torques.png"))
    plot_timing(plt, t, status, commands, os.path.join(out, "timing.png"))
    plot_events(plt, t, status, os.path.join(out, "events.png"))
    print(f"plots: {out}/tracking.png torques.png timing.png events.png")


def main():
    a = parse_args()
    decoders = load_decoders(a.types)
    if not os.path.isfile(a.log):
        sys.exit(f"rtd-plot: {a.log}: no such file")
    per_channel, status, commands = decode_log(a.log, decoders)
    if not per_channel:
        sys.exit(f"rtd-plot: {a.log}: no events")
    print_summary(per_channel, status)
    if a.summary:
        return 0
    if not status:
        sys.exit("rtd-plot: no rtd.controller_status_t in the log: nothing to plot")
    write_plots(a.out or os.path.splitext(a.log)[0] + "-plots", status, commands)
    return 0
