# FEM engine: deal.II viscoplastic-damage model of the cylinder, and the SUNDIALS 0-D material-point driver.
# deal.II is found here only, so the rest of the tree builds without it (DESIGN.md).
find_package(deal.II 9.4 REQUIRED
  HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR} /usr/share/deal.II/cmake /usr/share/cmake/deal.II /usr/lib/cmake/deal.II)

# deal.II's imported targets (deal.ii = release, deal.ii.g = debug) carry no include directories or
# definitions in 9.4, so one interface target bundles them; a Debug build gets the debug library, every
# other build type the release one.
# deal.IIConfig.cmake names its exported targets but leaves including them to DEAL_II_SETUP_TARGET; do it
# here, and make them global (imported targets are directory-scoped) so that tests/ and benchmarks/ see them.
if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  include(${DEAL_II_TARGET_CONFIG})
endif()
set_target_properties(${DEAL_II_TARGET_DEBUG} ${DEAL_II_TARGET_RELEASE} PROPERTIES IMPORTED_GLOBAL TRUE)
add_library(rockcreep_dealii INTERFACE)
set(_dealii_includes ${DEAL_II_INCLUDE_DIRS})
list(REMOVE_ITEM _dealii_includes /usr/include)  # -isystem /usr/include breaks #include_next in libstdc++
target_include_directories(rockcreep_dealii SYSTEM INTERFACE ${_dealii_includes})
target_compile_definitions(rockcreep_dealii INTERFACE ${DEAL_II_USER_DEFINITIONS}
  $<IF:$<CONFIG:Debug>,${DEAL_II_USER_DEFINITIONS_DEBUG},${DEAL_II_USER_DEFINITIONS_RELEASE}>)
target_link_libraries(rockcreep_dealii INTERFACE
  debug ${DEAL_II_TARGET_DEBUG} optimized ${DEAL_II_TARGET_RELEASE})
target_link_options(rockcreep_dealii INTERFACE -rdynamic)

add_library(rockcreep_fem
  validate.cc
  run.cc
  law.cc
  cylinder_setup.cc
  cylinder_assemble.cc
  cylinder_solve.cc
  cylinder_output.cc
  cylinder_run.cc
  cylinder_checkpoint.cc
  checkpoint.cc
  nonlocal_drive.cc
  krylov.cc
  opening_setup.cc
  opening_assemble.cc
  opening_run.cc
  structure.cc
  structure_mesh.cc
  material_point.cc
  tao_least_squares.cc
)
target_include_directories(rockcreep_fem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(rockcreep_fem PUBLIC rockcreep_dealii rockcreep_io rockcreep_protocol rockcreep_analysis)
rockcreep_target_defaults(rockcreep_fem)

# The material-point driver calls ARKODE directly; use the SUNDIALS that deal.II links (Debian's one).
find_library(ROCKCREEP_SUNDIALS_ARKODE sundials_arkode REQUIRED)
find_library(ROCKCREEP_SUNDIALS_NVECSERIAL sundials_nvecserial REQUIRED)
target_link_libraries(rockcreep_fem PUBLIC ${ROCKCREEP_SUNDIALS_ARKODE} ${ROCKCREEP_SUNDIALS_NVECSERIAL})

# The engine as a module that coupling/ loads on first use (fem/module.h), so that programs which link
# coupling/ (rockcreep, its tests) start without binding deal.II. Its static parts are position independent
# for it; it exports its entry alone (module.map).
set_target_properties(rockcreep_fem rockcreep_io rockcreep_protocol rockcreep_analysis PROPERTIES
  POSITION_INDEPENDENT_CODE ON)
add_library(rockcreep_fem_module MODULE module.cc)
target_link_libraries(rockcreep_fem_module PRIVATE rockcreep_fem)
target_link_options(rockcreep_fem_module PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/module.map
                    -Wl,--no-undefined)
set_property(TARGET rockcreep_fem_module APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/module.map)
set_target_properties(rockcreep_fem_module PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
  PREFIX "lib" OUTPUT_NAME rockcreep_fem_module)
rockcreep_target_defaults(rockcreep_fem_module)
