#!/bin/sh
# The demo's run, inside the network namespace or the VM that tools/vcan-run made, with vcan0 and
# vcan1 up: candump records both buses, rtd-sim plays the configuration's arm and its drives from
# its home pose (or Q0, rad, comma-separated; '-': the home pose), rtd-ctl drives them.
# usage: inside.sh CONFIG OUTDIR RATE_HZ DURATION_S Q0|- realtime|lockstep
#
# lockstep: both programs keep one virtual clock over a local clock channel (rtd/linux/lockstep.h): a
# period ends when the simulator has applied the controller's frames and the controller has the
# replies; the watchdog (60 s of wall time without an answer) only ends a run whose partner died.
set -u
usage() {
    cat <<'USAGE'
usage: tools/demo/inside.sh CONFIG OUTDIR RATE_HZ DURATION_S Q0|- realtime|lockstep
       tools/demo/inside.sh -h | --help
The demo's run (tools/rtd-demo, through tools/vcan-run --exec): inside the namespace or guest with
vcan0 and vcan1 up, candump records both buses, rtd-sim plays CONFIG's arm from its home pose (or
Q0: rad, comma-separated; '-' for the home pose), rtd-ctl drives it at RATE_HZ (Hz) for
DURATION_S (s), in real time or in lockstep (one virtual clock, rtd/lockstep.h). Leaves the
logs, the record and both programs' output and status in OUTDIR.
  -h, --help this text
Exit status: 0 (the verdict is tools/rtd-demo's, from the files); 2 a usage error.
USAGE
}
case "${1:-}" in
-h | --help) usage; exit 0 ;;
-*) echo "inside.sh: unknown option '$1' (see tools/demo/inside.sh --help)" >&2; exit 2 ;;
esac
[ $# -eq 6 ] || { echo "inside.sh: six arguments (see tools/demo/inside.sh --help)" >&2; exit 2; }
conf=$1 out=$2 rate=$3 dur=$4 q0=$5 clock=$6
ls_clock=@rtd-demo-$$
if [ "$clock" = lockstep ]; then
    sim_clock="--lockstep --clock $ls_clock --watchdog 60"
    ctl_clock="--lockstep --clock $ls_clock --watchdog 60"
else
    sim_clock=--realtime ctl_clock=
fi
mkdir -p "$out"
# the logs are written to a local folder first (in the VM the project is a 9p share, where every
# write of candump's would stall it and its socket would overflow), then copied to OUTDIR
tmp=$(mktemp -d /tmp/rtd-demo.XXXXXX)
# a large receive buffer and a real-time priority above both programs' (rtd-ctl 80, rtd-sim
# 70): candump must not fall behind the loop, also in a guest with one CPU (user-mode Linux);
# line-buffered, so that what it has written can be counted while it runs
# In a guest kernel (lockstep) the cap on receive buffers is the guest's own: raise it so that
# candump's -r is granted whole (the default cap, 208 KB, holds a few hundred frames); on a host
# kernel (real time) the cap is the machine's and stays as it is.
[ "$clock" = lockstep ] && echo 67108864 >/proc/sys/net/core/rmem_max
chrt -f 90 stdbuf -oL candump -L -r 8000000 vcan0 vcan1 >"$tmp/candump.log" 2>"$tmp/candump.err" &
dump=$!
# the run starts once candump listens on both buses (a slow or loaded guest takes its time to
# start it, and a lockstep run goes at full speed from its first period): probe frames on id
# 0x7FF, which no drive or controller uses, until candump has logged one from each bus
for i in $(seq 1 300); do
    cansend vcan0 7FF#00 2>/dev/null; cansend vcan1 7FF#00 2>/dev/null
    grep -q ' vcan0 7FF#' "$tmp/candump.log" && grep -q ' vcan1 7FF#' "$tmp/candump.log" && break
    sleep 0.1
done
q0_opt=
[ "$q0" = - ] || q0_opt="--q0 $q0"
# shellcheck disable=SC2086 # the options are words
build/f64/rtd-sim --config "$conf" $sim_clock --priority 70 --brakes $q0_opt --log "$tmp/frames.log" \
    --trace "$tmp/trace.txt" >"$tmp/sim.txt" 2>&1 &
sim=$!
[ "$clock" = lockstep ] || sleep 0.3 # real time: its sockets are open before the first frame
build/f64/rtd-ctl --config "$conf" --rate "$rate" --duration "$dur" $ctl_clock --record "$tmp/record.txt" \
    >"$tmp/ctl.txt" 2>&1
echo $? >"$tmp/ctl.status"
# lockstep: the simulator ends when the controller closes the clock; real time: stop it
[ "$clock" = lockstep ] || kill "$sim" 2>/dev/null
wait "$sim"
echo $? >"$tmp/sim.status"
# candump is done when it has written every frame the simulator received and sent (its last
# line says how many); it is stopped then, or after 10 s without a new line (a broken candump)
want=$(sed -n 's/.* \([0-9]*\) frames in, \([0-9]*\) out.*/\1 \2/p' "$tmp/sim.txt" | awk '{print $1 + $2}')
want=$((${want:-0} + $(grep -c ' 7FF#' "$tmp/candump.log"))) # and the probes
last=-1 still=0
while :; do
    have=$(wc -l <"$tmp/candump.log")
    [ "$have" -ge "${want:-0}" ] && break
    if [ "$have" = "$last" ]; then still=$((still + 1)); [ "$still" -ge 100 ] && break; else still=0; fi
    last=$have
    sleep 0.1
done
kill "$dump" 2>/dev/null; wait "$dump" 2>/dev/null
cp "$tmp"/* "$out"/ && rm -rf "$tmp"
echo "demo: run finished, rtd-ctl exit $(cat "$out/ctl.status"), rtd-sim exit $(cat "$out/sim.status")"
exit 0
