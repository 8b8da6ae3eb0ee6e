// rockcreep: the command line (coupling/cli.h).
//
// Sample runs (STYLE.md 13; tests/coupling runs the `check` and `case-keys` lines):
//   rockcreep check validation/cases/ucs.yaml
//   rockcreep run validation/cases/ucs.yaml --out runs/ucs
//   rockcreep run validation/cases/triaxial_10.yaml --out runs/triaxial_10 --threads 4
//   rockcreep run validation/cases/creep_uniaxial_70.yaml --out runs/creep_uniaxial_70 --max-wall-time 2h
//   rockcreep run validation/cases/creep_uniaxial_70.yaml --out runs/creep_uniaxial_70 --resume
//   rockcreep pack validation/cases/ucs.yaml --out runs/ucs_packing.csv
//   rockcreep study validation/studies/xu2024.yaml --dry-run
//   rockcreep study validation/studies/xu2024.yaml --out runs/xu2024 -j 2
//   rockcreep study validation/studies/xu2024.yaml --quick --out runs/quick -j 2
//   rockcreep case-keys > case-keys.md
#include <iostream>

#include "coupling/cli.h"
#include "coupling/hdf5_table.h"

int main(int argc, char **argv) {
  rockcreep::coupling::hdf5_no_exit_handler();  // before any other HDF5 call (hdf5_table.h)
  std::vector<std::string> args(argv, argv + argc);
  return rockcreep::coupling::run_cli(args, std::cout, std::cerr);
}
