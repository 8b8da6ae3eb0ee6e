rockcreep_add_test(NAME test_validation
  SOURCES test_csv.cc test_seed_data.cc test_mohr_coulomb.cc test_lab_data.cc
  LIBS rockcreep_validation)
# The tests read the committed data files (validation/data/) from the source tree.
target_compile_definitions(test_validation PRIVATE
  ROCKCREEP_VALIDATION_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../validation/data")
