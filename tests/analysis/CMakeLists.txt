rockcreep_add_test(NAME test_analysis
  SOURCES test_analysis.cc test_creep_laws.cc
  LIBS rockcreep_analysis)
