#include "malha/io/scene.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "malha/io/json_text_impl.hpp"
#include "malha/io/mesh_io.hpp"

namespace malha {
namespace io {
enum class Sampling { faces, vertices };  // a mesh obstacle's "sampling"
}
template <>
struct EnumNames<io::Sampling> {
  static constexpr std::pair<io::Sampling, const char*> table[] = {{io::Sampling::faces, "faces"}, {io::Sampling::vertices, "vertices"}};
};
}  // namespace malha

namespace malha::io {

namespace {

using json = nlohmann::json;

// Reads one JSON object, remembering which keys it used so that the rest can be reported as
// unknown. Every error names the key's full path.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string path, const std::string& file) : j_(j), path_(std::move(path)), file_(file) {
    if (!j_.is_object()) fail(path_.empty() ? "the scene must be a JSON object" : "must be an object");
  }
  [[noreturn]] void fail(const std::string& what, const std::string& key = "") const {
    const std::string p = key.empty() ? path_ : join(key);
    throw InputError(file_, 0, (p.empty() ? "" : p + ": ") + what);
  }
  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool has(const std::string& key) const { return j_.contains(key); }
  const json& get(const std::string& key) {
    used_.insert(key);
    return j_.at(key);
  }
  double number(const std::string& key, double def, double lo = -HUGE_VAL, double hi = HUGE_VAL, bool open_lo = false) {
    if (!has(key)) return def;
    const json& v = get(key);
    if (!v.is_number()) fail("expected a number", key);
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi || (open_lo && x == lo))
      fail("value " + v.dump() + " out of range " + range(lo, hi, open_lo), key);
    return x;
  }
  long integer(const std::string& key, long def, long lo, long hi) {
    if (!has(key)) return def;
    const json& v = get(key);
    if (!v.is_number_integer()) fail("expected an integer", key);
    const long x = v.get<long>();
    if (x < lo || x > hi) fail("value " + std::to_string(x) + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", key);
    return x;
  }
  /// One of an enum's names (its EnumNames table).
  template <class E>
  E choice(const std::string& key, E def) {
    if (!has(key)) return def;
    const json& v = get(key);
    if (!v.is_string()) fail("expected a string", key);
    const std::string s = v.get<std::string>();
    if (const std::optional<E> e = from_name<E>(s)) return *e;
    fail(quote_token(s) + " is not one of: " + choices<E>(), key);
  }
  std::array<double, 3> vec3(const std::string& key, std::array<double, 3> def) {
    if (!has(key)) return def;
    return to_vec3(get(key), join(key));
  }
  std::array<double, 3> to_vec3(const json& v, const std::string& where) const {
    if (!v.is_array() || v.size() != 3) throw InputError(file_, 0, where + ": expected [x, y, z]");
    std::array<double, 3> out{};
    for (std::size_t i = 0; i < 3; ++i) {
      if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
        throw InputError(file_, 0, where + ": expected [x, y, z] of finite numbers");
      out[i] = v[i].get<double>();
    }
    return out;
  }
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) fail("unknown key", it.key());
  }
  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }

 private:
  static std::string range(double lo, double hi, bool open_lo) {
    auto s = [](double x) {
      if (std::isinf(x)) return std::string(x < 0 ? "-inf" : "inf");
      std::string r = std::to_string(x);
      r.erase(r.find_last_not_of('0') + 1);
      if (r.back() == '.') r.pop_back();
      return r;
    };
    return std::string(open_lo ? "(" : "[") + s(lo) + ", " + s(hi) + "]";
  }
  const json& j_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> used_;
};

// {"per_node": [v0, v1, ...]}: a field of numbers >= 0 (> 0 when `positive`).
bool per_node(ObjectReader& r, const std::string& key, std::vector<double>& field, bool positive) {
  if (!r.has(key) || !r.get(key).is_object()) return false;
  const json& v = r.get(key);
  if (v.size() != 1 || !v.contains("per_node") || !v["per_node"].is_array() || v["per_node"].empty())
    r.fail("expected {\"per_node\": [one number per node]}", key);
  for (std::size_t i = 0; i < v["per_node"].size(); ++i) {
    const json& x = v["per_node"][i];
    if (!x.is_number() || !std::isfinite(x.get<double>()) || x.get<double>() < 0 || (positive && x.get<double>() == 0))
      r.fail("per_node[" + std::to_string(i) + "] must be a number " + (positive ? "> 0" : ">= 0"), key);
    field.push_back(x.get<double>());
  }
  return true;
}

std::array<double, 3> tensor3(ObjectReader& r, const std::string& key, std::array<double, 3> def) {
  if (!r.has(key)) return def;
  const json& v = r.get(key);
  if (v.is_number()) {
    const double x = v.get<double>();
    if (!(x >= 0) || !std::isfinite(x)) r.fail("must be >= 0", key);
    return {x, x, x};
  }
  if (v.is_array() && v.size() == 3) {
    std::array<double, 3> out = r.to_vec3(v, r.join(key));
    for (double x : out)
      if (x < 0) r.fail("components must be >= 0", key);
    return out;
  }
  r.fail("expected a number, [" + key + "11, " + key + "12, " + key + "22] or {\"per_node\": [...]}", key);
}

NodeRef node_ref(ObjectReader& r, const std::string& where) {
  NodeRef ref;
  ref.key_path = where;
  const int given = r.has("node") + r.has("vertex") + r.has("nearest");
  if (given != 1) r.fail("give exactly one of 'node': [m, n], 'vertex': i or 'nearest': [x, y, z]");
  if (r.has("node")) {
    const json& v = r.get("node");
    if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() || !v[1].is_number_integer())
      r.fail("expected [m, n] grid indices", "node");
    ref.by = NodeRef::By::node;
    ref.m = v[0].get<long>();
    ref.n = v[1].get<long>();
  } else if (r.has("vertex")) {
    ref.by = NodeRef::By::vertex;
    ref.vertex = r.integer("vertex", 0, 0, 1L << 31);
  } else {
    ref.by = NodeRef::By::nearest;
    ref.near = r.vec3("nearest", {});
  }
  return ref;
}

// "path": [[t, dx, dy, dz], ...] with strictly increasing t; with `rotations`, keyframes may
// add a rotation vector: [t, dx, dy, dz, rx, ry, rz].
void read_path(ObjectReader& r, const std::string& where, std::vector<double>& times,
               std::vector<std::array<double, 3>>& offsets, std::vector<std::array<double, 3>>* rotations = nullptr) {
  if (!r.has("path")) return;
  const json& p = r.get("path");
  const std::string form = rotations ? "[t, dx, dy, dz] or [t, dx, dy, dz, rx, ry, rz]" : "[t, dx, dy, dz]";
  if (!p.is_array() || p.empty()) r.fail("expected [" + form + ", ...]", "path");
  for (std::size_t k = 0; k < p.size(); ++k) {
    const std::string kw = where + ".path[" + std::to_string(k) + "]";
    if (!p[k].is_array() || !(p[k].size() == 4 || (rotations && p[k].size() == 7)))
      throw InputError(r.file(), 0, kw + ": expected " + form);
    for (const auto& x : p[k])
      if (!x.is_number() || !std::isfinite(x.get<double>())) throw InputError(r.file(), 0, kw + ": expected finite numbers");
    const double t = p[k][0].get<double>();
    if (!times.empty() && !(t > times.back())) throw InputError(r.file(), 0, kw + ": keyframe times must increase");
    times.push_back(t);
    offsets.push_back({p[k][1].get<double>(), p[k][2].get<double>(), p[k][3].get<double>()});
    if (rotations)
      rotations->push_back(p[k].size() == 7 ? std::array<double, 3>{p[k][4].get<double>(), p[k][5].get<double>(), p[k][6].get<double>()}
                                            : std::array<double, 3>{0, 0, 0});
  }
}

// A path relative to the scene resolves beside it.
std::string beside(const std::string& scene, const std::string& path) {
  std::filesystem::path p(path);
  if (p.is_relative()) p = std::filesystem::path(scene).parent_path() / p;
  return p.string();
}

// "weld": "auto" (the default relative tolerance), false, or an absolute tolerance >= 0.
std::optional<double> read_weld(ObjectReader& r, const std::string& key) {
  if (!r.has(key)) return -1.0;  // imported closed meshes usually carry duplicated UV seams
  const json& w = r.get(key);
  if (w.is_string() && w.get<std::string>() == "auto") return -1.0;
  if (w.is_boolean() && !w.get<bool>()) return std::nullopt;
  if (w.is_number() && w.get<double>() >= 0 && std::isfinite(w.get<double>())) return w.get<double>();
  r.fail("expected 'auto', false, or a tolerance >= 0", key);
}

ObstacleOptions read_obstacle(ObjectReader& r) {
  ObstacleOptions o;
  o.key_path = r.path();
  if (!r.has("kind")) r.fail("missing key 'kind' (" + choices<ObstacleShape>() + ")");
  o.shape = r.choice("kind", ObstacleShape::sphere);
  switch (o.shape) {
    case ObstacleShape::sphere:
      o.center = r.vec3("center", o.center);
      o.radius = r.number("radius", o.radius, 0, HUGE_VAL, true);
      break;
    case ObstacleShape::box:
      o.center = r.vec3("center", o.center);
      o.box_size = r.vec3("size", o.box_size);
      for (double x : o.box_size)
        if (!(x > 0)) r.fail("sizes must be > 0", "size");
      break;
    case ObstacleShape::plane:
      o.center = r.vec3("point", o.center);
      o.normal = r.vec3("normal", o.normal);
      if (o.normal[0] == 0 && o.normal[1] == 0 && o.normal[2] == 0) r.fail("must not be zero", "normal");
      o.plane_size = r.number("size", o.plane_size, 0, HUGE_VAL, true);
      break;
    case ObstacleShape::mesh: {
      if (!r.has("file")) r.fail("missing key 'file'");
      const json& f = r.get("file");
      if (!f.is_string() || f.get<std::string>().empty()) r.fail("expected a file path", "file");
      o.mesh_file = beside(r.file(), f.get<std::string>());
      o.vertices_only = r.choice("sampling", Sampling::faces) == Sampling::vertices;
      break;
    }
  }
  o.spacing = r.number("spacing", 0, 0);
  ContactParameters& c = o.contact;
  c.epsilon = r.number("epsilon", c.epsilon, 0, HUGE_VAL, true);
  c.strength = r.number("strength", c.strength, 0, HUGE_VAL, true);
  c.decay = r.number("decay", c.decay, 0);
  c.friction = r.number("friction", c.friction, 0);
  c.force = r.choice("force", c.force);
  if (c.force == ContactForce::terzopoulos && o.shape != ObstacleShape::sphere && o.shape != ObstacleShape::plane)
    r.fail("Terzopoulos's force needs an implicit function: only sphere and plane obstacles have one", "force");
  read_path(r, o.key_path, o.times, o.offsets, &o.rotations);
  return o;
}

// A surface given in memory: the scene may say how to weld and parameterize it, nothing else.
void read_given_surface(ObjectReader r, Scene& s, const PolygonSoup& given) {
  MeshSurfaceOptions mesh;
  mesh.file = "<given surface>";
  mesh.weld = read_weld(r, "weld");
  mesh.parameters = r.choice("parameters", mesh.parameters);
  r.finish();
  mesh.soup = given;
  s.problem.surface = std::move(mesh);
}

void read_surface(ObjectReader r, Scene& s) {
  if (r.has("mesh")) {
    const json& m = r.get("mesh");
    if (!m.is_string() || m.get<std::string>().empty()) r.fail("expected a file path", "mesh");
    MeshSurfaceOptions mesh;
    mesh.file = beside(s.file, m.get<std::string>());
    mesh.weld = read_weld(r, "weld");
    mesh.parameters = r.choice("parameters", mesh.parameters);
    r.finish();
    s.problem.surface = std::move(mesh);
    return;
  }
  GridSpec g;
  g.kind = r.choice("kind", GridKind::plane);
  // A size the kind has no use for is refused, not ignored ("length" on a cylinder, whose
  // length is its height, once ran a unit cylinder unawares).
  const char* sizes = g.kind == GridKind::plane ? "width and length"
                      : g.kind == GridKind::cylinder ? "radius and height"
                      : g.kind == GridKind::sphere   ? "radius"
                                                     : "radius and tube";
  for (const char* key : {"width", "length", "radius", "height", "tube"})
    if (r.has(key) && !std::strstr(sizes, key))
      r.fail(std::string("a ") + name_of(g.kind) + " does not use it (its sizes: " + sizes + ")", key);
  g.rows = static_cast<int>(r.integer("rows", 16, 2, 4096));
  g.cols = static_cast<int>(r.integer("cols", 16, 2, 4096));
  g.width = r.number("width", 1.0, 0, HUGE_VAL, true);
  g.length = r.number("length", 1.0, 0, HUGE_VAL, true);
  g.radius = r.number("radius", 0.5, 0, HUGE_VAL, true);
  g.height = r.number("height", 1.0, 0, HUGE_VAL, true);
  g.tube = r.number("tube", 0.2, 0, HUGE_VAL, true);
  g.seams = r.choice("seams", SeamTreatment::welded);
  r.finish();
  s.problem.surface = g;
}

// A key the scene's integrator does not read is refused, not silently ignored: a scene that
// says "time_scheme": "bdf2" under the paper's scheme would otherwise run first order unawares.
void refuse_unused_keys(const ObjectReader& top, IntegratorKind kind) {
  const bool implicit = kind == IntegratorKind::implicit || kind == IntegratorKind::quasi_newton;
  struct Use {
    const char* key;
    bool used;
    const char* by;
  };
  const Use uses[] = {
      {"time_scheme", implicit, "the implicit and quasi_newton integrators"},
      {"step_tolerance", implicit, "the implicit and quasi_newton integrators"},
      {"solver_error_per_second", implicit, "the implicit and quasi_newton integrators"},
      {"initial_hessian", kind == IntegratorKind::quasi_newton, "the quasi_newton integrator"},
      {"linear_tolerance", kind == IntegratorKind::paper, "the paper integrator (conjugate gradients on a reused factor)"},
      {"solver", kind != IntegratorKind::explicit_euler, "the integrators that solve linear systems"},
  };
  for (const Use& u : uses)
    if (top.has(u.key) && !u.used)
      top.fail("the " + to_string(kind) + " integrator does not use it (it is read by " + u.by + ")", u.key);
}

void read_material(ObjectReader r, MaterialOptions& s) {
  s.metric = r.choice("metric", s.metric);
  if (!per_node(r, "eta", s.eta_per_node, false)) s.eta = tensor3(r, "eta", s.eta);
  if (!per_node(r, "xi", s.xi_per_node, false)) s.xi = tensor3(r, "xi", s.xi);
  if (r.has("constant_beta")) {
    const json& b = r.get("constant_beta");
    if (!b.is_null()) {
      if (!b.is_number() || !std::isfinite(b.get<double>()) || b.get<double>() < 0)
        r.fail("expected a number >= 0 or null", "constant_beta");
      s.constant_beta = b.get<double>();
    }
  }
  s.bending = r.choice("bending", s.bending);
  s.compression = r.choice("compression", s.compression);
  if (!per_node(r, "density", s.density_per_node, true)) s.density = r.number("density", s.density, 0, HUGE_VAL, true);
  if (!per_node(r, "damping", s.damping_per_node, false)) s.damping = r.number("damping", s.damping, 0);
  s.mass_lumping = r.choice("mass_lumping", s.mass_lumping);
  r.finish();
}

// "initial": {"velocity": [x, y, z] or {"per_node": [[vx, vy, vz], ...]}, "angular_velocity",
// "about", "shape": a mesh file}. The shape file is read with the scene's other files, last.
void read_initial(ObjectReader r, InitialOptions& o, std::string& shape_file) {
  if (r.has("velocity") && r.get("velocity").is_object()) {
    const json& v = r.get("velocity");
    if (v.size() != 1 || !v.contains("per_node") || !v["per_node"].is_array() || v["per_node"].empty())
      r.fail("expected [vx, vy, vz] or {\"per_node\": [[vx, vy, vz], ...]}", "velocity");
    for (std::size_t i = 0; i < v["per_node"].size(); ++i)
      o.velocity_per_node.push_back(r.to_vec3(v["per_node"][i], r.join("velocity.per_node[" + std::to_string(i) + "]")));
  } else {
    o.velocity = r.vec3("velocity", o.velocity);
  }
  o.angular_velocity = r.vec3("angular_velocity", o.angular_velocity);
  if (r.has("about")) o.about = r.vec3("about", {});
  if (r.has("shape")) {
    const json& f = r.get("shape");
    if (!f.is_string() || f.get<std::string>().empty()) r.fail("expected a mesh file (.obj or .off) in the surface's vertex layout", "shape");
    shape_file = beside(r.file(), f.get<std::string>());
  }
  r.finish();
}

}  // namespace

namespace {

Scene parse(const std::string& text, const std::string& name, const PolygonSoup* given) {
  const json j = parse_json(text, name);
  Scene s;
  s.file = name;
  ProblemOptions& p = s.problem;
  ObjectReader top(j, "", name);
  if (given)
    read_given_surface(top.has("surface") ? ObjectReader(top.get("surface"), "surface", name)
                                          : ObjectReader(json::object(), "surface", name), s, *given);
  else if (!top.has("surface"))
    top.fail("missing key 'surface'");
  else
    read_surface(ObjectReader(top.get("surface"), "surface", name), s);
  if (top.has("material")) read_material(ObjectReader(top.get("material"), "material", name), p.material);
  p.dt = top.number("dt", p.dt, 0, HUGE_VAL, true);
  if (top.has("steps") && top.has("duration")) top.fail("give 'steps' or 'duration', not both");
  s.steps = top.integer("steps", s.steps, 0, 100000000);
  if (top.has("duration")) {
    s.duration = top.number("duration", 0, 0);
    if (*s.duration / p.dt > 1e8) top.fail("duration / dt is more than 1e8 steps", "duration");
    s.steps = std::lround(*s.duration / p.dt);
  }
  p.gravity = top.vec3("gravity", p.gravity);
  p.pressure = top.number("pressure", 0);
  if (top.has("integrator") && top.get("integrator") == json("auto")) {
    // Chosen by the run from a sweep's front (Scene::AutoIntegrator).
    if (!top.has("tolerance")) top.fail("\"integrator\": \"auto\" needs \"tolerance\" (metres of RMS error)", "integrator");
    if (!top.has("front") || !top.get("front").is_string())
      top.fail("\"integrator\": \"auto\" needs \"front\": the results.csv of a sweep of this kind of scene", "integrator");
    s.auto_integrator = Scene::AutoIntegrator{top.number("tolerance", 0, 0, HUGE_VAL, true),
                                              beside(name, top.get("front").get<std::string>())};
  } else {
    if (top.has("tolerance") || top.has("front")) top.fail("'tolerance' and 'front' belong to \"integrator\": \"auto\"");
    p.integrator = top.choice("integrator", p.integrator);
  }
  p.time_scheme = top.choice("time_scheme", p.time_scheme);
  p.linear_tolerance = top.number("linear_tolerance", p.linear_tolerance, 0, 1);
  p.step_tolerance = top.number("step_tolerance", p.step_tolerance, 0, 1, true);
  if (top.has("solver_error_per_second")) {
    if (top.has("step_tolerance"))
      top.fail("give step_tolerance or solver_error_per_second, not both (each sets when a step has converged)",
               "solver_error_per_second");
    p.solver_error_per_second = top.number("solver_error_per_second", 0, 0, HUGE_VAL, true);
  }
  p.initial_hessian = top.choice("initial_hessian", p.initial_hessian);
  p.constraints = top.choice("constraints", p.constraints);
  if (top.has("solver")) {  // "auto" (nullopt: chosen by build_problem) or a solver's name
    const json& v = top.get("solver");
    const std::string solver = v.is_string() ? v.get<std::string>() : "";
    if (!v.is_string()) top.fail("expected a string", "solver");
    if (solver != "auto") {
      p.solver = from_name<LinearSolverKind>(solver);
      if (!p.solver) top.fail(quote_token(solver) + " is not one of: auto, " + choices<LinearSolverKind>(), "solver");
    }
  }
  // An "auto" scene's keys apply to whichever method the run chooses.
  if (!s.auto_integrator) refuse_unused_keys(top, p.integrator);
  // Arrays of objects: each element read by its own reader, named "key[i]" in errors.
  auto each = [&](const char* key, auto&& read) {
    if (!top.has(key)) return;
    const json& array = top.get(key);
    if (!array.is_array()) top.fail("expected an array", key);
    for (std::size_t i = 0; i < array.size(); ++i) {
      ObjectReader r(array[i], std::string(key) + "[" + std::to_string(i) + "]", name);
      read(r);
      r.finish();
    }
  };
  each("fixed", [&](ObjectReader& r) {
    FixedOptions spec;
    spec.at = node_ref(r, r.path());
    read_path(r, r.path(), spec.times, spec.offsets);
    p.fixed.push_back(spec);
  });
  each("clamp", [&](ObjectReader& r) {
    ProblemOptions::Clamp c;
    if (r.has("row")) {
      if (r.has("node") || r.has("vertex") || r.has("nearest")) r.fail("give either 'row': m or one node reference, not both");
      c.at.key_path = r.path();
      c.row = r.integer("row", 0, 0, 1L << 31);
    } else {
      c.at = node_ref(r, r.path());
    }
    p.clamps.push_back(c);
  });
  each("obstacles", [&](ObjectReader& r) { p.obstacles.push_back(read_obstacle(r)); });
  if (top.has("self_collision")) {
    ObjectReader r(top.get("self_collision"), "self_collision", name);
    if (!r.has("thickness")) r.fail("missing key 'thickness' (the gap self-contact keeps, in metres)");
    SelfContactParameters c;
    c.thickness = r.number("thickness", 0, 0, HUGE_VAL, true);
    c.friction = r.number("friction", 0, 0, HUGE_VAL);
    c.max_zone_rounds = static_cast<int>(r.integer("max_zone_rounds", c.max_zone_rounds, 1, 100000));
    r.finish();
    p.self_contact = c;
  }
  std::string shape_file;
  if (top.has("initial")) {
    if (top.has("initial_velocity")) top.fail("give the initial velocity once: initial.velocity, or initial_velocity (the older name)");
    read_initial(ObjectReader(top.get("initial"), "initial", name), p.initial, shape_file);
  }
  p.initial.velocity = top.vec3("initial_velocity", p.initial.velocity);
  p.max_substeps = top.integer("max_substeps", p.max_substeps, 1, 1000000000);
  p.max_step_iterations = top.integer("max_step_iterations", p.max_step_iterations, 1, 1000000000000);
  each("forces", [&](ObjectReader& r) {
    ForceOptions spec;
    spec.at = node_ref(r, r.path());
    if (!r.has("force")) r.fail("missing key 'force'");
    spec.force = r.vec3("force", {});
    p.forces.push_back(spec);
  });
  if (top.has("output")) {
    ObjectReader r(top.get("output"), "output", name);
    s.output_every = r.integer("every", s.output_every, 1, 100000000);
    if (r.has("formats")) {
      const json& f = r.get("formats");
      if (!f.is_array() || f.empty()) r.fail("expected a non-empty array of \"obj\" / \"off\" / \"vtu\"", "formats");
      s.formats.clear();
      for (const auto& x : f) {
        if (x.is_string() && x.get<std::string>() == "vtu") {
          s.vtu = true;
          continue;
        }
        const std::optional<MeshFormat> fmt = x.is_string() ? from_name<MeshFormat>(x.get<std::string>()) : std::nullopt;
        if (!fmt) r.fail("each format must be \"obj\", \"off\" or \"vtu\"", "formats");
        s.formats.push_back(*fmt);
      }
    }
    if (r.has("vtu_encoding")) {
      const json& e = r.get("vtu_encoding");
      const std::string encoding = e.is_string() ? e.get<std::string>() : "";
      if (encoding != "binary" && encoding != "ascii") r.fail("expected \"binary\" or \"ascii\"", "vtu_encoding");
      s.vtu_encoding = encoding == "binary" ? VtkEncoding::binary : VtkEncoding::ascii;
    }
    r.finish();
  }
  top.finish();
  // The files the scene names, read last so that a bad key is reported before a bad mesh.
  // Each read once, hashed as read.
  auto read_input = [&s](const std::string& file) {
    std::string contents = read_file(file);
    s.inputs.push_back({file, content_hash(contents)});
    return contents;
  };
  auto read_soup = [&](const std::string& file) {
    const std::string contents = read_input(file);
    return format_from_path(file) == MeshFormat::off ? parse_off(contents, file) : parse_obj(contents, file);
  };
  auto* mesh = std::get_if<MeshSurfaceOptions>(&p.surface);
  if (mesh && !given) {
    const std::string mesh_text = read_input(mesh->file);  // read once: the soup and its layout
    const MeshFormat format = format_from_path(mesh->file);
    mesh->soup = format == MeshFormat::off ? parse_off(mesh_text, mesh->file) : parse_obj(mesh_text, mesh->file);
    s.surface_layout = std::make_shared<const MeshLayout>(MeshLayout::from_text(mesh_text, format));
  }
  for (ObstacleOptions& o : p.obstacles)
    if (o.shape == ObstacleShape::mesh) o.mesh = read_soup(o.mesh_file);
  if (!shape_file.empty()) {
    p.initial.shape = read_soup(shape_file).positions;
    p.initial.shape_file = shape_file;
  }
  return s;
}

}  // namespace

std::string content_hash(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a, 64 bits
  for (const unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

Scene parse_scene(const std::string& text, const std::string& name) { return parse(text, name, nullptr); }
Scene parse_scene(const std::string& text, const std::string& name, const PolygonSoup& surface) {
  return parse(text, name, &surface);
}

Scene read_scene(const std::string& path) { return parse_scene(read_file(path), path); }

std::shared_ptr<const Problem> build_problem(const Scene& scene) {
  if (scene.auto_integrator)
    throw InputError(scene.file, 0, "integrator: \"auto\" chooses from a sweep's results when the scene runs (io::SceneRun, "
                                    "malha simulate): resolve it first, or name an integrator");
  try {
    return malha::build_problem(scene.problem);
  } catch (const OptionError& e) {
    throw InputError(scene.file, 0, e.what());
  }
}

}  // namespace malha::io
