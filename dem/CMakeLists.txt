add_library(rockcreep_dem
  engine.cc
  checkpoint.cc
  creep.cc
  creep_rates.cc
  genesis.cc
  psc.cc
  records.cc
  run.cc
)
target_include_directories(rockcreep_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rockcreep_dem PUBLIC rockcreep_io rockcreep_protocol rockcreep_analysis)
rockcreep_target_defaults(rockcreep_dem)
if(ROCKCREEP_OPENMP)
  target_link_libraries(rockcreep_dem PUBLIC OpenMP::OpenMP_CXX)
endif()
# The force loop gains ~60% from FMA/AVX2 (bench_dem). Only the DEM's own sources get it: deal.II's
# headers must be compiled with the instruction set its library was built for.
if(ROCKCREEP_NATIVE)
  target_compile_options(rockcreep_dem PRIVATE -march=native)
endif()
# Under ASan the force loop's vector temporaries (dem/interaction_lanes.h) would each get instrumented
# stack redzones, which made it ~6x slower than the scalar loop it replaced; its heap accesses stay checked.
if(ROCKCREEP_SANITIZE)
  set_source_files_properties(engine.cc PROPERTIES COMPILE_OPTIONS "--param=asan-stack=0")
endif()
