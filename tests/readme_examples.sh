#!/usr/bin/env bash
# Runs the commands of the README's "Examples" block (lines starting with ./build/rockcreep), with the
# build folder and the output folders replaced by this test's own, and fails if any of them fails.
# Commands that need the FEM (pair, fit-fem, runs of structure estimates) are skipped when the build has none (third argument OFF).
# The commands fall into groups: two commands that name the same runs/ path (one writes what the other
# reads) are in one group, run in README order. The fourth argument picks one group, so that ctest can run
# the groups side by side.
#   tests/readme_examples.sh <source dir> <build dir> [ON|OFF] [group number, 1-based; default all]
#   tests/readme_examples.sh --costs <source dir>    a rough cost per group (seconds), for ctest's COST
set -euo pipefail
costs_only=0
if [[ ${1:-} == --costs ]]; then costs_only=1; shift; fi
src=$1
build=${2:-}
with_fem=${3:-ON}
only=${4:-0}
cd "$src"
mapfile -t all < <(awk '/^## Examples/{on=1; next} /^## /{on=0} on && /^\.\/build\/rockcreep/' README.md)
if ((${#all[@]} == 0)); then echo "readme_examples: no example commands found in README.md"; exit 1; fi
# Group of each command: union of the commands that share a runs/ path (its first component: runs/quick and
# runs/quick/x are one path).
mapfile -t group_of < <(printf '%s\n' "${all[@]}" | /usr/bin/python3 -c '
import re, sys
cmds = sys.stdin.read().splitlines()
group = list(range(len(cmds)))
def root(i):
    while group[i] != i:
        i = group[i]
    return i
first = {}
for i, c in enumerate(cmds):
    for p in set(re.findall(r"runs/([A-Za-z0-9_.-]+)", c)):
        if p in first:
            group[root(i)] = root(first[p])
        else:
            first[p] = i
number = {}
for i in range(len(cmds)):
    number.setdefault(root(i), len(number) + 1)
    print(number[root(i)])')
groups=0
for g in "${group_of[@]}"; do ((g > groups)) && groups=$g; done
# ctest -j starts the costliest tests first; on a clean clone it has no timings of earlier runs, so the
# groups carry a rough cost: the full-size compression test, FEM estimates and validations, studies,
# other runs, then the rest.
if ((costs_only)); then
  for ((g = 1; g <= groups; ++g)); do
    cost=1
    for i in "${!all[@]}"; do
      ((group_of[i] == g)) || continue
      c=${all[i]}
      if [[ $c =~ run\ validation/cases/ucs\.yaml ]]; then cost=$((cost + 80))
      elif [[ $c =~ run\ .*estimate_ || $c =~ rockcreep\ validate\  ]]; then cost=$((cost + 30))
      elif [[ $c =~ rockcreep\ (study|pair|fit-fem)\  && ! $c =~ --dry-run ]]; then cost=$((cost + 10))
      elif [[ $c =~ rockcreep\ run\  ]]; then cost=$((cost + 3))
      fi
    done
    echo "$cost"
  done
  exit 0
fi
if ((only > groups)); then echo "readme_examples: group $only of $groups does not exist"; exit 1; fi
cmds=()
for i in "${!all[@]}"; do
  if ((only == 0 || group_of[i] == only)); then cmds+=("${all[i]}"); fi
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
n=0
for cmd in "${cmds[@]}"; do
  if [[ $with_fem == OFF && ($cmd =~ rockcreep\ (pair|fit-fem)\  || $cmd =~ rockcreep\ run\ .*estimate_) ]]; then
    echo "readme_examples: skipped (no FEM in this build): $cmd"
    continue
  fi
  run=${cmd//.\/build\//$build/}
  run=${run//runs\//$work/}
  echo "readme_examples: $cmd"
  if ! bash -c "$run" > "$work/out.txt" 2>&1; then
    tail -20 "$work/out.txt"
    echo "readme_examples: FAILED: $cmd"
    exit 1
  fi
  n=$((n + 1))
done
# The run examples produced complete run folders; a study's folder holds study.json, one per case and the
# specimen store with at least one bonded specimen; a report folder its page and tables; a validation
# folder its calibration, checks, page and complete DEM runs.
shopt -s nullglob  # a group that writes no folder (--help, check) has nothing to check below
complete() { [[ -f "$1/summary.json" && -f "$1/histories.h5" && -f "$1/case.yaml" ]] || { echo "readme_examples: incomplete run folder $1"; exit 1; }; }
for d in "$work"/*/; do
  if [[ -f "$d/study.json" ]]; then
    for c in "$d"/*/; do
      case "$(basename "$c")" in
        cases) ;;
        specimens) compgen -G "$c/*.h5" > /dev/null || { echo "readme_examples: no stored specimen in $c"; exit 1; } ;;
        *) complete "$c" ;;
      esac
    done
  elif [[ -f "$d/comparison.json" ]]; then
    complete "$d/dem"
    complete "$d/fem"
    [[ -f "$d/comparison.png" ]] || { echo "readme_examples: no comparison.png in $d"; exit 1; }
  elif [[ -f "$d/validation.json" ]]; then
    for f in calibration.yaml material.yaml checks.csv report/index.html runs/study.json; do
      [[ -f "$d/$f" ]] || { echo "readme_examples: no $f in the validation folder $d"; exit 1; }
    done
    for c in "$d"/runs/*/; do
      case "$(basename "$c")" in cases | specimens) ;; *) complete "$c" ;; esac
    done
  elif grep -qs '"type": "pillar"' "$d/summary.json"; then
    for f in case.yaml history.csv summary.json estimate.png fields/pillar.xdmf; do
      [[ -f "$d/$f" ]] || { echo "readme_examples: no $f in the pillar folder $d"; exit 1; }
    done
  elif [[ -f "$d/profiles.csv" ]]; then
    for f in case.yaml history.csv summary.json estimate.png fields/opening.pvd; do
      [[ -f "$d/$f" ]] || { echo "readme_examples: no $f in the structure folder $d"; exit 1; }
    done
  elif [[ -f "$d/index.html" ]]; then
    [[ -f "$d/tables.json" ]] || { echo "readme_examples: incomplete report folder $d"; exit 1; }
  else
    complete "$d"
  fi
done
echo "readme_examples: $n of ${#cmds[@]} commands passed"
