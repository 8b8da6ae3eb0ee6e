// A structure's mesh from a gmsh file (internal to fem/; the public entry is check_mesh_file in
// fem/structure.h): the file's dimension and element kinds, reading it into a serial triangulation, and
// the checks of its boundary roles, rigid-body constraints and monitored points.
#pragma once

#include <deal.II/grid/tria.h>

#include <string>

#include "fem/structure.h"

namespace rockcreep::fem {

// 2 or 3: the highest dimension of the file's elements. Throws MeshError (key file_mesh.file) for a file
// that cannot be read, a binary or unknown format, or cells that are not linear quadrilaterals or
// hexahedra.
int mesh_file_dimension(const std::string &file);

// Reads the file into `tria` (a serial triangulation, coarse: its cells are the file's); throws MeshError.
template <int dim>
void read_mesh_file(const std::string &file, dealii::Triangulation<dim> &tria);

// The checks of check_mesh_file on a triangulation read from the file.
template <int dim>
MeshFileInfo inspect_mesh(const StructureConfig &config, const dealii::Triangulation<dim> &tria);

}  // namespace rockcreep::fem
