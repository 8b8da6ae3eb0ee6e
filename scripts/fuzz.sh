#!/usr/bin/env bash
# Fuzzes the case parser (tests/fuzz/case_parser_fuzz.cc) with libFuzzer for a fixed time, from the
# shipped cases and materials, and fails on any finding (crash, sanitizer report, an exception other
# than CaseError, a hang). Needs clang (Debian `clang`; scripts/setup.sh installs it).
#   scripts/fuzz.sh [build dir] [seconds]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-fuzz}
seconds=${2:-60}
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROCKCREEP_FUZZ=ON \
  -DROCKCREEP_WITH_FEM=OFF -DROCKCREEP_BENCHMARKS=OFF -DROCKCREEP_OPENMP=OFF -DROCKCREEP_NATIVE=OFF >/dev/null
cmake --build "$build" -j2 --target fuzz_case_parser
corpus=$build/fuzz-corpus
mkdir -p "$corpus" "$build/fuzz-findings"
cp validation/cases/*.yaml validation/materials/*.yaml tests/coupling/data/*.yaml "$corpus"/
exe=$(cd "$build" && pwd)/tests/fuzz/fuzz_case_parser
findings=$(cd "$build/fuzz-findings" && pwd)/
# From validation/cases, so the seeds' relative material paths resolve as they do for a user.
(cd validation/cases && "$exe" -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
  -artifact_prefix="$findings" -print_final_stats=1 "$(cd - >/dev/null && cd "$corpus" && pwd)")
echo "fuzz: ${seconds} s on the case parser, no findings"
