#!/usr/bin/env bash
# Two-thread scaling of the DEM step on the default specimen, robust to a host whose speed drifts: runs
# BM_DemStep on 1 and on 2 threads in one process, N repetitions each in random interleaved order, and
# prints every repetition's particle-steps per second, the medians and their ratio.
# Usage: scripts/bench_threads.sh [build dir] [repetitions (default 8)]
set -euo pipefail
build=${1:-build}
reps=${2:-8}
json=$(mktemp)
trap 'rm -f "$json"' EXIT
"$build/benchmarks/bench_dem" --benchmark_filter='^BM_DemStep/[12]/' --benchmark_min_time=1 \
  --benchmark_repetitions="$reps" --benchmark_enable_random_interleaving=true \
  --benchmark_report_aggregates_only=false --benchmark_format=json >"$json"
/usr/bin/python3 - "$json" <<'PY'
import json, statistics, sys
runs = [b for b in json.load(open(sys.argv[1]))["benchmarks"] if b.get("run_type") == "iteration"]
rate = {1: [], 2: []}
for b in runs:
    rate[int(b["name"].split("/")[1])].append(b["items_per_second"] / 1e6)
for t in (1, 2):
    print(f"{t} thread(s): " + " ".join(f"{r:.2f}" for r in rate[t]) + f"  median {statistics.median(rate[t]):.2f} M particle-steps/s")
m1, m2 = statistics.median(rate[1]), statistics.median(rate[2])
print(f"two threads / one: {m2 / m1:.2f}x (medians); range of the per-repetition speeds: "
      f"1 thread {min(rate[1]):.2f}-{max(rate[1]):.2f}, 2 threads {min(rate[2]):.2f}-{max(rate[2]):.2f}")
PY
