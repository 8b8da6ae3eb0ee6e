# Default (unit) FEM tests: coarse meshes, under a minute in Release.
rockcreep_add_test(NAME test_fem
  SOURCES test_validate.cc test_law.cc test_material_point.cc test_cylinder_elastic.cc
          test_cylinder_physics.cc test_time_integration.cc test_checkpoint.cc test_nonlocal.cc test_opening.cc test_pillar.cc test_structure_mesh.cc
  LIBS rockcreep_fem
  COSTS Opening.SpallingTimeAndWallConvergenceConvergeWithTheMesh=26 Opening.SliceMatchesTheSectionAndKirsch=14
        fem_Pillar.SquatFrictionalPillarOutlivesSlenderOne=9)
# The FEM through the rockcreep executable: 1 against 2 MPI ranks, field output read back.
rockcreep_add_test(NAME test_fem_cli
  SOURCES test_fem_cli.cc
  LIBS rockcreep_coupling
  COSTS fem_Cli.StoppedRunResumesBitwiseOnTwoRanks=15 fem_Cli.StructureEstimateRunsOnOneAndTwoRanks=13
        fem_Cli.StoppedRunResumesBitwiseOnOneRank=9
  # The MPI tests need both cores to themselves: ranks that wait for each other in every collective crawl
  # when a second test shares the cores.
  TWO_CORES fem_Cli.TwoAndThreeRanksMatchOneRank fem_Cli.StructureEstimateRunsOnOneAndTwoRanks
            fem_Cli.PillarEstimateRunsOnOneAndTwoRanks fem_Cli.MeshEstimateChecksAndRuns
            fem_Cli.StoppedRunResumesBitwiseOnTwoRanks fem_Cli.StoppedRunResumesBitwiseOnOneRank)
target_compile_definitions(test_fem_cli PRIVATE
  ROCKCREEP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ROCKCREEP_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_include_directories(test_fem_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests/coupling)
add_dependencies(test_fem_cli rockcreep)
# Longer physics checks (3D creep to failure against the 0-D driver, mesh convergence): ctest -L long.
rockcreep_add_test(NAME test_fem_long
  SOURCES test_cylinder_creep.cc test_mesh_convergence.cc
  LIBS rockcreep_fem
  LABELS long
  TIMEOUT 1800)
# rockcreep fit-fem: the FEM law fitted to DEM histories (in memory and through the command line).
rockcreep_add_test(NAME test_fit_fem
  SOURCES test_fit_fem.cc
  LIBS rockcreep_coupling
  COSTS FitFemCli.FitsSmallDemRunsWritesALoadableMaterialAndRejectsBadInput=27)
target_compile_definitions(test_fit_fem PRIVATE
  ROCKCREEP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ROCKCREEP_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_include_directories(test_fit_fem PRIVATE ${PROJECT_SOURCE_DIR}/tests/coupling)
add_dependencies(test_fit_fem rockcreep)
