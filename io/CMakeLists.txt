# rockcreep_io: file writing shared by the DEM, the FEM and the run folders (no other dependency).
add_library(rockcreep_io atomic_file.cc)
target_include_directories(rockcreep_io PUBLIC ${PROJECT_SOURCE_DIR})
rockcreep_target_defaults(rockcreep_io)
