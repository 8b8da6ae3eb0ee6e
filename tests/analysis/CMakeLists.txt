rockcreep_add_test(NAME test_analysis
  SOURCES test_analysis.cc
  LIBS rockcreep_analysis)
