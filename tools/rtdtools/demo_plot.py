"""plot.py - q against q_des and the commanded torques of every joint, from rtd-ctl's --record
file (time, state, q x n, q_des x n, tau x n): the plot of make demo (tools/rtd-demo runs it with
a Python that has matplotlib, build/venv-lcm/bin/python)."""
import argparse
import sys

from rtdtools.cli import Parser




def main(argv=None):
    ap = Parser(prog="tools/demo/plot.py", formatter_class=argparse.RawDescriptionHelpFormatter, description=__doc__,
                epilog="exit status: 0 the plot written; 1 an unreadable record; 2 a command-line error, or no\n"
                       "matplotlib.")
    ap.add_argument("record", metavar="RECORD", help="rtd-ctl --record's file")
    ap.add_argument("png", metavar="PNG", help="the image to write")
    ap.add_argument("rate", metavar="RATE_HZ", help="the loop's rate in Hz (for the time axis' label)")
    args = ap.parse_args(argv)
    try:
        import matplotlib
    except ImportError as e:
        print(f"{ap.prog}: needs matplotlib ({e}): run it with build/venv-lcm/bin/python "
              "(make build/venv-lcm/.ok makes that venv)", file=sys.stderr)
        sys.exit(2)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402

    rows = [[float(x) for x in line.split()] for line in open(args.record) if line.strip() and not line.startswith("#")]
    n = (len(rows[0]) - 2) // 3
    t = [r[0] for r in rows]
    fig, ax = plt.subplots(3, 1, figsize=(11, 10), sharex=True)
    for j in range(n):
        line, = ax[0].plot(t, [r[2 + j] for r in rows], label=f"q{j + 1}")
        ax[0].plot(t, [r[2 + n + j] for r in rows], "--", color=line.get_color(), linewidth=0.8)
        ax[1].plot(t, [1e3 * (r[2 + j] - r[2 + n + j]) if int(r[1]) == 1 else float("nan") for r in rows], label=f"joint {j + 1}")
        ax[2].plot(t, [r[2 + 2 * n + j] for r in rows], label=f"tau{j + 1}")
    ax[0].set_ylabel("q (solid), q_des (dashed) [rad]")
    ax[1].set_ylabel("q - q_des in RUN [mrad]")
    ax[2].set_ylabel("commanded torque [N m]")
    ax[2].set_xlabel(f"time [s] (loop at {args.rate} Hz)")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize=7, ncol=6)
    states = [int(r[1]) for r in rows]
    for k in range(1, len(states)):
        if states[k] != states[k - 1]:
            for a in ax:
                a.axvline(t[k], color="k", alpha=0.3)
            ax[0].text(t[k], ax[0].get_ylim()[1], ["INIT", "RUN", "SOFT_STOP", "DISABLED"][states[k]], fontsize=7)
    fig.suptitle("rtdyn demo: rtd-ctl drives rtd-sim's UR5 over two CAN buses")
    fig.tight_layout()
    fig.savefig(args.png, dpi=90)
