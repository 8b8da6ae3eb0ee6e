add_library(rockcreep_dem
  engine.cc
  creep.cc
  creep_rates.cc
  genesis.cc
  psc.cc
  records.cc
  run.cc
)
target_include_directories(rockcreep_dem PUBLIC ${PROJECT_SOURCE_DIR})
rockcreep_target_defaults(rockcreep_dem)
if(ROCKCREEP_OPENMP)
  target_link_libraries(rockcreep_dem PUBLIC OpenMP::OpenMP_CXX)
endif()
