#!/usr/bin/env bash
# Runs the benchmarks and prints their figures. Usage: scripts/bench.sh [build dir] [extra benchmark args]
#   scripts/bench.sh build                                  DEM throughput (1, 2 threads) and full UCS
#   scripts/bench.sh build --benchmark_filter='Creep/20'    both PSC creep schemes on a 20 x 40 mm specimen
set -euo pipefail
build=${1:-build}
shift || true
filter=("$@")
if ((${#filter[@]} == 0)); then filter=(--benchmark_filter='Step|UcsFull'); fi
"$build/benchmarks/bench_dem" "${filter[@]}" --benchmark_counters_tabular=true
