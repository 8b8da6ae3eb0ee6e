rockcreep_add_test(NAME test_dem
  SOURCES test_laws.cc test_engine.cc test_interaction_kernel.cc test_specimen.cc test_psc.cc test_checkpoint.cc test_thread_governor.cc
  LIBS rockcreep_dem
  COSTS Creep.HoldAtHighStressCreepsAndCracksInCreepTime=14 Checkpoint.StoppedCreepRunResumesToTheSameTimeToFailureBitwise=7)
# The tests that compare one thread with two run two OpenMP threads on a specimen small enough that the
# threads meet several times per step. They get both cores (ctest -j2 runs nothing beside them) and
# threads that sleep rather than spin at a barrier: a spinning thread whose partner lost its core to another
# process waits out the partner's time slice at every barrier. gtest_discover_tests defines the tests at ctest
# time, so the properties are set by a file included after the discovered list.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_dem_properties.cmake
  "foreach(t Genesis.FloatersGrownTheSameOnOneAndTwoThreads Determinism.OneAndTwoThreadsGiveIdenticalStates)\n"
  "  set_tests_properties(test_dem.\${t} PROPERTIES PROCESSORS 2\n"
  "    ENVIRONMENT_MODIFICATION OMP_WAIT_POLICY=set:PASSIVE)\n"
  "endforeach()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/test_dem_properties.cmake)
