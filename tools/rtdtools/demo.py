"""rtd-demo - the main job: rtd-ctl drives rtd-sim's arm over two CAN buses, then a summary (make demo).

FILE (default configs/ur5-vcan.conf, a UR5; configs/panda-two-buses.conf is a Panda read from its
URDF) names the robot, its buses vcan0 and vcan1, its home pose and its waypoints; the simulator
starts the arm at the home pose (each joint's `home` key; --q0 overrides).

Runs the controller and the simulator as separate processes on vcan0 and vcan1: directly in a
network namespace where the kernel has vcan, otherwise inside a guest kernel of tools/vcan-run (user-mode Linux, else QEMU)
(this machine's kernel has no CAN); where neither can be had, over the LCM joint transport
(tools/lcm-demo, in lockstep) in a private network namespace. It says which transport it used. The controller moves the arm from its home pose through
the configuration's waypoints, ending on the last one. Afterwards it prints a summary (transport, tracking
error, loop timing, bus load, faults seen), leaves in DIR/can (default build/demo/can) the
candump -L log of both buses, the simulator's frame log and state trace, the controller's
recording and report, a plot demo.png of q against q_des and of the torques, and summary.txt;
and exits 0 only when the run met its targets: every joint reached RUN, the trajectory was
accepted and ran to its end, no fault latched, the tracking error (q - q_des in RUN, from the
trajectory's start) within the targets, RMS at most 1 mrad and largest at most 5 mrad, and
candump's log holds every frame the simulator received and sent. The LCM run writes DIR/lcm.
Each run empties its own folder first, and DIR/LATEST names the run that wrote last.
"""
import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import time
from types import SimpleNamespace

from rtdtools.cli import Parser

# Targets: the issue's, at 1 kHz. On a kernel with vcan both programs run on the wall clock; in
# a guest without acceleration (it wakes a sleeping thread up to tens of ms late) they run in
# lockstep (rtd-sim --lockstep, rtd-ctl --lockstep: one virtual clock kept over a local clock
# channel, no wall-clock deadline), so the run is the same 1 kHz loop, only not in real time.
TARGETS = {"rms": 1e-3, "max": 5e-3}
STATES = ["INIT", "RUN", "SOFT_STOP", "DISABLED"]


def read_rows(path):
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            rows.append([float(x) for x in line.split()])
    return rows


def ctl_report(path):
    text = open(path).read() if os.path.exists(path) else ""
    rep = {"text": text}
    for name in ("wake-up latency", "compute (step)", "receive-to-send", "period jitter"):
        m = re.search(re.escape(name) + r"\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)", text)
        if m:
            rep[name] = [float(x) for x in m.groups()]
    m = re.search(r"overruns (\d+)", text)
    rep["overruns"] = int(m.group(1)) if m else None
    m = re.search(r"supervisor: (\w+), faults latched (0x[0-9a-f]+) \(first: ([\w_+]+)\)", text)
    if m:
        rep["state"], rep["faults"], rep["first_fault"] = m.group(1), int(m.group(2), 16), m.group(3)
    rep["bus_load"] = re.findall(r"bus (\S+)\s+(\d+) joints, worst case (\d+) bit/period, ([\d.]+) %", text)
    m = re.search(r"scheduling ([^\n]+)", text)
    rep["sched"] = m.group(1).strip() if m else "?"
    return rep


def fresh_dir(path):
    """An empty folder for this run: nothing of an earlier run may look current."""
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)


def mark_latest(a, transport, verdict):
    with open(os.path.join(a.out, "LATEST"), "w") as f:
        f.write(f"{transport} {time.strftime('%Y-%m-%d %H:%M:%S')} {verdict} {os.path.join(a.out, transport)}\n")


def lcm_demo(a, why):
    """The same controller and simulated drives over the LCM joint transport (tools/lcm-demo)."""
    out = os.path.join(a.out, "lcm")
    fresh_dir(out)
    print(f"rtd-demo: {why} transport LCM (tools/lcm-demo, a private network namespace, lockstep (virtual clock))")
    run = subprocess.run(["tools/lcm-demo", "--config", a.config, "--duration", str(a.duration), "--rt", "--out", out])
    verdict = "targets met" if run.returncode == 0 else "targets NOT met"
    print(f"rtd-demo: transport LCM, tools/lcm-demo exit {run.returncode} "
          f"({'no fault latched' if run.returncode == 0 else 'a fault latched or the run failed'}); files in {out}")
    print(f"rtd-demo: {verdict}")
    mark_latest(a, "lcm", verdict)
    return 0 if run.returncode == 0 else 1


def run_streamed(cmd, log_path):
    """Run cmd, its output shown as it comes (a first run installs and downloads for minutes)
    and kept in log_path; returns (exit status, output)."""
    text = []
    with open(log_path, "w") as log:
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        for line in p.stdout:
            log.write(line)
            text.append(line)
            # the guest's console is long: show the harness's own lines and the demo's
            if not line.startswith("  guest: [") and "guest:   " not in line:
                print("  | " + line.rstrip(), flush=True)
        rc = p.wait()
    return rc, "".join(text)




EPILOG = """\
exit status: 0 the run met its targets; 1 it did not, it did not complete (the message says
which), or --config names no file; 2 a command-line error."""


def parse_args():
    ap = Parser(prog="rtd-demo", formatter_class=argparse.RawDescriptionHelpFormatter, description=__doc__,
                epilog=EPILOG)
    ap.add_argument("--config", default="configs/ur5-vcan.conf", metavar="FILE",
                    help="the controller's configuration: robot, buses, home pose, waypoints (default %(default)s)")
    ap.add_argument("--duration", type=float, default=9.0, metavar="S", help="seconds of control (default %(default)g)")
    ap.add_argument("--rate", type=int, default=0, metavar="HZ",
                    help="control rate (default: the configuration's rate_hz, else 1000 Hz)")
    ap.add_argument("--out", default="build/demo", metavar="DIR", help="where the run's files go (default %(default)s)")
    ap.add_argument("--python", default="", metavar="VENV_PYTHON", help="a Python with matplotlib, for the plot")
    ap.add_argument("--q0", default="-", metavar="Q1,Q2,...",
                    help="start the arm here (rad, comma-separated; default: the configuration's home pose)")
    ap.add_argument("--transport", choices=["auto", "can", "lcm"], default="auto",
                    help="can: vcan (directly or in the VM); lcm: the LCM joint transport; auto: can where possible "
                         "(default)")
    return ap.parse_args()


def remove_old_layout(out):
    """The layout before DIR/can and DIR/lcm: its files must not look like this run's."""
    for f in ("record.txt", "trace.txt", "frames.log", "candump.log", "ctl.txt", "ctl.status", "demo.png",
              "vcan-run.txt", "sim.txt", "candump.err"):
        try:
            os.remove(os.path.join(out, f))
        except FileNotFoundError:
            pass


def config_rate(a):
    """The configuration's rate unless --rate (a file may need a lower rate for its buses' load)."""
    m = re.search(r"^\s*rate_hz\s*=\s*(\d+)", open(a.config).read(), re.M)
    return a.rate or (int(m.group(1)) if m else 1000)


def print_can_transport(mode, rate, duration, clock):
    print(f"rtd-demo: transport SocketCAN on vcan0 + vcan1, "
          f"{'in a network namespace on this kernel' if mode == 'direct' else 'inside a guest kernel (this one has no CAN): user-mode Linux, else QEMU'}, "
          f"{rate} Hz, {duration:g} s, {'real time' if clock == 'realtime' else 'lockstep (virtual clock)'}")


def trajectory_start(rec, n):
    """The desired pose where RUN begins (None: never in RUN) and the first row whose desired pose
    leaves it (len(rec): none does)."""
    k_run = next((k for k, r in enumerate(rec) if int(r[1]) == 1), None)
    if k_run is None:
        return None, len(rec)
    home_des = rec[k_run][2 + n:2 + 2 * n]
    start = next((k for k in range(k_run, len(rec)) if any(abs(rec[k][2 + n + j] - home_des[j]) > 1e-9 for j in range(n))),
                 len(rec))
    return home_des, start


def tracking(rec):
    """Tracking and travel, measured from where RUN begins (the arm at rest at home, after the ramp-in),
    and only from the trajectory's start on."""
    n = (len(rec[0]) - 2) // 3
    runs = [r for r in rec if int(r[1]) == 1]
    home_des, start = trajectory_start(rec, n)
    run_rows = [r for r in rec[start:] if int(r[1]) == 1]
    errs = [r[2 + j] - r[2 + n + j] for r in run_rows for j in range(n)]
    return SimpleNamespace(
        n=n, runs=runs, run_rows=run_rows,
        rms=math.sqrt(sum(e * e for e in errs) / len(errs)) if errs else float("inf"),
        worst=max((abs(e) for e in errs), default=float("inf")),
        per_joint=[max((abs(r[2 + j] - r[2 + n + j]) for r in run_rows), default=0.0) for j in range(n)],
        travel=max((abs(r[2 + n + j] - home_des[j]) for r in run_rows for j in range(n)), default=0.0))


def trajectory_outcome(text, tr):
    """(trajectories accepted, whether it ran to its end: it was accepted, it moved, and the desired
    state reached the last waypoint (rtd-ctl's plan names it) while still in RUN)."""
    m = re.search(r"trajectories accepted (\d+), rejected (\d+)", text)
    accepted = int(m.group(1)) if m else 0
    m = re.search(r"trajectory: \d+ waypoints after the ramp-in, the last:([^\n]*)", text)
    last_wp = [float(x) for x in m.group(1).split()] if m else None
    n, run_rows = tr.n, tr.run_rows
    at_end = bool(accepted == 1 and run_rows and tr.travel > 1e-3 and last_wp and len(last_wp) == n and
                  max(abs(run_rows[-1][2 + n + j] - last_wp[j]) for j in range(n)) < 1e-3)
    return accepted, at_end


def exit_statuses(out):
    """rtd-ctl's and rtd-sim's exit statuses (99: none recorded)."""
    status = int(open(os.path.join(out, "ctl.status")).read().strip() or 99)
    sim_status = int(open(os.path.join(out, "sim.status")).read().strip() or 99) if os.path.exists(
        os.path.join(out, "sim.status")) else 99
    return status, sim_status


def bus_counts(out):
    """candump's lines (without the probes), its probe lines, the simulator's frame log, and the frames
    the simulator counted in and out."""
    dump_path = os.path.join(out, "candump.log")
    dump = open(dump_path).read().split("\n") if os.path.exists(dump_path) else []
    probes = [d for d in dump if " 7FF#" in d]  # inside.sh's, sent before the run to see candump listening
    dump = [d for d in dump if d.strip() and " 7FF#" not in d]
    frames = [line for line in open(os.path.join(out, "frames.log")) if not line.startswith("#") and " fault " not in line]
    sim_text = open(os.path.join(out, "sim.txt")).read() if os.path.exists(os.path.join(out, "sim.txt")) else ""
    m = re.search(r"(\d+) frames in, (\d+) out", sim_text)
    sim_in, sim_out = (int(m.group(1)), int(m.group(2))) if m else (None, None)
    dump_ok = sim_in is not None and len(dump) == sim_in + sim_out and len(frames) == sim_in
    return SimpleNamespace(dump=dump, probes=probes, frames=frames, sim_in=sim_in, sim_out=sim_out, dump_ok=dump_ok)


def measure(out):
    """Everything the report and the verdict need, from the run's files in out."""
    rec = read_rows(os.path.join(out, "record.txt"))
    r = tracking(rec)
    r.rec = rec
    r.rep = ctl_report(os.path.join(out, "ctl.txt"))
    r.accepted, r.at_end = trajectory_outcome(r.rep["text"], r)
    r.status, r.sim_status = exit_statuses(out)
    r.states_seen = sorted({STATES[int(row[1])] for row in rec}, key=STATES.index)
    r.bus = bus_counts(out)
    return r


def timing_lines(rep, clock):
    lines = [f"  loop timing ({rep['sched']}; us: min p50 p99 p99.9 max)"
             + (":" if clock == "realtime" else "; lockstep: wake-up latency and jitter are of the virtual clock, "
                "compute and receive-to-send are real:")]
    for name in ("wake-up latency", "compute (step)", "receive-to-send", "period jitter"):
        if name in rep:
            lines.append(f"    {name:18s} " + " ".join(f"{v:9.1f}" for v in rep[name]))
    lines.append(f"    overruns {rep['overruns']}")
    return lines


def report_lines(r, rate, clock):
    """The summary's lines: run, tracking, loop timing, bus load, faults, bus."""
    rep, bus = r.rep, r.bus
    lines = [f"  run: {len(r.rec)} periods recorded, {len(r.runs)} in RUN ({len(r.run_rows)} on the trajectory); states seen "
             f"{', '.join(r.states_seen)}; trajectories accepted {r.accepted}; travel {r.travel:.2f} rad from home, "
             f"{'ran to its end' if r.at_end else 'did NOT run to its end'}"]
    if r.run_rows:
        lines.append(f"  tracking (q - q_des in RUN, from the trajectory's start): RMS {1e3 * r.rms:.3f} mrad, "
                     f"largest {1e3 * r.worst:.3f} mrad; "
                     f"per joint largest " + " ".join(f"{1e3 * e:.2f}" for e in r.per_joint) + " mrad")
    else:
        lines.append("  tracking: not measured (no period in RUN on the trajectory)")
    lines += timing_lines(rep, clock)
    for name, joints, bits, pct in rep["bus_load"]:
        lines.append(f"  bus load {name}: {joints} joints, worst case {bits} bit per period at {rate} Hz = {pct} % of 1 Mbit/s "
                     f"({float(pct) * 1000 / rate:.1f} % at 1 kHz)")
    lines.append(f"  faults: supervisor ended {rep.get('state', '?')}, first latched: {rep.get('first_fault', '?')} "
                 f"(the shutdown's own stop/disable requests are expected); rtd-ctl exit {r.status}, rtd-sim exit {r.sim_status}")
    lines.append(f"  bus: the simulator received {bus.sim_in} frames (frame log: {len(bus.frames)}) and sent {bus.sim_out}; "
                 f"candump.log holds {len(bus.dump)} lines{'' if bus.dump_ok else ' -- NOT every frame'} "
                 f"(and {len(bus.probes)} probe frames from before the run)")
    return lines


def draw_plot(a, out, rate):
    """demo.png with --python's matplotlib; its path, or None when there is no plot."""
    plot = os.path.join(out, "demo.png")
    if not (a.python and os.path.exists(a.python)):
        return None
    p = subprocess.run([a.python, "tools/demo/plot.py", os.path.join(out, "record.txt"), plot, str(rate)],
                       capture_output=True, text=True)
    if p.returncode != 0:
        print(p.stderr)
        return None
    return plot


def targets_met(r):
    t = TARGETS
    return (r.status == 0 and r.sim_status == 0 and "RUN" in r.states_seen and r.at_end and r.rms <= t["rms"]
            and r.worst <= t["max"] and r.bus.dump_ok)


def finish(a, out, r, lines):
    """The verdict: printed, written with the report to summary.txt and to DIR/LATEST; the exit status."""
    t = TARGETS
    ok = targets_met(r)
    verdict = "targets met" if ok else "targets NOT met"
    final = (f"rtd-demo: {verdict} (RMS <= {1e3 * t['rms']:g} mrad, largest <= {1e3 * t['max']:g} mrad, no fault latched, "
             f"trajectory accepted and complete, candump log holds every frame)")
    print(final)
    with open(os.path.join(out, "summary.txt"), "w") as f:
        f.write("\n".join(lines + [final]) + "\n")
    mark_latest(a, "can", verdict)
    return 0 if ok else 1


def can_demo(a):
    """The run over vcan, directly or in a guest kernel; falls back to LCM where neither can be had."""
    probe = subprocess.run(["sh", "-c", "unshare -n ip link add dev vcan0 type vcan"], capture_output=True)
    mode = "direct" if probe.returncode == 0 else "guest"
    out = os.path.join(a.out, "can")
    fresh_dir(out)
    rate = config_rate(a)
    clock = "realtime" if mode == "direct" else "lockstep"
    print_can_transport(mode, rate, a.duration, clock)
    # a guest: tools/vcan-run's own choice (RTD_VCAN_MODE, else user-mode Linux where it can be had, else QEMU)
    flag = ["--direct"] if mode == "direct" else []
    rc, text = run_streamed(["tools/vcan-run"] + flag + ["--exec", "tools/demo/inside.sh", a.config, out,
                             str(rate), str(a.duration), a.q0, clock], os.path.join(out, "vcan-run.txt"))
    guest_ran = "RTD-VCAN-EXIT" in text or "guest status" in text
    if rc != 0 and mode == "guest" and not guest_ran:
        # neither vcan nor the VM (no QEMU or kernel package to be had): the same controller and
        # simulated drives over the LCM joint transport, in a private network namespace
        if a.transport == "can":
            sys.exit("rtd-demo: --transport can, but neither vcan nor a guest kernel can be had here")
        return lcm_demo(a, "no vcan and no VM here:")
    if rc != 0 or not os.path.exists(os.path.join(out, "record.txt")):
        print(text[-3000:])
        mark_latest(a, "can", "did not complete")
        sys.exit(f"rtd-demo: the run did not complete (vcan-run exit {rc}); see {out}/vcan-run.txt")
    r = measure(out)
    lines = report_lines(r, rate, clock)
    for line in lines:
        print(line)
    plot = draw_plot(a, out, rate)
    print(f"  files: {out}/candump.log, frames.log, trace.txt, record.txt, ctl.txt, summary.txt"
          + (f", {plot}" if plot else " (no plot: no matplotlib)"))
    return finish(a, out, r, lines)


def main():
    a = parse_args()
    if not os.path.exists(a.config):
        sys.exit(f"rtd-demo: --config {a.config}: no such file")
    os.makedirs(a.out, exist_ok=True)
    remove_old_layout(a.out)
    if a.transport == "lcm":
        return lcm_demo(a, "asked for")
    return can_demo(a)
