# test_coupling: units, case schema, packings, HDF5/JSON/XDMF writers, run folders, the CLI.
rockcreep_add_test(NAME test_coupling
  SOURCES
    test_units.cc
    test_schema.cc
    test_case.cc
    test_packing.cc
    test_writers.cc
    test_run_folder.cc
    test_cli.cc
    test_checkpoint.cc
    test_calibrate.cc
    test_least_squares.cc
    test_report.cc
    test_study.cc
    test_faults.cc
    test_validate.cc
    test_structure_cases.cc
  LIBS rockcreep_coupling
  TIMEOUT 120
  COSTS coupling_Validate.QuickSuiteChecksBothEnginesAgainstTheLabAndResumes=30
        coupling_Calibration.SmallSpecimenPhaseZeroDesignSpreadsPointsAboutTheStartAndGoesOnFromTheBest=20
        coupling_Calibration.SmallSpecimenPhaseZeroHandsItsBestPointAndJacobianOn=20
        coupling_Calibration.SmallSpecimenTwoPhasesStartOnTheFirstSeed=18
        coupling_Report.FiguresAndTablesComeFromTheRuns=16
        coupling_Validate.StaticFatigueAndCreepCurveDatasetsArePredicted=13
        coupling_StudyExecutable.QuickStudyStopsOnSigintResumesThenSkipsEverything=12
        coupling_Calibration.SmallSpecimenPipelineWritesTheEvaluatedMaterial=9
        coupling_Faults.FullDiskIsExitOneWithTheLastCheckpointIntact=8
        coupling_SpecimenStore.RunsFromTheStoreGiveTheFolderOfAFreshRunBitwise=8
        coupling_StudyExecutable.MpiRanksShareAStudy=7
)
target_compile_definitions(test_coupling PRIVATE
  ROCKCREEP_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ROCKCREEP_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}")
# The CLI tests run the real executable.
add_dependencies(test_coupling rockcreep)
