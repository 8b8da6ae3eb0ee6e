#!/usr/bin/env bash
# rockcreep beside its peers: Yade (Debian `yade`) and ESyS-Particle (Debian `esys-particle`) crush the same
# bonded specimen (the default case's: `rockcreep pack`, then genesis steps 3-5 and the bonds as rockcreep
# installs them) with the same time step, damping and platen speed; particle-steps per second for each on 1
# and 2 threads (ESyS: worker processes, plus its master), and rockcreep's ratio to each, in one run.
#   scripts/bench_peers.sh [--build DIR] [--out DIR] [--case FILE] [--steps N] [--warmup W] [--repeat R]
#                          [--reuse-specimen]
# Defaults: build/, runs/bench_peers, validation/cases/ucs.yaml, N = 2000 timed steps after W = 200, R = 1
# round (each round runs every code once per thread count, back to back). The packing and the bonded
# specimen (genesis steps 3-5 on it: about 20 min on a busy 2-core machine) are made afresh unless
# --reuse-specimen finds them in OUT from an earlier run (OUT/packing.csv, OUT/engine.state; same case and
# build assumed). Needs a Release build with benchmarks (targets rockcreep and peers_rockcreep) and the
# peers: scripts/setup.sh --peers.
# OMP_WAIT_POLICY=PASSIVE in the environment (rockcreep and Yade are OpenMP) keeps a 2-thread run from
# collapsing when other work shares the cores; the table notes it and the load average.
# Writes OUT/packing.csv, OUT/specimen.csv, OUT/bonds.csv, OUT/setup.json, OUT/results.txt (one line per
# measurement) and OUT/table.md (the table printed at the end).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
out="$root/runs/bench_peers"
case_file="$root/validation/cases/ucs.yaml"
steps=2000
warmup=200
repeat=1
reuse=0
while (($#)); do
  case "$1" in
    --build) build="$(realpath -m "$2")"; shift 2 ;;
    --out) out="$(realpath -m "$2")"; shift 2 ;;
    --case) case_file="$(realpath -m "$2")"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --warmup) warmup="$2"; shift 2 ;;
    --repeat) repeat="$2"; shift 2 ;;
    --reuse-specimen) reuse=1; shift ;;
    -h|--help) sed -n '2,17p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_peers: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

missing=()
command -v yade >/dev/null || missing+=("yade (Debian package yade)")
command -v esysparticle >/dev/null || missing+=("esysparticle (Debian package esys-particle)")
command -v mpirun >/dev/null || missing+=("mpirun (Debian package openmpi-bin)")
if ((${#missing[@]})); then
  echo "bench_peers: not installed: ${missing[*]}" >&2
  echo "bench_peers: install the peers with: scripts/setup.sh --peers   (or scripts/setup.sh --no-fem --peers)" >&2
  exit 1
fi
for exe in "$build/rockcreep" "$build/benchmarks/peers_rockcreep"; do
  if [[ ! -x "$exe" ]]; then
    echo "bench_peers: $exe not built; build it with:" >&2
    echo "  cmake -S $root -B $build -DCMAKE_BUILD_TYPE=Release && cmake --build $build -j2 --target rockcreep peers_rockcreep" >&2
    exit 1
  fi
done

mkdir -p "$out"
results="$out/results.txt"
: >"$results"
log="$out/bench_peers.log"
: >"$log"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

if ((reuse)) && [[ -s "$out/packing.csv" && -s "$out/engine.state" ]]; then
  echo "bench_peers: reusing $out/packing.csv and the bonded specimen $out/engine.state"
else
  echo "bench_peers: packing of $case_file (rockcreep pack)"
  rm -f "$out/packing.csv" "$out/engine.state"
  "$build/rockcreep" pack "$case_file" --out "$out/packing.csv" >>"$log" 2>&1
fi

# Each line a measurement: "<code> threads=T balls=B bonds=K steps=N wall_s=S psps=P platen_force_N=F
# bonds_after=K2", tagged with the round.
measure() {  # round label command...
  local round="$1" label="$2"
  shift 2
  echo "bench_peers: round $round: $label"
  local lines
  if ! lines="$("$@" 2>>"$log")"; then
    echo "bench_peers: $label failed (see $log)" >&2
    exit 1
  fi
  grep -E '^(rockcreep|yade|esys) threads=' <<<"$lines" | sed "s/^/round=$round /" | tee -a "$results"
}

for ((r = 1; r <= repeat; ++r)); do
  # rockcreep builds the bonded specimen from the packing (genesis steps 3-5, as `rockcreep run` on it)
  # and writes it for the peers, then times itself on 1 and 2 threads; later rounds restore that specimen.
  measure "$r" "rockcreep, 1 and 2 threads$([[ -s "$out/engine.state" ]] || echo ' (genesis steps 3-5 on packing.csv first)')" \
    "$build/benchmarks/peers_rockcreep" "$case_file" "$out/packing.csv" --out "$out" --steps "$steps" \
    --warmup "$warmup" --threads 1,2 --reuse
  if ((r == 1)); then
    /usr/bin/python3 "$root/scripts/peers/check_bonds.py" "$out" | tee -a "$log"
  fi
  for t in 1 2; do
    measure "$r" "yade -j$t" yade -j"$t" -n -x "$root/scripts/peers/yade_ucs.py" "$out" "$steps" "$warmup"
  done
  for t in 1 2; do
    measure "$r" "esys-particle, $t worker(s) + master" \
      timeout 3600 mpirun --oversubscribe -np $((t + 1)) esysparticle "$root/scripts/peers/esys_ucs.py" "$out" "$t" "$steps" "$warmup"
  done
done

{
  /usr/bin/python3 "$root/scripts/peers/table.py" "$results"
  echo
  echo "Host: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at the end; OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-(unset)};" \
    "time step $(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["timestep_s"])' "$out/setup.json") s," \
    "$warmup warm-up steps. ESyS threads = worker processes (plus a master). Platen force: mean of the two" \
    "platens after the timed steps; bonds after: intact bonds then."
} | tee "$out/table.md"
