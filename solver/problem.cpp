#include "malha/solver/problem.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "malha/solver/contact/obstacle_faces.hpp"
#include "malha/solver/discretization/geometry.hpp"
#include "malha/solver/discretization/operators.hpp"
#include "malha/solver/integrators/integrator.hpp"
#include "malha/solver/memory_limit.hpp"
#include "malha/solver/terms/hinge_bending.hpp"
#include "malha/topology/surface.hpp"

namespace malha {

namespace {

// Per-node fields arrive per layout point (grid node or file vertex): averaged onto DOFs.
Eigen::VectorXd dof_field(const std::vector<double>& field, const std::vector<std::uint32_t>& layout_dof, std::size_t num_dofs,
                          bool grid, const std::string& key) {
  if (field.size() != layout_dof.size())
    throw OptionError(key, "per_node has " + std::to_string(field.size()) + " values for " +
                               std::to_string(layout_dof.size()) + (grid ? " grid nodes" : " file vertices"));
  const auto n = static_cast<Eigen::Index>(num_dofs);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(n), count = Eigen::VectorXd::Zero(n);
  for (std::size_t k = 0; k < field.size(); ++k) {
    sum[layout_dof[k]] += field[k];
    count[layout_dof[k]] += 1;
  }
  return sum.cwiseQuotient(count.cwiseMax(1.0));
}

// Each quadrature row takes its corner's value (grids) or the mean over its triangle (meshes).
Eigen::VectorXd row_field(const Eigen::VectorXd& per_dof, const DifferenceOperators& ops, bool grid) {
  const std::size_t rows = ops.num_rows();
  Eigen::VectorXd out(static_cast<Eigen::Index>(rows));
  for (int q = 0; q < static_cast<int>(rows); ++q) {
    std::vector<int> cols{static_cast<int>(ops.row_dof[static_cast<std::size_t>(q)])};
    if (grid) {
      out[q] = per_dof[cols[0]];
      continue;
    }
    for (int d = 0; d < 2; ++d)
      for (RowSparseMatrix::InnerIterator it(ops.D[d], q); it; ++it) cols.push_back(static_cast<int>(it.col()));
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    double v = 0;
    for (int c : cols) v += per_dof[c];
    out[q] = v / static_cast<double>(cols.size());
  }
  return out;
}

Eigen::Vector3d v3(const std::array<double, 3>& a) { return Eigen::Vector3d(a[0], a[1], a[2]); }
Eigen::RowVector3d row3(const std::array<double, 3>& a) { return Eigen::RowVector3d(a[0], a[1], a[2]); }

Obstacle build_obstacle(const ObstacleOptions& o) {
  try {
    Obstacle ob = [&] {
      switch (o.shape) {
        case ObstacleShape::sphere: return Obstacle::sphere(v3(o.center), o.radius, o.contact, o.spacing);
        case ObstacleShape::box: return Obstacle::box(v3(o.center), v3(o.box_size), o.contact, o.spacing);
        case ObstacleShape::plane: return Obstacle::plane(v3(o.center), v3(o.normal), o.plane_size, o.contact, o.spacing);
        case ObstacleShape::mesh: break;
      }
      BuildOptions bo;
      bo.weld_tolerance = o.mesh_weld;
      const Surface surf = build_surface(o.mesh, bo);
      return Obstacle::mesh(surf.mesh, surf.positions, o.contact, o.spacing, o.vertices_only);
    }();
    if (!o.times.empty()) {
      std::vector<Eigen::Vector3d> offsets, rotations;
      for (const auto& d : o.offsets) offsets.push_back(v3(d));
      for (const auto& d : o.rotations) rotations.push_back(v3(d));
      ob.set_motion(o.times, offsets, rotations);
    }
    return ob;
  } catch (const InputError&) {
    throw;
  } catch (const OptionError&) {
    throw;
  } catch (const Error& e) {
    throw OptionError(o.key_path, e.what());
  }
}

// Memory a run needs, estimated before anything is allocated: measured peak resident memory per
// DOF of a grid sheet, operators, pattern, factorization and frames included (6.3, 6.1 and
// 5.7 KB at 128^2, 256^2, 512^2 with stretch only; 19, 16 and 15.4 KB with bending), taken at
// its largest, plus 50 MB for the program. A mesh's bending rows reach about 12 nodes where a
// grid's reach 9 (Morley's shared edge slopes): 20.7 KB per vertex was measured on the irregular
// sphere with the implicit scheme, so meshes take 22 KB.
double estimated_bytes(double dofs, bool bending, bool mesh) {
  return 5e7 + dofs * (bending ? (mesh ? 22e3 : 19.5e3) : 6.5e3);
}

void check_memory(double dofs, bool bending, bool mesh, const std::string& key) {
  double limit = 0;
  try {
    limit = memory_limit();
  } catch (const Error& e) {
    throw OptionError("", e.what());
  }
  const double need = estimated_bytes(dofs, bending, mesh);
  if (need > limit) {
    char msg[256];
    std::snprintf(msg, sizeof msg, "%.0f DOFs%s need about %.1f GB, more than the %.1f GB available", dofs,
                  bending ? " with bending" : "", need / 1e9, limit / 1e9);
    throw OptionError(key, std::string(msg) + " (set MALHA_MAX_MEMORY_BYTES to change the limit)");
  }
}

}  // namespace

State Problem::initial_state() const {
  State st{initial_positions.rows() ? initial_positions : rest,
           initial_velocities.rows() ? initial_velocities : Points::Zero(rest.rows(), 3), 0.0};
  for (const FixedPoint& p : fixed.points()) {
    st.R.row(p.dof) = p.path.at(0.0);
    st.V.row(p.dof).setZero();
  }
  return st;
}

double Problem::max_seam_gap(const Points& R) const {
  double gap = 0;
  for (const auto& [a, b] : seam_pairs) gap = std::max(gap, (R.row(a) - R.row(b)).norm());
  return gap;
}

PolygonSoup Problem::output_frame(const Points& R) const {
  PolygonSoup out = output_soup;
  for (std::size_t i = 0; i < output_dof.size(); ++i) out.positions.row(static_cast<Eigen::Index>(i)) = R.row(output_dof[i]);
  return out;
}

namespace {

// Self-contact keeps every two elements that share no node at least h apart, so the surface
// must start so: closer elements (a sheet folded tighter than h, a mesh finer than h) would
// be pushed apart at the first step.
SelfContactParameters checked_self_contact(const SelfContactParameters& c, const Problem& s) {
  if (!(c.thickness > 0 && std::isfinite(c.thickness))) throw OptionError("self_collision.thickness", "must be a length > 0");
  if (!(c.friction >= 0 && std::isfinite(c.friction))) throw OptionError("self_collision.friction", "must be >= 0");
  SurfaceElements elements = contact_elements(s.faces, s.num_dofs(), s.seam_pairs, s.obstacles);
  const auto nodes = static_cast<Eigen::Index>(elements.num_nodes());
  const SelfContact probe(std::move(elements), c, Eigen::VectorXd::Ones(nodes));
  // Where the run starts: fixed points where their paths do, mesh obstacles where theirs do.
  const State start = s.initial_state();
  const SelfContact::Closest near = probe.closest(with_contact_faces(start.R, s.obstacles, start.t), c.thickness);
  if (near.distance < c.thickness) {
    const auto name = [&](int i) { return probe.elements().node_name(near.pair.nodes[static_cast<std::size_t>(i)]); };
    const std::string pair = near.pair.kind == PairKind::point_triangle
                                 ? name(0) + " and the triangle of " + name(1) + ", " + name(2) + ", " + name(3)
                                 : "the edges of " + name(0) + ", " + name(1) + " and " + name(2) + ", " + name(3);
    char what[160];
    std::snprintf(what, sizeof what, "%g is more than the %g between two elements that share no node at the start (",
                  c.thickness, near.distance);
    throw OptionError("self_collision.thickness", what + pair + "): take a thickness below that");
  }
  return c;
}

// A closed obstacle's inside is never a place for a node (Obstacle::closed): a surface that
// starts there deeper than epsilon is beyond what the contact force pushes back, and its steps
// would spend every substep they may take on it. Refused, naming the deepest node.
void check_start_outside(const Problem& s, const std::vector<ObstacleOptions>& options) {
  const State start = s.initial_state();
  for (std::size_t k = 0; k < s.obstacles.size(); ++k) {
    const Obstacle& ob = s.obstacles[k];
    if (!ob.closed()) continue;
    double deepest = 0;
    Eigen::Index at = -1;
    for (Eigen::Index i = 0; i < start.R.rows(); ++i) {
      // A sphere's own implicit function is exact and cheaper than a search of its samples.
      const Eigen::Vector3d p = start.R.row(i).transpose();
      const std::optional<double> h = ob.implicit(p, start.t);
      const double d = h ? *h : ob.signed_distance(p, start.t);
      if (d < deepest) {
        deepest = d;
        at = i;
      }
    }
    const double epsilon = ob.parameters().epsilon;
    if (at < 0 || -deepest <= epsilon) continue;
    char what[320];
    std::snprintf(what, sizeof what,
                  "the surface starts inside this closed obstacle: DOF %ld at (%g, %g, %g) is %g deep, more than epsilon = "
                  "%g; move the surface or the obstacle",
                  static_cast<long>(at), start.R(at, 0), start.R(at, 1), start.R(at, 2), -deepest, epsilon);
    throw OptionError(options[k].key_path, what);
  }
}

// Each mesh face's texture coordinates, corner by corner in mesh.vertices(f) order, from the
// file's vt: the builder keeps the file's faces in order, possibly turned around or starting
// elsewhere, and the corners are matched through file_to_vertex.
std::vector<std::vector<Eigen::Vector2d>> mesh_texture_coordinates(const MeshSurfaceOptions& m, const Surface& surf) {
  const PolygonSoup& soup = m.soup;
  if (soup.corner_uv.size() != soup.face_vertices.size())
    throw OptionError("surface.parameters", "\"uv\" needs texture coordinates (vt) at the face corners, and " + m.file +
                                                " has none (\"intrinsic\" needs none)");
  if (surf.mesh.num_faces() != soup.num_faces())
    throw OptionError("surface.parameters", "\"uv\": building the mesh changed its faces, so they no longer match the file's vt");
  std::vector<std::vector<Eigen::Vector2d>> out(soup.num_faces());
  for (std::size_t f = 0; f < soup.num_faces(); ++f) {
    const std::vector<Vertex> vs = surf.mesh.vertices(Face(static_cast<std::uint32_t>(f)));
    const std::size_t start = soup.face_start[f];
    const std::string face = "face " + std::to_string(f + 1);
    for (std::size_t c = start; c < soup.face_start[f + 1]; ++c)
      if (soup.corner_uv[c] < 0)
        throw OptionError("surface.parameters", "\"uv\": " + face + " has a corner without texture coordinates (vt)");
    // The file's corners on the welded vertices; neighbours welded into one (a pole quad's two
    // pole corners) become one corner at the mean of their texture coordinates, as the mesh
    // builder makes one of them.
    std::vector<std::pair<std::uint32_t, std::vector<Eigen::Vector2d>>> corners;
    for (std::size_t c = start; c < soup.face_start[f + 1]; ++c) {
      const std::uint32_t v = surf.file_to_vertex[soup.face_vertices[c]];
      const Eigen::Vector2d t = soup.uv.row(soup.corner_uv[c]).transpose();
      if (!corners.empty() && corners.back().first == v) corners.back().second.push_back(t);
      else corners.push_back({v, {t}});
    }
    if (corners.size() > 1 && corners.front().first == corners.back().first) {
      corners.front().second.insert(corners.front().second.end(), corners.back().second.begin(), corners.back().second.end());
      corners.pop_back();
    }
    const std::size_t k = corners.size();
    if (vs.size() != k) throw OptionError("surface.parameters", "\"uv\": " + face + " changed while the mesh was built");
    auto mean = [](const std::vector<Eigen::Vector2d>& ts) {
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      for (const Eigen::Vector2d& t : ts) sum += t;
      return Eigen::Vector2d(sum / static_cast<double>(ts.size()));
    };
    bool matched = false;
    for (int dir : {1, -1})
      for (std::size_t r = 0; r < k && !matched; ++r) {
        auto corner = [&](std::size_t i) { return dir > 0 ? (r + i) % k : (r + k - i) % k; };
        bool all = true;
        for (std::size_t i = 0; i < k && all; ++i) all = corners[corner(i)].first == vs[i].idx();
        if (!all) continue;
        matched = true;
        for (std::size_t i = 0; i < k; ++i) out[f].push_back(mean(corners[corner(i)].second));
      }
    if (!matched) throw OptionError("surface.parameters", "\"uv\": " + face + " does not match the built mesh's");
  }
  return out;
}

// The clamps' nodes and every node they share a face with, held at rest, after the fixed
// points (a fixed point on a clamped node is refused: one of them would be ignored).
template <class Resolve>
void add_clamps(const std::vector<ProblemOptions::Clamp>& clamps, const Problem& s, const Resolve& resolve,
                std::vector<FixedPoint>& fixed) {
  if (clamps.empty()) return;
  const std::size_t n = static_cast<std::size_t>(s.rest.rows());
  std::vector<std::vector<std::uint32_t>> faces_of(n);
  for (std::uint32_t f = 0; f < s.faces.num_faces(); ++f)
    for (const std::uint32_t* v = s.faces.face_begin(f); v != s.faces.face_end(f); ++v) faces_of[*v].push_back(f);
  enum : char { free_node, fixed_point, clamped };
  std::vector<char> held(n, free_node);
  for (const FixedPoint& q : fixed) held[q.dof] = fixed_point;
  std::vector<std::uint32_t> named;
  for (const ProblemOptions::Clamp& c : clamps) {
    named.clear();
    if (c.row) {
      if (!s.grid) throw OptionError(c.at.key_path + ".row", "grid rows need a generated surface; name vertices");
      const GridSurface& g = *s.grid;
      if (*c.row >= g.node_rows)
        throw OptionError(c.at.key_path + ".row", std::to_string(*c.row) + " is outside the grid's " + std::to_string(g.node_rows) + " rows");
      for (int k = 0; k < g.node_cols; ++k) named.push_back(g.vertex(static_cast<int>(*c.row), k).idx());
    } else {
      named.push_back(resolve(c.at));
    }
    for (std::uint32_t v : named)
      for (std::uint32_t f : faces_of[v])
        for (const std::uint32_t* w = s.faces.face_begin(f); w != s.faces.face_end(f); ++w) {
          if (held[*w] == fixed_point)
            throw OptionError(c.at.key_path, "holds a vertex (" + std::to_string(*w) + ") that a fixed point already holds");
          if (held[*w] == clamped) continue;
          held[*w] = clamped;
          fixed.push_back({*w, Trajectory(s.rest.row(*w))});
        }
  }
}

}  // namespace

std::shared_ptr<const Problem> build_problem(const ProblemOptions& o) {
  auto p = std::make_shared<Problem>();
  Problem& s = *p;
  const MaterialOptions& mo = o.material;
  const bool bending = mo.constant_beta.has_value() || mo.xi[0] > 0 || mo.xi[1] > 0 || mo.xi[2] > 0 ||
                       std::any_of(mo.xi_per_node.begin(), mo.xi_per_node.end(), [](double x) { return x > 0; });
  std::vector<std::uint32_t> file_to_dof;
  std::vector<std::uint32_t> layout_dof;  // grid nodes or file vertices -> DOF
  DifferenceOperators ops;
  // Every surface bends by the grid's energy form on second differences (a mesh's from the
  // jumps of its first differences, in the vt frame or the edge frame), so that one xi is one
  // plate rigidity everywhere; the discrete-shell hinges only where a mesh's scene names them.
  const bool hinges = mo.bending == BendingForm::hinges;
  if (const GridSpec* spec = std::get_if<GridSpec>(&o.surface)) {
    // Closing rows and columns included: at most (rows + 1) x (cols + 1) nodes.
    check_memory(static_cast<double>(spec->rows + 1) * static_cast<double>(spec->cols + 1), bending, false, "surface");
    if (hinges) throw OptionError("material.bending", "hinges belong to imported meshes; a grid bends by \"energy\" or \"paper\"");
    try {
      s.grid = make_grid(*spec);
    } catch (const Error& e) {
      throw OptionError("surface", e.what());
    }
    const GridSurface& g = *s.grid;
    s.mesh = g.mesh;
    s.rest = g.positions;
    s.seam_pairs = g.seam_pairs;
    ops = grid_operators(g, bending);
    s.output_soup = g.soup;
    s.output_dof.resize(g.mesh.num_vertices());
    for (std::uint32_t v = 0; v < s.output_dof.size(); ++v) s.output_dof[v] = v;
    file_to_dof = s.output_dof;
    s.description = to_string(g.spec.kind) + " " + std::to_string(g.spec.rows) + "x" + std::to_string(g.spec.cols) + " " +
                    to_string(g.spec.seams);
    layout_dof = g.node_vertex;
  } else {
    const MeshSurfaceOptions& m = std::get<MeshSurfaceOptions>(o.surface);
    if (mo.constant_beta)
      throw OptionError("material.constant_beta", "needs a grid's second differences; imported meshes bend by xi");
    if (bending && mo.bending == BendingForm::paper)
      throw OptionError("material.bending", "the paper's bending belongs to grids; use \"energy\" (the grid's energy form) or "
                                            "\"hinges\" on meshes");
    if (hinges && (mo.xi[0] != mo.xi[1] || mo.xi[1] != mo.xi[2]))
      throw OptionError("material.xi", "hinges bend isotropically: give one xi for all components, or use \"bending\": \"energy\"");
    if ((mo.xi[0] != mo.xi[1] || mo.xi[1] != mo.xi[2]) && m.parameters != MeshParameters::uv)
      throw OptionError("material.xi", "an imported mesh with \"parameters\": \"intrinsic\" has no parameter directions: give one xi "
                                       "for all components, or use \"uv\" (its texture coordinates)");
    if ((mo.xi[0] != mo.xi[1] || mo.xi[1] != mo.xi[2]) && !mo.xi_per_node.empty())
      throw OptionError("material.xi", "per-node xi is isotropic: give one xi for all components with it");
    check_memory(static_cast<double>(m.soup.num_vertices()), bending, true, "surface");
    BuildOptions bo;
    bo.weld_tolerance = m.weld;
    Surface surf;
    try {
      // Topology the solver cannot take (not orientable, degenerate triangles) is the mesh's fault.
      surf = build_surface(m.soup, bo);
      if (m.parameters == MeshParameters::uv) {
        const std::vector<std::vector<Eigen::Vector2d>> face_uv = mesh_texture_coordinates(m, surf);
        ops = mesh_operators(surf.mesh, surf.positions, &face_uv, bending && !hinges);
      } else {
        ops = mesh_operators(surf.mesh, surf.positions, nullptr, bending && !hinges);
      }
    } catch (const InputError&) {
      throw;
    } catch (const Error& e) {
      throw InputError(m.file, 0, e.what());
    }
    s.mesh = std::move(surf.mesh);
    s.rest = std::move(surf.positions);
    s.seam_pairs = std::move(surf.seam_pairs);
    s.output_soup = m.soup;
    s.output_dof = surf.file_to_vertex;
    file_to_dof = surf.file_to_vertex;
    layout_dof = surf.file_to_vertex;
    s.description = "mesh " + m.file + " (" + std::to_string(s.mesh.num_vertices()) + " vertices)";
  }
  s.closed = s.mesh.boundary_loops().empty();
  s.faces = face_list(s.mesh);
  // Imported closed surfaces face outward whatever their file says (generated ones already do),
  // so that a positive pressure inflates and normals point away from the inside.
  if (!s.grid) s.reoriented_components = orient_outward(s.mesh, s.rest, s.faces);
  const std::size_t rows = ops.num_rows(), n = s.mesh.num_vertices();
  const bool grid = s.grid.has_value();

  Material mat;
  mat.eta.resize(static_cast<Eigen::Index>(rows), 3);
  mat.xi.resize(static_cast<Eigen::Index>(rows), 3);
  for (int k = 0; k < 3; ++k) {
    mat.eta.col(k).setConstant(mo.eta[static_cast<std::size_t>(k)]);
    mat.xi.col(k).setConstant(mo.xi[static_cast<std::size_t>(k)]);
  }
  if (!mo.eta_per_node.empty())
    mat.eta.colwise() = row_field(dof_field(mo.eta_per_node, layout_dof, n, grid, "material.eta"), ops, grid);
  if (!mo.xi_per_node.empty())
    mat.xi.colwise() = row_field(dof_field(mo.xi_per_node, layout_dof, n, grid, "material.xi"), ops, grid);
  mat.constant_beta = mo.constant_beta;
  mat.tension_field = mo.compression == Compression::tension_field;
  mat.bending = hinges ? BendingForm::energy : mo.bending;
  const bool uv = !grid && std::get<MeshSurfaceOptions>(o.surface).parameters == MeshParameters::uv;
  if (!grid && !uv && (mo.eta[0] != mo.eta[1] || mo.eta[1] != mo.eta[2]))
    throw OptionError("material.eta", "an imported mesh with \"parameters\": \"intrinsic\" has no parameter directions: give one eta "
                                      "for all components, or use \"uv\" (its texture coordinates)");
  s.mass_lumping = mo.mass_lumping;
  const Eigen::VectorXd density = mo.density_per_node.empty()
                                      ? Eigen::VectorXd::Constant(static_cast<Eigen::Index>(n), mo.density)
                                      : dof_field(mo.density_per_node, layout_dof, n, grid, "material.density");
  const Eigen::VectorXd damping = mo.damping_per_node.empty()
                                      ? Eigen::VectorXd::Constant(static_cast<Eigen::Index>(n), mo.damping)
                                      : dof_field(mo.damping_per_node, layout_dof, n, grid, "material.damping");
  // Lumped on the parameter-space weights (the paper's sums) before the physical metric turns
  // them into rest areas.
  s.mass = lump(density, mo.mass_lumping, ops, s.faces, s.rest);
  s.damping = lump(damping, mo.mass_lumping, ops, s.faces, s.rest);
  // Meshes are differentiated in orthonormal frames of their rest triangles already.
  if (grid && mo.metric == Metric::physical) to_rest_frame(ops, s.rest);
  // A mesh whose scene names hinges bends at its edges' hinges.
  std::unique_ptr<ElasticTerm> mesh_bending;
  if (!grid && bending && hinges) {
    const Eigen::VectorXd xi = mo.xi_per_node.empty() ? Eigen::VectorXd::Constant(static_cast<Eigen::Index>(n), mo.xi[0])
                                                      : dof_field(mo.xi_per_node, layout_dof, n, grid, "material.xi");
    mesh_bending = std::make_unique<HingeBendingTerm>(s.faces, s.rest, xi);
    mat.xi.setZero();
  }
  auto elastic = std::make_shared<ElasticModel>(std::move(ops), std::move(mat), s.rest, s.faces, std::move(mesh_bending));
  s.elastic = elastic;

  // The DOF a reference names.
  auto resolve = [&](const NodeRef& ref) -> std::uint32_t {
    switch (ref.by) {
      case NodeRef::By::node: {
        if (!grid) throw OptionError(ref.key_path + ".node", "grid indices need a generated surface; use 'vertex' or 'nearest'");
        const GridSurface& g = *s.grid;
        if (ref.m < 0 || ref.n < 0 || ref.m >= g.node_rows || ref.n >= g.node_cols)
          throw OptionError(ref.key_path + ".node", "[" + std::to_string(ref.m) + ", " + std::to_string(ref.n) +
                                                        "] is outside the " + std::to_string(g.node_rows) + " x " +
                                                        std::to_string(g.node_cols) + " node grid");
        return g.vertex(static_cast<int>(ref.m), static_cast<int>(ref.n)).idx();
      }
      case NodeRef::By::vertex:
        if (ref.vertex < 0 || static_cast<std::size_t>(ref.vertex) >= file_to_dof.size())
          throw OptionError(ref.key_path + ".vertex", std::to_string(ref.vertex) + " is not a vertex (there are " +
                                                          std::to_string(file_to_dof.size()) + ")");
        return file_to_dof[static_cast<std::size_t>(ref.vertex)];
      case NodeRef::By::nearest: {
        Eigen::Index best = 0;
        (s.rest.rowwise() - row3(ref.near)).rowwise().squaredNorm().minCoeff(&best);
        return static_cast<std::uint32_t>(best);
      }
    }
    return 0;
  };

  s.gravity = row3(o.gravity);
  s.loads.add(std::make_unique<GravityTerm>(s.mass, s.gravity));
  if (o.pressure != 0) {
    if (!s.closed) throw OptionError("pressure", "a uniform pressure needs a closed surface");
    s.loads.add(std::make_unique<PressureTerm>(o.pressure, s.faces));
  }
  if (!o.forces.empty()) {
    std::vector<std::pair<std::uint32_t, Eigen::RowVector3d>> nodal;
    for (const ForceOptions& f : o.forces) nodal.emplace_back(resolve(f.at), row3(f.force));
    s.loads.add(std::make_unique<NodalForcesTerm>(std::move(nodal)));
  }

  std::vector<FixedPoint> fixed;
  for (const FixedOptions& f : o.fixed) {
    const std::uint32_t dof = resolve(f.at);
    for (const FixedPoint& q : fixed)
      if (q.dof == dof) throw OptionError(f.at.key_path, "holds the same vertex as an earlier fixed point");
    const Eigen::RowVector3d r0 = s.rest.row(dof);
    if (f.times.empty()) {
      fixed.push_back({dof, Trajectory(r0)});
    } else {
      std::vector<Eigen::RowVector3d> pos;
      for (const auto& d : f.offsets) pos.push_back(r0 + row3(d));
      try {
        fixed.push_back({dof, Trajectory(f.times, pos)});
      } catch (const Error& e) {
        throw OptionError(f.at.key_path + ".path", e.what());
      }
    }
  }
  add_clamps(o.clamps, s, resolve, fixed);
  s.fixed = FixedPoints(std::move(fixed), n);
  for (const ObstacleOptions& ob : o.obstacles) s.obstacles.push_back(build_obstacle(ob));
  set_initial_conditions(o.initial, layout_dof, s);
  check_start_outside(s, o.obstacles);
  if (o.self_contact) s.self_contact = checked_self_contact(*o.self_contact, s);
  if (o.max_substeps < 1) throw OptionError("max_substeps", "must be >= 1");
  s.max_substeps = o.max_substeps;
  if (o.max_step_iterations < 1) throw OptionError("max_step_iterations", "must be >= 1");
  s.max_step_iterations = o.max_step_iterations;

  IntegratorOptions& io = s.integrator;
  io.kind = o.integrator;
  io.time_scheme = o.time_scheme;
  io.dt = o.dt;
  if (!(o.linear_tolerance >= 0 && o.linear_tolerance < 1)) throw OptionError("linear_tolerance", "must be in [0, 1)");
  if (!(o.step_tolerance > 0 && o.step_tolerance < 1)) throw OptionError("step_tolerance", "must be in (0, 1)");
  io.linear_tolerance = o.linear_tolerance;
  io.step_tolerance = o.step_tolerance;
  if (!(o.solver_error_per_second >= 0 && std::isfinite(o.solver_error_per_second)))
    throw OptionError("solver_error_per_second", "must be a finite number >= 0");
  io.solver_error_per_second = o.solver_error_per_second;
  io.initial_hessian = o.initial_hessian;
  io.constraints = o.constraints;
  // Automatic choice, from apps/bench/bench_step.cpp: CHOLMOD's simplicial LDL^T is fastest
  // for the 9-point stretch stencil at every size measured (16^2 to 256^2); bending's 25-point
  // stencil makes supernodes big enough for the supernodal LL^T to win from 128^2 on (at 64^2
  // the two traded places between runs). The paper's rows make the matrix unsymmetric: LU.
  // Newton's matrix (the implicit integrator, quasi-Newton's Newton initial Hessian) has 3 x 3
  // blocks, 3 n unknowns and 9 times the entries: supernodal from about 1000 DOFs (the 64^2
  // stiff sheet's block Hessian: 94 ms against simplicial's 277 ms per factorization).
  const bool blocks = io.kind == IntegratorKind::implicit ||
                      (io.kind == IntegratorKind::quasi_newton && io.initial_hessian == InitialHessian::newton);
  if (o.solver) io.solver = *o.solver;
  else if (io.constraints == ConstraintMethod::paper_rows) io.solver = LinearSolverKind::umfpack;
  else if (blocks) io.solver = n >= 1024 ? LinearSolverKind::cholmod_supernodal : LinearSolverKind::cholmod_simplicial;
  else io.solver = elastic->has_bending() && n >= 16384 ? LinearSolverKind::cholmod_supernodal : LinearSolverKind::cholmod_simplicial;
  if (const std::optional<OptionRefusal> r = integrator_refusal(s, io)) throw OptionError(r->key, r->what);
  // What every integrator checks again, refused here, before anyone acts on the problem.
  if (s.fixed.size() >= n) throw OptionError("fixed", "every vertex is fixed: nothing to simulate");
  if (!(s.mass.minCoeff() > 0)) throw OptionError("surface", "a vertex has no area to carry mass (isolated vertex?)");
  return p;
}

}  // namespace malha
