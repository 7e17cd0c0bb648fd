#!/bin/sh
# inside.sh BENCH [PERIODS] - bench-can inside tools/vcan-run's namespace or guest, with vcan0 and
# vcan1 up; with RTD_BENCH_STRACE=1 a second run under `strace -c -f` (the kernel's own count
# of every system call, to set beside the seam's count of the transport's).
set -u
bench=$1
shift
"$bench" "$@" || exit $?
if [ "${RTD_BENCH_STRACE:-0}" = 1 ]; then
    if command -v strace >/dev/null 2>&1; then
        echo "strace -c -f $bench $*:"
        strace -c -f -o /tmp/bench-can.strace "$bench" "$@" >/dev/null || exit $?
        cat /tmp/bench-can.strace
    else
        echo "inside.sh: no strace here (Debian package strace)"
    fi
fi
