rockcreep_add_test(NAME test_fem
  SOURCES test_validate.cc test_law.cc test_material_point.cc test_cylinder_elastic.cc
  LIBS rockcreep_fem)
