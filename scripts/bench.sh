#!/usr/bin/env bash
# Runs the benchmarks and prints their figures. Usage: scripts/bench.sh [build dir] [extra benchmark args]
#   scripts/bench.sh build                                  DEM throughput (1, 2 threads) and full UCS
#   scripts/bench.sh build --benchmark_filter='Creep/20'    both PSC creep schemes on a 20 x 40 mm specimen
#   scripts/bench.sh build --benchmark_filter=ByResolution  the size sweep: 2,600, 20,800 and ~96,000 balls
#                                                           (genesis of the largest: tens of minutes; with
#                                                           ROCKCREEP_BENCH_SPECIMENS=DIR each is built once)
#   scripts/bench.sh build --benchmark_filter=Triad         the machine's memory bandwidth, 1 and 2 threads
#   scripts/bench.sh build --benchmark_filter=Genesis       genesis of the default specimen, 1, 2, auto threads
# The history-table analysis (creep rates of a curve, line fits): build/benchmarks/bench_analysis.
set -euo pipefail
build=${1:-build}
shift || true
filter=("$@")
if ((${#filter[@]} == 0)); then filter=(--benchmark_filter='^BM_DemStep(/|BySize)|UcsFull'); fi
"$build/benchmarks/bench_dem" "${filter[@]}" --benchmark_counters_tabular=true
