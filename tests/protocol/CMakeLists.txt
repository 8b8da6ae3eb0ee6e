rockcreep_add_test(NAME test_protocol
  SOURCES test_protocol.cc
  LIBS rockcreep_protocol)
