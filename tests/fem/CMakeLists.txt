# Default (unit) FEM tests: coarse meshes, under a minute in Release.
rockcreep_add_test(NAME test_fem
  SOURCES test_validate.cc test_law.cc test_material_point.cc test_cylinder_elastic.cc
  LIBS rockcreep_fem)
# Longer physics checks (3D creep to failure against the 0-D driver): ctest -L long.
rockcreep_add_test(NAME test_fem_long
  SOURCES test_cylinder_creep.cc
  LIBS rockcreep_fem
  LABELS long
  TIMEOUT 900)
