# One GoogleTest executable per component (STYLE.md 11). Labels: unit (default run), long (validation).
add_subdirectory(protocol)
add_subdirectory(analysis)
add_subdirectory(dem)
if(ROCKCREEP_WITH_FEM)
  add_subdirectory(fem)
endif()
add_subdirectory(coupling)
add_subdirectory(validation)

# The README's example commands (quick-start run included) must keep working: one test per group of
# commands that share an output folder (readme_examples.sh), so that ctest -j runs them side by side.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/README.md
                                                               ${CMAKE_CURRENT_SOURCE_DIR}/readme_examples.sh)
# One rough cost per group (readme_examples.sh --costs), so also the number of groups.
execute_process(COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/readme_examples.sh --costs ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE readme_costs OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE readme_rc)
string(REPLACE "\n" ";" readme_costs "${readme_costs}")
list(LENGTH readme_costs readme_groups)
if(NOT readme_rc EQUAL 0 OR NOT readme_groups GREATER 0)
  message(FATAL_ERROR "tests/readme_examples.sh --costs failed: ${readme_costs}")
endif()
foreach(g RANGE 1 ${readme_groups})
  add_test(NAME readme_examples.${g}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/readme_examples.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                   $<IF:$<BOOL:${ROCKCREEP_WITH_FEM}>,ON,OFF> ${g})
  math(EXPR gi "${g} - 1")
  list(GET readme_costs ${gi} cost)
  set_tests_properties(readme_examples.${g} PROPERTIES LABELS integration TIMEOUT 600 COST ${cost})
endforeach()
