#!/usr/bin/env bash
# Installs the Debian 12 packages rockcreep needs. Idempotent: installs only what is missing and runs
# apt-get update itself when it has to. Run as root (or with sudo) on a fresh Debian 12 machine.
#   scripts/setup.sh          everything (DEM, FEM, tests, benchmarks, Python report tools)
#   scripts/setup.sh --no-fem  everything but deal.II / PETSc / SUNDIALS
#   scripts/setup.sh --peers   also the peer DEM codes for scripts/bench_peers.sh (yade, esys-particle);
#                              combines with --no-fem. Never part of the default set.
set -euo pipefail

core=(build-essential cmake pkg-config git libyaml-cpp-dev libhdf5-openmpi-dev openmpi-bin libopenmpi-dev
      libeigen3-dev googletest libgtest-dev libgmock-dev libbenchmark-dev clang-format clang libclang-rt-dev
      python3 python3-h5py python3-numpy python3-matplotlib python3-yaml)
fem=(libdeal.ii-dev petsc-dev libsundials-dev)
peers=(yade esys-particle)

with_fem=1
with_peers=0
for arg in "$@"; do
  case "$arg" in
    --no-fem) with_fem=0 ;;
    --peers) with_peers=1 ;;
    *) echo "setup: unknown option '$arg' (allowed: --no-fem, --peers)" >&2; exit 2 ;;
  esac
done

want=("${core[@]}")
if ((with_fem)); then want+=("${fem[@]}"); fi
if ((with_peers)); then want+=("${peers[@]}"); fi

missing=()
for p in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#want[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
# Refresh the package lists when they are absent or older than a day.
if [[ -z "$(find /var/lib/apt/lists -maxdepth 1 -name '*Packages*' -mtime -1 2>/dev/null | head -1)" ]]; then
  $SUDO apt-get update -qq
fi
if ! $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"; then
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "setup: done"
