#!/bin/sh
# inside.sh can|lcm CONFIG OUTDIR RATE_HZ SECONDS - one real-time run of tools/bench-loop: rtd-ctl
# on the wall clock (SCHED_FIFO as configured, memory locked) against the simulator, at RATE_HZ for
# SECONDS, inside a network namespace made for it (can: tools/vcan-run's, vcan0 and vcan1 up;
# lcm: tools/lcm-netns's, multicast on its loopback). Leaves ctl.txt (rtd-ctl's plan and report),
# sim.txt, ctl.status and sim.status in OUTDIR. The verdict is tools/bench-loop's.
set -u
usage() {
    cat <<'USAGE'
usage: tools/bench-loop/inside.sh can|lcm CONFIG OUTDIR RATE_HZ SECONDS
       tools/bench-loop/inside.sh -h | --help
One real-time run of tools/bench-loop/bench-loop, run by it inside the namespace or guest it
made (can: tools/vcan-run --exec, vcan0 and vcan1 up; lcm: tools/lcm-netns): rtd-ctl at RATE_HZ
(Hz) for SECONDS (s) against rtd-sim (can) or rtd-sim-lcm (lcm) with CONFIG. Leaves ctl.txt,
sim.txt, ctl.status and sim.status in OUTDIR. The programs come from $RTD_BIN (default build/f64).
  -h, --help this text
Exit status: 0 (the verdict is bench-loop's, from the files); 2 a usage error.
USAGE
}
case "${1:-}" in
-h | --help) usage; exit 0 ;;
-*) echo "inside.sh: unknown option '$1' (see tools/bench-loop/inside.sh --help)" >&2; exit 2 ;;
esac
[ $# -eq 5 ] || { echo "inside.sh: five arguments (see tools/bench-loop/inside.sh --help)" >&2; exit 2; }
tr=$1 conf=$2 out=$3 rate=$4 dur=$5
B=${RTD_BIN:-build/f64}
mkdir -p "$out"
# logs go to a local folder first (in a guest the project is a shared folder) and are copied at the end
tmp=$(mktemp -d /tmp/rtd-bench-loop.XXXXXX)
if [ "$tr" = can ]; then
    # rtd-sim --realtime answers each frame at once, integrating the plant up to the frame's time
    "$B/rtd-sim" --config "$conf" --realtime --priority 70 --brakes >"$tmp/sim.txt" 2>&1 &
    sim=$!
    sleep 0.3 # its sockets open before the first frame
    "$B/rtd-ctl" --config "$conf" --rate "$rate" --duration "$dur" >"$tmp/ctl.txt" 2>&1
    echo $? >"$tmp/ctl.status"
    kill -INT "$sim" 2>/dev/null
else
    # rtd-sim-lcm advances its plant one period per command: the period is the controller's
    url='udpm://239.255.76.67:7668?ttl=0'
    period_ms=$(awk -v r="$rate" 'BEGIN { printf "%.9g", 1000 / r }')
    chrt -f 70 "$B/rtd-sim-lcm" --config "$conf" --period-ms "$period_ms" --url "$url" --idle-exit 2 >"$tmp/sim.txt" 2>&1 &
    sim=$!
    sleep 0.3
    "$B/rtd-ctl" --config "$conf" --transport lcm --lcm-joint-url "$url" --rate "$rate" --duration "$dur" \
        >"$tmp/ctl.txt" 2>&1
    echo $? >"$tmp/ctl.status"
    kill -INT "$sim" 2>/dev/null
fi
wait "$sim"
echo $? >"$tmp/sim.status"
cp "$tmp"/* "$out"/ && rm -rf "$tmp"
exit 0
