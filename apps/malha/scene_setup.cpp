#include "apps/malha/scene_setup.hpp"

#include <algorithm>
#include <filesystem>

#include "io/mesh_io.hpp"
#include "solver/operators.hpp"

namespace malha::app {

namespace {

[[noreturn]] void fail(const io::Scene& sc, const std::string& where, const std::string& what) {
  throw InputError(sc.file, 0, where + ": " + what);
}

// The DOF a scene reference names.
std::uint32_t resolve(const SimulationSetup& s, const io::NodeRef& ref, const std::vector<std::uint32_t>& file_to_dof) {
  const io::Scene& sc = s.scene;
  switch (ref.by) {
    case io::NodeRef::By::node: {
      if (!s.grid) fail(sc, ref.key_path + ".node", "grid indices need a generated surface; use 'vertex' or 'nearest'");
      const GridSurface& g = *s.grid;
      if (!g.in_grid(ref.m, ref.n))
        fail(sc, ref.key_path + ".node", "[" + std::to_string(ref.m) + ", " + std::to_string(ref.n) +
                                             "] is outside the " + std::to_string(g.node_rows) + " x " +
                                             std::to_string(g.node_cols) + " node grid");
      return g.vertex(ref.m, ref.n).idx();
    }
    case io::NodeRef::By::vertex:
      if (ref.vertex < 0 || static_cast<std::size_t>(ref.vertex) >= file_to_dof.size())
        fail(sc, ref.key_path + ".vertex", std::to_string(ref.vertex) + " is not a vertex (there are " +
                                               std::to_string(file_to_dof.size()) + ")");
      return file_to_dof[static_cast<std::size_t>(ref.vertex)];
    case io::NodeRef::By::nearest: {
      const Eigen::RowVector3d p(ref.near[0], ref.near[1], ref.near[2]);
      Eigen::Index best = 0;
      (s.rest.rowwise() - p).rowwise().squaredNorm().minCoeff(&best);
      return static_cast<std::uint32_t>(best);
    }
  }
  return 0;
}

// Points of the layout (grid nodes, file vertices) that coincide at rest but belong to
// different DOFs: Terzopoulos's unwelded seams, or an imported mesh left unwelded.
std::vector<std::pair<std::uint32_t, std::uint32_t>> coincident_dof_pairs(const Points& rest,
                                                                        const std::vector<std::uint32_t>& layout_dof) {
  PolygonSoup pts;
  pts.positions.resize(static_cast<Eigen::Index>(layout_dof.size()), 3);
  for (std::size_t k = 0; k < layout_dof.size(); ++k) pts.positions.row(static_cast<Eigen::Index>(k)) = rest.row(layout_dof[k]);
  const WeldResult w = weld_vertices(pts, 1e-3 * default_weld_tolerance(pts.positions));  // 1e-9 of the size
  std::vector<long> first(w.soup.num_vertices(), -1);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::size_t k = 0; k < layout_dof.size(); ++k) {
    long& f = first[w.file_to_vertex[k]];
    if (f < 0) f = static_cast<long>(layout_dof[k]);
    else if (static_cast<std::uint32_t>(f) != layout_dof[k]) pairs.emplace_back(static_cast<std::uint32_t>(f), layout_dof[k]);
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

Obstacle build_obstacle(const io::Scene& sc, const io::ObstacleSpec& o) {
  ContactParameters p;
  p.epsilon = o.epsilon;
  p.strength = o.strength;
  p.decay = o.decay;
  p.friction = o.friction;
  p.force = o.force == "samples" ? ContactForce::samples : ContactForce::terzopoulos;
  auto v3 = [](const std::array<double, 3>& a) { return Eigen::Vector3d(a[0], a[1], a[2]); };
  try {
    Obstacle ob = [&] {
      if (o.kind == "sphere") return Obstacle::sphere(v3(o.center), o.radius, p, o.spacing);
      if (o.kind == "box") return Obstacle::box(v3(o.center), v3(o.box_size), p, o.spacing);
      if (o.kind == "plane") return Obstacle::plane(v3(o.center), v3(o.normal), o.plane_size, p, o.spacing);
      std::filesystem::path mp(o.mesh_path);
      if (mp.is_relative()) mp = std::filesystem::path(sc.file).parent_path() / mp;
      BuildOptions bo;
      bo.weld_tolerance = o.mesh_weld;
      const Surface surf = build_surface(io::read_mesh(mp.string()), bo);
      return Obstacle::mesh(surf.mesh, surf.positions, p, o.spacing, o.vertices_only);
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
  } catch (const Error& e) {
    fail(sc, o.key_path, e.what());
  }
}

}  // namespace

State initial_state(const SimulationSetup& s) {
  State st{s.rest, Points::Zero(s.rest.rows(), 3), 0.0};
  const Eigen::RowVector3d v0(s.scene.initial_velocity[0], s.scene.initial_velocity[1], s.scene.initial_velocity[2]);
  st.V.rowwise() = v0;
  for (const FixedPoint& p : s.fixed.points()) {
    st.R.row(p.dof) = p.path.at(0.0);
    st.V.row(p.dof).setZero();
  }
  return st;
}

Simulation make_simulation(const SimulationSetup& s) {
  return Simulation(*s.model, s.mass, s.damping, s.fixed, s.options, s.forces, s.faces, s.collisions);
}

SimulationSetup build_simulation(const io::Scene& scene) {
  SimulationSetup s;
  s.scene = scene;
  const io::Scene& sc = s.scene;
  const bool bending = sc.constant_beta.has_value() || sc.xi[0] > 0 || sc.xi[1] > 0 || sc.xi[2] > 0 ||
                       std::any_of(sc.xi_field.begin(), sc.xi_field.end(), [](double x) { return x > 0; });
  std::vector<std::uint32_t> file_to_dof;
  std::vector<std::uint32_t> layout_dof;  // grid nodes or file vertices -> DOF
  DifferenceOperators ops;
  if (sc.grid) {
    try {
      s.grid = make_grid(*sc.grid);
    } catch (const Error& e) {
      fail(sc, "surface", e.what());
    }
    const GridSurface& g = *s.grid;
    s.mesh = g.mesh;
    s.rest = g.positions;
    ops = grid_operators(g, bending);
    s.output_soup = g.soup;
    s.output_dof.resize(g.mesh.num_vertices());
    for (std::uint32_t v = 0; v < s.output_dof.size(); ++v) s.output_dof[v] = v;
    file_to_dof = s.output_dof;
    s.surface_description = to_string(g.spec.kind) + " " + std::to_string(g.spec.rows) + "x" +
                            std::to_string(g.spec.cols) + " " + to_string(g.spec.seams);
    layout_dof = g.node_vertex;
  } else {
    std::filesystem::path mp(sc.mesh_path);
    if (mp.is_relative()) mp = std::filesystem::path(sc.file).parent_path() / mp;
    const PolygonSoup soup = io::read_mesh(mp.string());
    if (bending)
      fail(sc, "material", "bending (xi or constant_beta) is not available on imported meshes yet; use a generated surface");
    BuildOptions bo;
    bo.weld_tolerance = sc.mesh_weld;
    Surface surf;
    try {
      // Topology the solver cannot take (not orientable, degenerate triangles) is the mesh's fault.
      surf = build_surface(soup, bo);
      ops = mesh_operators(surf.mesh, surf.positions);
    } catch (const Error& e) {
      throw InputError(mp.string(), 0, e.what());
    }
    s.mesh = std::move(surf.mesh);
    s.rest = std::move(surf.positions);
    s.output_soup = soup;
    s.output_dof = surf.file_to_vertex;
    file_to_dof = surf.file_to_vertex;
    layout_dof = surf.file_to_vertex;
    s.surface_description = "mesh " + mp.string() + " (" + std::to_string(s.mesh.num_vertices()) + " vertices)";
  }
  s.seam_pairs = coincident_dof_pairs(s.rest, layout_dof);
  s.closed = s.mesh.boundary_loops().empty();
  s.faces = face_list(s.mesh);
  const std::size_t rows = ops.num_rows();
  const auto n = static_cast<Eigen::Index>(s.mesh.num_vertices());
  // Per-node fields arrive per layout point (grid node or file vertex): average them onto DOFs,
  // then give each quadrature row its corner's value (grids) or the mean over its triangle
  // (meshes).
  auto dof_field = [&](const std::vector<double>& field, const char* key) {
    if (field.size() != layout_dof.size())
      fail(sc, std::string("material.") + key, "per_node has " + std::to_string(field.size()) + " values for " +
                                                   std::to_string(layout_dof.size()) + (sc.grid ? " grid nodes" : " file vertices"));
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(n), count = Eigen::VectorXd::Zero(n);
    for (std::size_t k = 0; k < field.size(); ++k) {
      sum[layout_dof[k]] += field[k];
      count[layout_dof[k]] += 1;
    }
    return Eigen::VectorXd(sum.cwiseQuotient(count.cwiseMax(1.0)));
  };
  auto row_field = [&](const Eigen::VectorXd& per_dof) {
    Eigen::VectorXd out(static_cast<Eigen::Index>(rows));
    for (int q = 0; q < static_cast<int>(rows); ++q) {
      std::vector<int> cols{static_cast<int>(ops.row_dof[static_cast<std::size_t>(q)])};
      if (sc.grid) {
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
  };
  Material mat;
  mat.eta.resize(static_cast<Eigen::Index>(rows), 3);
  mat.xi.resize(static_cast<Eigen::Index>(rows), 3);
  for (int k = 0; k < 3; ++k) {
    mat.eta.col(k).setConstant(sc.eta[static_cast<std::size_t>(k)]);
    mat.xi.col(k).setConstant(sc.xi[static_cast<std::size_t>(k)]);
  }
  if (!sc.eta_field.empty()) mat.eta.colwise() = row_field(dof_field(sc.eta_field, "eta"));
  if (!sc.xi_field.empty()) mat.xi.colwise() = row_field(dof_field(sc.xi_field, "xi"));
  mat.constant_beta = sc.constant_beta;
  mat.tension_field = sc.compression == "tension_field";
  if (!sc.grid && (sc.eta[0] != sc.eta[1] || sc.eta[1] != sc.eta[2]))
    fail(sc, "material.eta", "imported meshes have no parameter directions: give one eta for all components");
  const MassLumping lumping = sc.mass_lumping == "area" ? MassLumping::area : MassLumping::parameter;
  s.model = std::make_unique<ElasticModel>(std::move(ops), std::move(mat), s.rest, s.faces);
  const Eigen::VectorXd density = sc.density_field.empty() ? Eigen::VectorXd::Constant(n, sc.density) : dof_field(sc.density_field, "density");
  const Eigen::VectorXd damping = sc.damping_field.empty() ? Eigen::VectorXd::Constant(n, sc.damping) : dof_field(sc.damping_field, "damping");
  s.mass = lump(density, lumping, s.model->operators(), s.faces, s.rest);
  s.damping = lump(damping, lumping, s.model->operators(), s.faces, s.rest);

  s.forces.gravity = {sc.gravity[0], sc.gravity[1], sc.gravity[2]};
  s.forces.pressure = sc.pressure;
  if (sc.pressure != 0 && !s.closed) fail(sc, "pressure", "a uniform pressure needs a closed surface");
  for (const io::ForceSpec& f : sc.forces)
    s.forces.nodal.emplace_back(resolve(s, f.at, file_to_dof), Eigen::RowVector3d(f.force[0], f.force[1], f.force[2]));

  std::vector<FixedPoint> fixed;
  for (const io::FixedSpec& f : sc.fixed) {
    const std::uint32_t dof = resolve(s, f.at, file_to_dof);
    for (const FixedPoint& p : fixed)
      if (p.dof == dof) fail(sc, f.at.key_path, "holds the same vertex as an earlier fixed point");
    const Eigen::RowVector3d r0 = s.rest.row(dof);
    if (f.times.empty()) {
      fixed.push_back({dof, Trajectory(r0)});
    } else {
      std::vector<Eigen::RowVector3d> pos;
      for (const auto& o : f.offsets) pos.push_back(r0 + Eigen::RowVector3d(o[0], o[1], o[2]));
      fixed.push_back({dof, Trajectory(f.times, pos)});
    }
  }
  s.fixed = FixedPoints(std::move(fixed), s.mesh.num_vertices());

  std::vector<Obstacle> obstacles;
  for (const io::ObstacleSpec& o : sc.obstacles) obstacles.push_back(build_obstacle(sc, o));
  s.collisions = Collisions(std::move(obstacles));

  s.options.dt = sc.dt;
  s.options.integrator = sc.integrator == "implicit" ? Integrator::implicit : Integrator::paper;
  s.options.constraints = sc.constraints == "elimination" ? ConstraintMethod::elimination : ConstraintMethod::paper_rows;
  // auto, from apps/bench/bench_step.cpp: CHOLMOD's simplicial LDL^T is fastest for the
  // 9-point stretch stencil at every size measured (16^2 to 256^2); bending's 25-point stencil
  // makes supernodes big enough for the supernodal LL^T to win from 128^2 on (at 64^2 the two
  // traded places between runs). The paper's rows make the matrix unsymmetric: LU.
  if (sc.solver == "auto") {
    const bool big_bending = s.model->has_bending() && s.mesh.num_vertices() >= 16384;
    s.options.solver = s.options.constraints == ConstraintMethod::paper_rows ? LinearSolverKind::umfpack
                       : big_bending ? LinearSolverKind::cholmod_supernodal
                                     : LinearSolverKind::cholmod_simplicial;
  }
  else
    s.options.solver = linear_solver_from_string(sc.solver);
  if (s.options.constraints == ConstraintMethod::paper_rows && requires_symmetric(s.options.solver))
    fail(sc, "solver", "'" + sc.solver + "' needs a symmetric matrix, but paper_rows makes it unsymmetric: use umfpack or eigen-lu");
  if (s.options.integrator == Integrator::implicit) {
    if (s.model->has_bending() && !sc.constant_beta)
      fail(sc, "integrator", "the implicit integrator takes bending only as constant_beta (xi-based bending has no potential)");
    if (sc.compression == "tension_field") fail(sc, "integrator", "compression: tension_field belongs to the paper's integrator");
    if (s.options.constraints != ConstraintMethod::elimination)
      fail(sc, "integrator", "the implicit integrator holds fixed points by elimination, not paper_rows");
  }
  return s;
}

double max_seam_gap(const SimulationSetup& s, const Points& R) {
  double gap = 0;
  for (const auto& [a, b] : s.seam_pairs) gap = std::max(gap, (R.row(a) - R.row(b)).norm());
  return gap;
}

PolygonSoup output_frame(const SimulationSetup& s, const Points& R) {
  PolygonSoup out = s.output_soup;
  for (std::size_t i = 0; i < s.output_dof.size(); ++i) out.positions.row(static_cast<Eigen::Index>(i)) = R.row(s.output_dof[i]);
  return out;
}

}  // namespace malha::app
