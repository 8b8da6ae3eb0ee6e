# test_coupling: units, case schema, packings, HDF5/JSON/XDMF writers, run folders, the CLI.
rockcreep_add_test(NAME test_coupling
  SOURCES
    test_units.cc
    test_schema.cc
    test_case.cc
    test_packing.cc
    test_writers.cc
    test_run_folder.cc
    test_cli.cc
    test_checkpoint.cc
    test_calibrate.cc
    test_least_squares.cc
    test_report.cc
    test_study.cc
    test_faults.cc
    test_validate.cc
    test_structure_cases.cc
  LIBS rockcreep_coupling
  TIMEOUT 120
)
target_compile_definitions(test_coupling PRIVATE
  ROCKCREEP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ROCKCREEP_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}")
# The CLI tests run the real executable.
add_dependencies(test_coupling rockcreep)
