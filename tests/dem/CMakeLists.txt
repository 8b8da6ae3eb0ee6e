rockcreep_add_test(NAME test_dem
  SOURCES test_laws.cc test_engine.cc test_specimen.cc test_psc.cc test_checkpoint.cc
  LIBS rockcreep_dem)
