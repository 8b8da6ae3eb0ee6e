# rockcreep_protocol: the loading programme in one vocabulary for both engines -- the Stage type, the one
# function that plans a stage, the rules that end one, and the runner that drives an engine's specimen
# through them (DESIGN.md "The comparator layers"). No deal.II, no engine; both engines use it.
add_library(rockcreep_protocol
  plan.cc
  monitor.cc
  runner.cc
)
target_include_directories(rockcreep_protocol PUBLIC ${PROJECT_SOURCE_DIR})
rockcreep_target_defaults(rockcreep_protocol)
