// A structure's mesh from a gmsh file: what the file holds, reading it, and the checks of its boundary
// roles, of the constraints against the rigid-body modes and of the monitored points.
#include "fem/structure_mesh.h"

#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace rockcreep::fem {

using namespace dealii;

MeshError::MeshError(std::string k, std::string m)
    : std::runtime_error(k + ": " + m), key(std::move(k)), message(std::move(m)) {}

const char *to_string(BoundaryRole r) {
  switch (r) {
    case BoundaryRole::Excavation:
      return "excavation";
    case BoundaryRole::FarField:
      return "far_field";
    case BoundaryRole::Fixed:
      return "fixed";
    case BoundaryRole::Roller:
      return "roller";
  }
  return "?";
}

namespace {

const char *const kFileKey = "file_mesh.file";

std::string boundaries_key(BoundaryRole r) { return std::string("file_mesh.boundaries.") + to_string(r); }

std::string number(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

std::string coordinates(const std::array<double, 3> &p, int dim) {
  std::string s = "(" + number(p[0]) + ", " + number(p[1]);
  if (dim == 3) s += ", " + number(p[2]);
  return s + ")";
}

std::string id_list(const std::set<unsigned> &ids) {
  std::string s;
  for (const unsigned id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
  return s.empty() ? "none" : s;
}

// The "Additional information" of a deal.II exception on one line, else its first line.
std::string short_what(const std::exception &e) {
  std::string text = e.what();
  const auto at = text.find("Additional information:");
  if (at != std::string::npos) text = text.substr(at + 23);
  const auto end = text.find("\n\n");
  if (end != std::string::npos && end > 0) text = text.substr(0, end);
  std::string out;
  bool space = false;
  for (const char c : text) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    out += c, space = false;
  }
  if (out.size() > 300) out = out.substr(0, 300) + "...";
  return out;
}

// gmsh element types: their dimension, and whether deal.II's distributed mesh takes them as cells.
struct ElementKind {
  int dim = -1;
  const char *name = "?";
  bool hypercube = false, linear = true;
};
ElementKind element_kind(int type) {
  switch (type) {
    case 1:
      return {1, "line", false, true};
    case 2:
      return {2, "triangle", false, true};
    case 3:
      return {2, "quadrilateral", true, true};
    case 4:
      return {3, "tetrahedron", false, true};
    case 5:
      return {3, "hexahedron", true, true};
    case 6:
      return {3, "prism", false, true};
    case 7:
      return {3, "pyramid", false, true};
    case 8:
      return {1, "second-order line", false, false};
    case 9:
      return {2, "second-order triangle", false, false};
    case 10:
    case 16:
      return {2, "second-order quadrilateral", false, false};
    case 11:
      return {3, "second-order tetrahedron", false, false};
    case 12:
    case 17:
      return {3, "second-order hexahedron", false, false};
    case 15:
      return {0, "point", false, true};
    default:
      return {};
  }
}

}  // namespace

int mesh_file_dimension(const std::string &file) {
  std::ifstream in(file);
  if (!in) throw MeshError(kFileKey, file + ": cannot be read (no such file, or not readable)");
  std::string line;
  double version = 0;
  bool format = false, elements = false;
  std::map<int, std::size_t> count;  // element type -> how many
  auto next = [&](std::string &l) {
    if (!std::getline(in, l)) return false;
    if (!l.empty() && l.back() == '\r') l.pop_back();
    return true;
  };
  while (next(line)) {
    if (line == "$MeshFormat") {
      int type = -1, size = 0;
      if (!next(line) || std::sscanf(line.c_str(), "%lf %d %d", &version, &type, &size) < 2)
        throw MeshError(kFileKey, file + ": unreadable $MeshFormat section");
      if (type != 0)
        throw MeshError(kFileKey,
                        file + ": a binary gmsh file; write it as ASCII (gmsh -format msh2 or msh41)");
      if (version < 2 || version >= 5)
        throw MeshError(kFileKey, file + ": gmsh format " + number(version) +
                                      "; write it in format 1, 2 or 4 (gmsh -format msh2 or msh41)");
      format = true;
    } else if (line == "$NOD" && !format) {  // format 1 (what deal.II's GridOut::write_msh writes)
      version = 1;
      format = true;
    } else if ((line == "$Elements" || line == "$ELM") && format) {
      elements = true;
      if (!next(line)) break;
      std::istringstream head(line);
      if (version < 3) {
        std::size_t n = 0;
        head >> n;
        for (std::size_t i = 0; i < n && next(line); ++i) {
          long id = 0;
          int type = 0;
          std::istringstream row(line);
          row >> id >> type;
          ++count[type];
        }
      } else {
        std::size_t blocks = 0;
        head >> blocks;
        for (std::size_t b = 0; b < blocks && next(line); ++b) {
          int entity_dim = 0, tag = 0, type = 0;
          std::size_t n = 0;
          std::istringstream row(line);
          row >> entity_dim >> tag >> type >> n;
          count[type] += n;
          for (std::size_t i = 0; i < n && next(line); ++i) {
          }
        }
      }
    }
  }
  if (!format)
    throw MeshError(kFileKey,
                    file + ": not a gmsh mesh of format 1, 2 or 4 (no $MeshFormat or $NOD section)");
  if (!elements) throw MeshError(kFileKey, file + ": no $Elements (or $ELM) section");
  int dim = -1;
  for (const auto &[type, n] : count) {
    const ElementKind k = element_kind(type);
    if (k.dim < 0)
      throw MeshError(kFileKey, file + ": gmsh element type " + std::to_string(type) +
                                    " is not one deal.II's reader takes (linear quadrilaterals, hexahedra)");
    dim = std::max(dim, k.dim);
  }
  if (dim < 2)
    throw MeshError(kFileKey, file + ": no 2D or 3D cells (save the physical surfaces or volumes)");
  for (const auto &[type, n] : count) {
    const ElementKind k = element_kind(type);
    if (k.dim == dim && !k.linear)
      throw MeshError(kFileKey,
                      file + ": " + std::to_string(n) + " " + k.name +
                          " cells; write the mesh with first-order elements (Mesh.ElementOrder = 1; "
                          "structure.mesh.degree sets the finite-element degree)");
    if (k.dim == dim && !k.hypercube)
      throw MeshError(kFileKey, file + ": " + std::to_string(n) + " " + k.name +
                                    " cells; the distributed mesh takes conforming quadrilaterals (2D) or "
                                    "hexahedra (3D) only: recombine them in gmsh (Mesh.RecombineAll = 1, "
                                    "Mesh.SubdivisionAlgorithm = 1 in 2D or 2 in 3D, or transfinite meshes)");
  }
  return dim;
}

template <int dim>
void read_mesh_file(const std::string &file, Triangulation<dim> &tria) {
  std::ifstream in(file);
  if (!in) throw MeshError(kFileKey, file + ": cannot be read (no such file, or not readable)");
  GridIn<dim> grid_in;
  grid_in.attach_triangulation(tria);
  try {
    grid_in.read_msh(in);
  } catch (const std::exception &e) {
    throw MeshError(kFileKey, file + ": deal.II's GridIn could not read it (" + short_what(e) +
                                  "); the mesh must be conforming linear quadrilaterals (2D) or hexahedra "
                                  "(3D), gmsh ASCII format 1, 2 or 4");
  }
  if (tria.n_active_cells() == 0) throw MeshError(kFileKey, file + ": no cells");
  if (!tria.all_reference_cells_are_hyper_cube())
    throw MeshError(kFileKey, file +
                                  ": cells that are not quadrilaterals or hexahedra (triangles, tetrahedra, "
                                  "...); the distributed mesh takes conforming quadrilaterals or hexahedra "
                                  "only: recombine them in gmsh");
}

namespace {

using Vec3 = std::array<double, 3>;

template <int dim>
Vec3 to3(const Point<dim> &p) {
  Vec3 v{0, 0, 0};
  for (unsigned d = 0; d < dim; ++d) v[d] = p[d];
  return v;
}
double dot(const Vec3 &a, const Vec3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec3 &a) { return std::sqrt(dot(a, a)); }
Vec3 minus(const Vec3 &a, const Vec3 &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

struct Face {
  unsigned id = 0;
  std::vector<unsigned> vertices;  // triangulation vertex indices
  Vec3 normal{};                   // unit, out of the domain
  double min_edge = 0;             // m
};

// The rank of a small symmetric positive semi-definite matrix (elimination with diagonal pivoting).
int rank_of(std::vector<std::vector<double>> a) {
  const std::size_t n = a.size();
  double scale = 0;
  for (std::size_t i = 0; i < n; ++i) scale = std::max(scale, a[i][i]);
  int rank = 0;
  std::vector<bool> used(n, false);
  for (std::size_t step = 0; step < n; ++step) {
    std::size_t p = n;
    for (std::size_t i = 0; i < n; ++i)
      if (!used[i] && (p == n || a[i][i] > a[p][p])) p = i;
    if (!(a[p][p] > 1e-10 * scale)) break;
    ++rank;
    used[p] = true;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        if (!used[i] && !used[j]) a[i][j] -= a[i][p] * a[p][j] / a[p][p];
  }
  return rank;
}

}  // namespace

template <int dim>
MeshFileInfo inspect_mesh(const StructureConfig &config, const Triangulation<dim> &tria) {
  const FileMesh &fm = config.file_mesh;
  MeshFileInfo info;
  info.dimension = dim;
  info.cells = tria.n_active_cells();
  info.vertices = tria.n_used_vertices();
  const auto box = GridTools::compute_bounding_box(tria);
  info.size = box.get_boundary_points().first.distance(box.get_boundary_points().second);
  const double tol = 1e-9 * info.size;
  const std::vector<Point<dim>> &vertices = tria.get_vertices();

  // Boundary faces with their outward normals and shortest edges.
  std::vector<Face> faces;
  std::set<unsigned> ids;
  for (const auto &cell : tria.active_cell_iterators())
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      const auto face = cell->face(f);
      Face fc;
      fc.id = face->boundary_id();
      ids.insert(fc.id);
      for (const auto v : face->vertex_indices()) fc.vertices.push_back(face->vertex_index(v));
      Vec3 n{0, 0, 0};
      if constexpr (dim == 2) {
        const Vec3 t = minus(to3(face->vertex(1)), to3(face->vertex(0)));
        n = {t[1], -t[0], 0};
        fc.min_edge = norm(t);
      } else {
        const Vec3 d1 = minus(to3(face->vertex(3)), to3(face->vertex(0)));
        const Vec3 d2 = minus(to3(face->vertex(2)), to3(face->vertex(1)));
        n = {d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2], d1[0] * d2[1] - d1[1] * d2[0]};
        fc.min_edge = HUGE_VAL;
        for (const auto &[i, j] : {std::pair{0, 1}, std::pair{1, 3}, std::pair{3, 2}, std::pair{2, 0}})
          fc.min_edge = std::min(fc.min_edge, norm(minus(to3(face->vertex(i)), to3(face->vertex(j)))));
      }
      const double length = norm(n);
      for (auto &x : n) x /= length;
      if (dot(n, minus(to3(face->center()), to3(cell->center()))) < 0)
        for (auto &x : n) x = -x;
      fc.normal = n;
      faces.push_back(fc);
    }
  info.boundary_ids.assign(ids.begin(), ids.end());

  // Roles: each named id once, on the mesh; each mesh id named.
  std::map<unsigned, std::size_t> role_of;  // id -> index into fm.boundaries
  for (std::size_t i = 0; i < fm.boundaries.size(); ++i) {
    const auto &[id, role] = fm.boundaries[i];
    const auto seen = role_of.find(id);
    if (seen != role_of.end())
      throw MeshError(boundaries_key(role), "boundary id " + std::to_string(id) + " has two roles (" +
                                                to_string(fm.boundaries[seen->second].second) + " and " +
                                                to_string(role) + ")");
    if (!ids.count(id))
      throw MeshError(boundaries_key(role), "boundary id " + std::to_string(id) +
                                                " is not on the mesh (its faces carry: " + id_list(ids) +
                                                ")");
    role_of[id] = i;
  }
  for (const unsigned id : ids)
    if (!role_of.count(id))
      throw MeshError("file_mesh.boundaries",
                      "the mesh has boundary faces with id " + std::to_string(id) +
                          (id == 0 ? " (faces in no gmsh physical group)" : "") +
                          " that no role names; give it one: excavation, far_field, fixed or roller");
  auto has = [&](BoundaryRole r) {
    return std::any_of(fm.boundaries.begin(), fm.boundaries.end(),
                       [&](const auto &b) { return b.second == r; });
  };
  if (!has(BoundaryRole::Excavation))
    throw MeshError(boundaries_key(BoundaryRole::Excavation),
                    "no excavation boundary: name the boundary ids of the opening's wall");

  // Rollers: every face of an id normal to the same axis.
  info.roller_axis.assign(fm.boundaries.size(), -1);
  for (std::size_t i = 0; i < fm.boundaries.size(); ++i) {
    if (fm.boundaries[i].second != BoundaryRole::Roller) continue;
    const unsigned id = fm.boundaries[i].first;
    int axis = -1;
    for (const Face &f : faces) {
      if (f.id != id) continue;
      int k = 0;
      for (int d = 1; d < 3; ++d)
        if (std::abs(f.normal[d]) > std::abs(f.normal[k])) k = d;
      if (std::abs(f.normal[k]) < 1 - 1e-6)
        throw MeshError(boundaries_key(BoundaryRole::Roller),
                        "boundary id " + std::to_string(id) + " has a face with normal " +
                            coordinates(f.normal, dim) +
                            ", not along x, y or z; a roller holds u . n = 0 on planes normal to an axis "
                            "(use fixed, or a far_field traction, there)");
      if (axis >= 0 && k != axis)
        throw MeshError(boundaries_key(BoundaryRole::Roller),
                        "boundary id " + std::to_string(id) + " has faces normal to " +
                            std::string(1, "xyz"[axis]) + " and to " + std::string(1, "xyz"[k]) +
                            "; give each plane its own id");
      axis = k;
    }
    info.roller_axis[i] = axis;
  }

  const StressTensor &s0 = config.in_situ;
  const bool fixed = has(BoundaryRole::Fixed), roller = has(BoundaryRole::Roller);
  if (fixed || roller) {
    // The constrained (vertex, component) pairs must leave no rigid-body mode free: the Gram matrix of
    // the modes over them has full rank.
    std::set<std::pair<unsigned, int>> held;
    for (const Face &f : faces) {
      const std::size_t i = role_of.at(f.id);
      const BoundaryRole r = fm.boundaries[i].second;
      for (const unsigned v : f.vertices) {
        if (r == BoundaryRole::Fixed)
          for (int c = 0; c < 3; ++c) held.insert({v, c});
        else if (r == BoundaryRole::Roller)
          held.insert({v, info.roller_axis[i]});
      }
    }
    if (dim == 2 && !fixed) {
      // The section's translation along the axis: u_z = 0 at the first roller vertex. It carries no
      // load when the in-situ stress has no antiplane shear (then u_z = 0 by the z -> -z symmetry).
      if (s0.xz != 0 || s0.yz != 0)
        throw MeshError("file_mesh.boundaries",
                        "the in-situ stress has antiplane shears (xz, yz) and no boundary is fixed: rollers "
                        "leave the section free to slide along its axis; name a fixed boundary");
      // Lowest x, then y: a choice that does not depend on the order of the file's vertices.
      unsigned first = held.begin()->first;
      for (const auto &[v, c] : held) {
        const Point<dim> &p = vertices[v], &q = vertices[first];
        if (p[0] < q[0] - tol || (std::abs(p[0] - q[0]) <= tol && p[1] < q[1])) first = v;
      }
      info.pin_z = true;
      info.pin = to3(vertices[first]);
      held.insert({first, 2});
    }
    const Vec3 centre = to3(box.center());
    const int n_modes = dim == 2 ? 4 : 6;
    std::vector<std::vector<double>> gram(n_modes, std::vector<double>(n_modes, 0));
    for (const auto &[v, c] : held) {
      Vec3 p = minus(to3(vertices[v]), centre);
      for (auto &x : p) x /= info.size;
      // Mode values of component c: translations x, y, z; rotation about z; (3D) about x and y.
      std::vector<double> m(n_modes, 0);
      m[c] = 1;
      const Vec3 rz{-p[1], p[0], 0}, rx{0, -p[2], p[1]}, ry{p[2], 0, -p[0]};
      m[3] = rz[c];
      if (n_modes == 6) m[4] = rx[c], m[5] = ry[c];
      for (int a = 0; a < n_modes; ++a)
        for (int b = 0; b < n_modes; ++b) gram[a][b] += m[a] * m[b];
    }
    if (rank_of(gram) < n_modes) {
      static const char *names[6] = {"translation along x", "translation along y", "translation along z",
                                     "rotation about z",    "rotation about x",    "rotation about y"};
      std::string free;
      for (int a = 0; a < n_modes; ++a)
        if (gram[a][a] == 0) free += (free.empty() ? "" : ", ") + std::string(names[a]);
      throw MeshError(
          "file_mesh.boundaries",
          "the fixed and roller boundaries leave a rigid-body mode free (" +
              (free.empty() ? std::string("a rotation") : free) +
              "); name more of them (rollers on planes normal to different axes, or a fixed one)");
    }
  } else {
    // Tractions only: the opening's point-symmetry constraints, where they apply (a 2D mesh symmetric
    // under p -> -p with far-field vertices on both axes at the same distance).
    const std::string ask =
        "; name fixed or roller boundaries that hold the rigid-body modes (tractions alone leave them free)";
    if (dim == 3)
      throw MeshError("file_mesh.boundaries",
                      "a 3D mesh with only excavation and far_field boundaries" + ask);
    std::set<unsigned> boundary, far;
    for (const Face &f : faces)
      for (const unsigned v : f.vertices) {
        boundary.insert(v);
        if (fm.boundaries[role_of.at(f.id)].second == BoundaryRole::FarField) far.insert(v);
      }
    double R = 0;
    for (const unsigned v : far)
      if (std::abs(vertices[v][1]) <= tol) R = std::max(R, vertices[v][0]);
    const double sym_tol = 1e-7 * info.size;
    auto find = [&](const std::set<unsigned> &set, double x, double y) {
      for (const unsigned v : set)
        if (std::abs(vertices[v][0] - x) <= sym_tol && std::abs(vertices[v][1] - y) <= sym_tol) return true;
      return false;
    };
    bool symmetric = R > 0 && find(far, -R, 0) && find(far, 0, R) && find(far, 0, -R);
    // Every boundary vertex has its mirror through the origin (sorted by x, each looked up near -x).
    std::vector<std::pair<double, double>> xy;
    for (const unsigned v : boundary) xy.emplace_back(vertices[v][0], vertices[v][1]);
    std::sort(xy.begin(), xy.end());
    for (std::size_t i = 0; symmetric && i < xy.size(); ++i) {
      const double x = -xy[i].first, y = -xy[i].second;
      auto it = std::lower_bound(xy.begin(), xy.end(), std::pair{x - sym_tol, -HUGE_VAL});
      bool found = false;
      for (; it != xy.end() && it->first <= x + sym_tol && !found; ++it)
        found = std::abs(it->second - y) <= sym_tol;
      symmetric = found;
    }
    if (!symmetric)
      throw MeshError(
          "file_mesh.boundaries",
          "only tractions (excavation, far_field), and the mesh is not one the opening's "
          "point-symmetry constraints fit (symmetric about the origin, far-field vertices on the x "
          "and y axes at the same distance)" +
              ask);
    info.point_symmetric = true;
    info.axis_radius = R;
  }

  // Monitored points: the nearest excavation-boundary vertex, within 1% of its shortest excavation edge;
  // the normal out of the rock there (the mean of its excavation faces', in the plane of a roller through
  // the vertex).
  std::map<unsigned, double> edge;      // excavation vertex -> shortest edge there
  std::map<unsigned, Vec3> normal_sum;  // excavation vertex -> sum of its faces' normals
  std::map<unsigned, std::set<int>> on_roller;
  for (const Face &f : faces) {
    const std::size_t i = role_of.at(f.id);
    for (const unsigned v : f.vertices) {
      if (fm.boundaries[i].second == BoundaryRole::Excavation) {
        auto [it, fresh] = edge.emplace(v, f.min_edge);
        if (!fresh) it->second = std::min(it->second, f.min_edge);
        Vec3 &n = normal_sum[v];
        for (int d = 0; d < 3; ++d) n[d] += f.normal[d];
      } else if (fm.boundaries[i].second == BoundaryRole::Roller) {
        on_roller[v].insert(info.roller_axis[i]);
      }
    }
  }
  for (const MonitoredPoint &mp : fm.points) {
    const std::string key = "file_mesh.points." + mp.name;
    const Vec3 at{mp.x, mp.y, dim == 3 ? mp.z : 0.0};
    if (dim == 2 && mp.z != 0) throw MeshError(key, "a point of a 2D section has no z (give [x, y])");
    unsigned best = numbers::invalid_unsigned_int;
    double distance = HUGE_VAL;
    for (const auto &[v, h] : edge) {
      const double d = norm(minus(to3(vertices[v]), at));
      if (d < distance) distance = d, best = v;
    }
    const double allowed = 0.01 * edge.at(best);
    if (distance > allowed)
      throw MeshError(key, coordinates(at, dim) + " is " + number(distance) +
                               " m from the nearest vertex of the excavation boundary " +
                               coordinates(to3(vertices[best]), dim) +
                               "; a monitored point lies on a vertex of it, within 1% of the cells there (" +
                               number(allowed) + " m)");
    Vec3 n = normal_sum.at(best);
    if (on_roller.count(best))
      for (const int axis : on_roller.at(best)) n[axis] = 0;
    const double length = norm(n);
    if (length < 1e-9)
      throw MeshError(key,
                      "the excavation boundary has no normal at " + coordinates(to3(vertices[best]), dim));
    for (auto &x : n) x /= length;
    info.points.push_back({to3(vertices[best]), n, distance});
  }
  return info;
}

MeshFileInfo check_mesh_file(const StructureConfig &config) {
  const std::string &file = config.file_mesh.file;
  if (mesh_file_dimension(file) == 2) {
    Triangulation<2> tria;
    read_mesh_file(file, tria);
    return inspect_mesh(config, tria);
  }
  Triangulation<3> tria;
  read_mesh_file(file, tria);
  return inspect_mesh(config, tria);
}

template void read_mesh_file(const std::string &, Triangulation<2> &);
template void read_mesh_file(const std::string &, Triangulation<3> &);
template MeshFileInfo inspect_mesh(const StructureConfig &, const Triangulation<2> &);
template MeshFileInfo inspect_mesh(const StructureConfig &, const Triangulation<3> &);

}  // namespace rockcreep::fem
