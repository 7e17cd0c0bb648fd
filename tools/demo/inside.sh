#!/bin/sh
# The demo's run, inside the network namespace or the VM that tools/vcan-run made, with vcan0 and
# vcan1 up: candump records both buses, rtd-sim plays the UR5 and its drives, rtd-ctl drives them.
# usage: inside.sh CONFIG OUTDIR RATE_HZ DURATION_S Q0 realtime|lockstep
set -u
conf=$1 out=$2 rate=$3 dur=$4 q0=$5 clock=$6
if [ "$clock" = lockstep ]; then sim_clock=--lockstep; ctl_clock="--lockstep 20"; else sim_clock=--realtime; ctl_clock=; fi
mkdir -p "$out"
# a large receive buffer and a real-time priority: candump must not fall behind the loop
chrt -f 60 candump -L -r 8000000 vcan0 vcan1 >"$out/candump.log" 2>"$out/candump.err" &
dump=$!
build/f64/rtd-sim --config "$conf" $sim_clock --priority 70 --brakes --q0 "$q0" --log "$out/frames.log" \
    --trace "$out/trace.txt" >"$out/sim.txt" 2>&1 &
sim=$!
sleep 0.3
build/f64/rtd-ctl --config "$conf" --rate "$rate" --duration "$dur" $ctl_clock --record "$out/record.txt" \
    >"$out/ctl.txt" 2>&1
echo $? >"$out/ctl.status"
kill "$sim" 2>/dev/null; wait "$sim" 2>/dev/null
kill "$dump" 2>/dev/null; wait "$dump" 2>/dev/null
echo "demo: run finished, rtd-ctl exit $(cat "$out/ctl.status")"
exit 0
