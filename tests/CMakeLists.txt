# One GoogleTest executable per component (STYLE.md 11). Labels: unit (default run), long (validation).
add_subdirectory(protocol)
add_subdirectory(analysis)
add_subdirectory(dem)
if(ROCKCREEP_WITH_FEM)
  add_subdirectory(fem)
endif()
add_subdirectory(coupling)
add_subdirectory(validation)

# The README's example commands (quick-start run included) must keep working.
add_test(NAME readme_examples
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/readme_examples.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                 $<IF:$<BOOL:${ROCKCREEP_WITH_FEM}>,ON,OFF>)
set_tests_properties(readme_examples PROPERTIES LABELS integration TIMEOUT 900)
