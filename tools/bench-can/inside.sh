#!/bin/sh
# inside.sh BENCH [PERIODS] - bench-can inside tools/vcan-run's namespace or guest, with vcan0 and
# vcan1 up; with RTD_BENCH_STRACE=1 a second run under `strace -c -f` (the kernel's own count
# of every system call, to set beside the seam's count of the transport's).
set -u
usage() {
    cat <<'USAGE'
usage: tools/bench-can/inside.sh BENCH [PERIODS [CALLS]]
       tools/bench-can/inside.sh -h | --help
Runs bench-can (BENCH, build/VARIANT/bench/bench-can) inside tools/vcan-run's namespace or
guest, with vcan0 and vcan1 up (make bench-can); PERIODS and CALLS are bench-can's. With
RTD_BENCH_STRACE=1 a second run under `strace -c -f` counts every system call.
  -h, --help this text
Exit status: bench-can's (strace's under RTD_BENCH_STRACE=1); 2 a usage error.
USAGE
}
case "${1:-}" in
-h | --help) usage; exit 0 ;;
-*) echo "inside.sh: unknown option '$1' (see tools/bench-can/inside.sh --help)" >&2; exit 2 ;;
'') echo "inside.sh: BENCH is required (see tools/bench-can/inside.sh --help)" >&2; exit 2 ;;
esac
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
