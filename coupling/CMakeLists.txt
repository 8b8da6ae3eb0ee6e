# rockcreep_coupling: case files and units, run folders (HDF5, XDMF, JSON), packings, the CLI.
# deal.II never reaches this library: the FEM, when built, is a module it loads (fem/module.h).
add_library(rockcreep_coupling
  calibrate.cc
  case.cc
  cli.cc
  hdf5_table.cc
  json.cc
  least_squares.cc
  packing.cc
  pair.cc
  report.cc
  run_folder.cc
  runner.cc
  schema.cc
  snapshots.cc
  specimen_store.cc
  study.cc
  estimate.cc
  pillar.cc
  study_mpi.cc
  study_run.cc
  units.cc
  validate.cc
  version.cc
)
target_include_directories(rockcreep_coupling PUBLIC ${PROJECT_SOURCE_DIR})
# build_id(): the source (git commit, dirty or not) and the compiler and flags of this build, refreshed at
# every build (cmake/BuildId.cmake). A stored specimen is reused only by the build that made it.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
set(_config_id "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}}")
if(ROCKCREEP_SANITIZE)
  string(APPEND _config_id " sanitized")
endif()
string(STRIP "${_config_id}" _config_id)
string(REGEX REPLACE "[\"\\]" "" _config_id "${_config_id}")
add_custom_target(rockcreep_build_id
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/build_id.inc
          "-DCONFIG_ID=${_config_id}" -P ${PROJECT_SOURCE_DIR}/cmake/BuildId.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_id.inc
  COMMENT "rockcreep build id"
  VERBATIM)
add_dependencies(rockcreep_coupling rockcreep_build_id)
target_include_directories(rockcreep_coupling PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # fit_fem.cc's linear algebra
target_link_libraries(rockcreep_coupling PUBLIC rockcreep_dem rockcreep_validation yaml-cpp HDF5::HDF5
                      Eigen3::Eigen)
# The OpenMPI build of HDF5 (the one deal.II links) includes mpi.h from its headers.
if(HDF5_IS_PARALLEL)
  find_package(MPI REQUIRED COMPONENTS C)
  target_link_libraries(rockcreep_coupling PUBLIC MPI::MPI_C)
  target_compile_definitions(rockcreep_coupling PRIVATE ROCKCREEP_HAVE_MPI)  # studies dealt to MPI ranks
endif()
target_compile_definitions(rockcreep_coupling PRIVATE ROCKCREEP_VERSION="${PROJECT_VERSION}"
                           ROCKCREEP_REPORT_SCRIPT="${PROJECT_SOURCE_DIR}/report/report.py")
if(ROCKCREEP_WITH_FEM AND TARGET rockcreep_fem AND EXISTS ${PROJECT_SOURCE_DIR}/fem/run.h)
  # The FEM is not linked: coupling/fem_module.cc loads it as a module on first use (fem/module.h).
  target_sources(rockcreep_coupling PRIVATE fem_module.cc)
  target_link_libraries(rockcreep_coupling PUBLIC ${CMAKE_DL_LIBS})
  target_compile_definitions(rockcreep_coupling PRIVATE ROCKCREEP_HAVE_FEM
                             ROCKCREEP_FEM_MODULE_PATH="$<TARGET_FILE:rockcreep_fem_module>")
  add_dependencies(rockcreep_coupling rockcreep_fem_module)
  # fit-fem: the FEM law fitted to DEM runs on the 0-D driver (needs the FEM and its PETSc)
  target_sources(rockcreep_coupling PRIVATE fit_fem.cc)
elseif(ROCKCREEP_WITH_FEM)
  message(STATUS "rockcreep_coupling: fem/run.h or target rockcreep_fem missing; building without the FEM")
endif()
rockcreep_target_defaults(rockcreep_coupling)

add_executable(rockcreep main.cc)
target_link_libraries(rockcreep PRIVATE rockcreep_coupling)
rockcreep_target_defaults(rockcreep)
set_target_properties(rockcreep PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
