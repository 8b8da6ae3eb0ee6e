rockcreep_add_test(NAME test_fem
  SOURCES test_validate.cc test_law.cc
  LIBS rockcreep_fem)
