#!/usr/bin/env bash
# DEM throughput on a machine where another process holds a core: bench_dem's Step benchmark (the default
# specimen crushed at 0.5/s) on 1 thread, 2 threads and the automatic count (the thread governor), first on
# the idle machine, then beside one busy low-priority process in its own session (nice 19, started with
# setsid: another user's job, which the kernel's autogroup scheduler gives an equal share whatever its nice
# value), then beside one in this session (nice 19: the same group, so it yields to the benchmark).
# Prints particle-steps per second per case and the ratio of each to one thread in the same condition.
#   scripts/bench_busy.sh [build dir]          (each benchmark runs at least 3 s)
set -euo pipefail
build=${1:-build}
bench=$build/benchmarks/bench_dem
[[ -x $bench ]] || { echo "bench_busy: no $bench (configure with -DROCKCREEP_BENCHMARKS=ON)" >&2; exit 2; }
busy_pid=""
cleanup() { [[ -n $busy_pid ]] && kill -- "-$busy_pid" 2> /dev/null || true; }
trap cleanup EXIT

# One line per thread setting: "threads M-particle-steps/s threads_used".
measure() {
  "$bench" --benchmark_filter='BM_DemStep/' --benchmark_format=json 2> /dev/null |
    /usr/bin/python3 -c '
import json, sys
for b in json.load(sys.stdin)["benchmarks"]:
    print(b["name"].split("/")[1], "%.3f" % (b["items_per_second"] / 1e6), int(b["threads_used"]))'
}

report() {
  local label=$1
  local out
  out=$(measure)
  local one
  one=$(awk '$1 == 1 {print $2}' <<< "$out")
  while read -r threads rate used; do
    local name=$threads
    [[ $threads == 0 ]] && name="auto"
    printf '%-34s threads %-4s %7s M particle-steps/s  (%s used)  %5.2fx one thread\n' "$label" "$name" "$rate" \
      "$used" "$(awk -v a="$rate" -v b="$one" 'BEGIN {print a / b}')"
  done <<< "$out"
}

echo "bench_busy: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
report "idle machine"

setsid nice -n 19 bash -c 'while :; do :; done' &
busy_pid=$!
sleep 1
report "busy process, other session"
cleanup
busy_pid=""

nice -n 19 bash -c 'while :; do :; done' &
busy_pid=$!
sleep 1
report "busy process, same session"
kill "$busy_pid" 2> /dev/null || true
busy_pid=""
