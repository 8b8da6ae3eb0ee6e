# rockcreep_analysis: what a history table says (creep rates, t_f, growth vs t/t_f, the volumetric turning
# point, per-stage summaries), the same code for the DEM, the FEM and lab curves. It uses neither engine
# (DESIGN.md "The comparator layers"); the engines and coupling/ use it.
add_library(rockcreep_analysis
  line_fit.cc
  creep.cc
  stages.cc
  compare.cc
  creep_laws.cc
)
target_include_directories(rockcreep_analysis PUBLIC ${PROJECT_SOURCE_DIR})
rockcreep_target_defaults(rockcreep_analysis)
