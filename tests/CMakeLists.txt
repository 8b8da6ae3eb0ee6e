# One GoogleTest executable per component (STYLE.md 11). Labels: unit (default run), long (validation).
add_subdirectory(dem)
if(ROCKCREEP_WITH_FEM)
  add_subdirectory(fem)
endif()
add_subdirectory(coupling)
add_subdirectory(validation)
