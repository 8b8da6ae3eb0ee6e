# Validation library: lab and seed data readers, strength-envelope fits (no deal.II).
add_library(rockcreep_validation
  csv.cc
  mohr_coulomb.cc
  seed_data.cc
  lab_data.cc
)
target_include_directories(rockcreep_validation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
rockcreep_target_defaults(rockcreep_validation)
