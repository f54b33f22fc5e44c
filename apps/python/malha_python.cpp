// The Python module `malha` (its compiled part, malha._malha): meshes to and from NumPy, the
// topology report, problems from a scene (a dict or a file) over a file's surface or arrays,
// and a Simulation stepped with the GIL released. Errors are Python exceptions with Malha's
// own messages; Ctrl-C stops a run between two steps, leaving a consistent state.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <variant>

#include "malha/io/mesh_io.hpp"
#include "malha/io/scene.hpp"
#include "malha/io/scene_run.hpp"
#include "malha/io/topology_json.hpp"
#include "malha/solver/parallel.hpp"
#include "malha/solver/simulation.hpp"

namespace py = pybind11;

namespace malha::python {

namespace {

// Faces from NumPy: an (F, k) integer array, or any sequence of index sequences (mixed sizes).
FaceList faces_from(const py::handle& faces, std::size_t num_vertices) {
  FaceList f;
  for (const py::handle face : faces) {
    std::vector<std::uint32_t> corners;
    for (const py::handle index : face) {
      const long long v = py::cast<long long>(index);
      if (v < 0 || static_cast<std::size_t>(v) >= num_vertices)
        throw InputError("<faces>", 0, "face " + std::to_string(f.num_faces()) + ": vertex index " + std::to_string(v) +
                                           " is outside 0.." + std::to_string(num_vertices) + "-1");
      corners.push_back(static_cast<std::uint32_t>(v));
    }
    if (corners.size() < 3) throw InputError("<faces>", 0, "face " + std::to_string(f.num_faces()) + " has fewer than 3 vertices");
    f.add_face(corners);
  }
  return f;
}

// Positions from anything NumPy reads as an (N, 3) array of numbers.
Eigen::MatrixX3d positions_from(const py::handle& positions) {
  const auto a = py::array_t<double, py::array::forcecast>::ensure(positions);
  if (!a || a.ndim() != 2 || a.shape(1) != 3) throw InputError("<positions>", 0, "expected an (N, 3) array of numbers");
  Eigen::MatrixX3d R(a.shape(0), 3);
  const auto v = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (py::ssize_t j = 0; j < 3; ++j) R(i, j) = v(i, j);
  return R;
}

// Texture coordinates (an (M, 2) array) and each face corner's index into them, shaped as
// the faces are (-1 for a corner without one), as an OBJ's vt and its v/vt corners.
void add_uv(PolygonSoup& soup, const py::handle& uv, const py::handle& face_uv) {
  if (uv.is_none() && face_uv.is_none()) return;
  if (uv.is_none() || face_uv.is_none()) throw InputError("<uv>", 0, "give both uv and face_uv, or neither");
  const auto a = py::array_t<double, py::array::forcecast>::ensure(uv);
  if (!a || a.ndim() != 2 || a.shape(1) != 2) throw InputError("<uv>", 0, "expected an (M, 2) array of numbers");
  soup.uv.resize(a.shape(0), 2);
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (py::ssize_t j = 0; j < 2; ++j) soup.uv(i, j) = a.at(i, j);
  if (!soup.uv.allFinite()) throw InputError("<uv>", 0, "a texture coordinate is not finite");
  const long long vts = soup.uv.rows();
  std::size_t f = 0;
  for (const py::handle face : face_uv) {
    if (f >= soup.num_faces()) throw InputError("<face_uv>", 0, "more faces than faces has");
    std::size_t c = 0;
    for (const py::handle index : face) {
      const long long t = py::cast<long long>(index);
      if (c >= soup.face_size(f) || t < -1 || t >= vts)
        throw InputError("<face_uv>", 0, "face " + std::to_string(f) + ", corner " + std::to_string(c) +
                                             ": not a corner of the face with a vt index in -1.." + std::to_string(vts - 1));
      soup.corner_uv.push_back(static_cast<std::int32_t>(t));
      ++c;
    }
    if (c != soup.face_size(f))
      throw InputError("<face_uv>", 0, "face " + std::to_string(f) + " has " + std::to_string(c) + " vt corners for " +
                                           std::to_string(soup.face_size(f)) + " vertices");
    ++f;
  }
  if (f != soup.num_faces())
    throw InputError("<face_uv>", 0, std::to_string(f) + " faces for the " + std::to_string(soup.num_faces()) + " of faces");
}

PolygonSoup soup_from(const py::handle& positions_array, const py::handle& faces, const py::handle& uv = py::none(),
                      const py::handle& face_uv = py::none()) {
  const Eigen::MatrixX3d positions = positions_from(positions_array);
  if (!positions.allFinite()) throw InputError("<positions>", 0, "a coordinate is not finite");
  PolygonSoup soup;
  static_cast<FaceList&>(soup) = faces_from(faces, static_cast<std::size_t>(positions.rows()));
  soup.positions = positions;
  add_uv(soup, uv, face_uv);
  return soup;
}

// Faces to NumPy: an (F, k) array when every face has k corners, else a list of arrays.
py::object faces_to(const FaceList& f) {
  const std::size_t n = f.num_faces();
  bool uniform = n > 0;
  for (std::size_t i = 1; i < n && uniform; ++i) uniform = f.face_size(i) == f.face_size(0);
  if (uniform) {
    const std::size_t k = f.face_size(0);
    py::array_t<std::int64_t> a({n, k});
    auto m = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < k; ++j) m(i, j) = f.face_begin(i)[j];
    return std::move(a);
  }
  py::list out;
  for (std::size_t i = 0; i < n; ++i) {
    py::array_t<std::int64_t> a(static_cast<py::ssize_t>(f.face_size(i)));
    for (std::size_t j = 0; j < f.face_size(i); ++j) a.mutable_at(j) = f.face_begin(i)[j];
    out.append(a);
  }
  return std::move(out);
}

// Each corner's vt index (-1 where none), shaped as faces_to shapes the faces.
py::object face_uv_to(const PolygonSoup& soup) {
  const std::size_t n = soup.num_faces();
  bool uniform = n > 0;
  for (std::size_t i = 1; i < n && uniform; ++i) uniform = soup.face_size(i) == soup.face_size(0);
  auto corner = [&](std::size_t f, std::size_t j) { return soup.corner_uv[soup.face_start[f] + j]; };
  if (uniform) {
    const std::size_t k = soup.face_size(0);
    py::array_t<std::int64_t> a({n, k});
    auto m = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < k; ++j) m(i, j) = corner(i, j);
    return std::move(a);
  }
  py::list out;
  for (std::size_t i = 0; i < n; ++i) {
    py::array_t<std::int64_t> a(static_cast<py::ssize_t>(soup.face_size(i)));
    for (std::size_t j = 0; j < soup.face_size(i); ++j) a.mutable_at(j) = corner(i, j);
    out.append(a);
  }
  return std::move(out);
}

BuildOptions weld_options(const py::object& weld) {
  BuildOptions b;
  if (weld.is_none()) return b;
  if (py::isinstance<py::str>(weld)) {
    if (py::cast<std::string>(weld) != "auto") throw OptionError("weld", "expected None, 'auto' or a tolerance >= 0");
    b.weld_tolerance = -1.0;
    return b;
  }
  const double t = py::cast<double>(weld);
  if (!(t >= 0) || !std::isfinite(t)) throw OptionError("weld", "expected None, 'auto' or a finite tolerance >= 0");
  b.weld_tolerance = t;
  return b;
}

// A problem and the scene it came from (its steps and output choices stay the scene's).
struct PyProblem {
  io::Scene scene;
  std::shared_ptr<const Problem> problem;
};

PyProblem make_problem(const py::object& scene, const py::object& positions, const py::object& faces, const py::object& uv,
                       const py::object& face_uv) {
  if (positions.is_none() != faces.is_none()) throw OptionError("", "give both positions and faces, or neither");
  std::string text, name;
  if (py::isinstance<py::str>(scene)) {  // a scene file: mesh paths resolve beside it
    name = py::cast<std::string>(scene);
    text = io::read_file(name);
  } else {  // a dict, as a scene file would hold it
    text = py::cast<std::string>(py::module_::import("json").attr("dumps")(scene));
    name = "<scene>";
  }
  PyProblem p;
  p.scene = positions.is_none() ? io::parse_scene(text, name)
                                : io::parse_scene(text, name, soup_from(positions, faces, uv, face_uv));
  py::gil_scoped_release release;
  p.problem = io::build_problem(p.scene);
  return p;
}

// A simulation and the state it advances.
struct PySimulation {
  std::shared_ptr<PyProblem> problem;
  Simulation simulation;
  State state;
  explicit PySimulation(std::shared_ptr<PyProblem> p)
      : problem(p), simulation(p->problem), state(p->problem->initial_state()) {
    simulation.begin(state);
  }
};

// A read-only view of a state's N x 3 column-major matrix (no copy); `owner` keeps it alive.
py::array view_of(const Points& R, const py::object& owner) {
  const auto n = static_cast<py::ssize_t>(R.rows());
  py::array a(py::dtype::of<double>(), {n, py::ssize_t{3}}, {py::ssize_t{sizeof(double)}, n * py::ssize_t{sizeof(double)}},
              R.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::dict ledger_dict(const EnergyBalance& b) {
  const EnergyLedger& e = b.ledger();
  py::dict d;
  d["kinetic"] = e.kinetic;
  d["stretch"] = e.stretch;
  d["bending"] = e.bending;
  d["gravity"] = e.gravity;
  d["loads_work"] = e.loads_work;
  d["contact_work"] = e.contact_work;
  d["net_work"] = e.net_work;
  d["handle_work"] = e.handle_work;
  d["damping_dissipated"] = e.damping_dissipated;
  d["residual"] = e.residual;
  d["checked"] = b.checked();
  return d;
}

// Advances up to `steps` steps with the GIL released for each, checking for signals (Ctrl-C)
// and calling `callback(sim)` between steps; a KeyboardInterrupt is raised at a step boundary.
long run(PySimulation& s, const py::object& self, long steps, const py::object& callback) {
  long done = 0;
  for (; done < steps; ++done) {
    {
      py::gil_scoped_release release;
      s.simulation.advance(s.state);
    }
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!callback.is_none() && callback(self).is(py::bool_(false))) return done + 1;
  }
  return done;
}

// io::SceneRun, as `malha simulate` runs a scene: frames, logs and summary.json in `out`. The
// GIL is released while it runs; Ctrl-C stops it after the step in progress (its frame and
// summary are written) and raises KeyboardInterrupt; a run the solver ends raises SolverError.
py::object run_scene(const io::RunOptions& options) {
  bool interrupted = false;
  std::string summary, error;
  {
    py::gil_scoped_release release;
    io::SceneRun run(options);
    const auto stop = [&interrupted] {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        PyErr_Clear();
        interrupted = true;
      }
      return interrupted;
    };
    if (run.run(stop) == io::SceneRun::Ending::failed) error = run.scene_file() + ": " + run.error();
    summary = run.summary();
  }
  if (interrupted) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  if (!error.empty()) throw SolverError(error + " (summary.json says how far it got)");
  return py::module_::import("json").attr("loads")(summary);
}

}  // namespace

}  // namespace malha::python

PYBIND11_MODULE(_malha, m) {
  using namespace malha;
  using namespace malha::python;
  m.doc() = "Malha: elastically deformable surfaces (the compiled part of the malha package)";
  // Exceptions: malha.Error and its kinds, with Malha's own messages.
  static py::exception<Error> error(m, "Error");
  static py::exception<InputError> input_error(m, "InputError", error.ptr());
  static py::exception<OptionError> option_error(m, "OptionError", input_error.ptr());
  static py::exception<TopologyError> topology_error(m, "TopologyError", error.ptr());
  static py::exception<SolverError> solver_error(m, "SolverError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const OptionError& e) {  // an instance, so that it carries its key path
      py::object x = py::handle(option_error.ptr())(e.what());
      x.attr("key_path") = e.key_path();
      PyErr_SetObject(option_error.ptr(), x.ptr());
    } catch (const InputError& e) {
      input_error(e.what());
    } catch (const TopologyError& e) {
      topology_error(e.what());
    } catch (const SolverError& e) {
      solver_error(e.what());
    } catch (const Error& e) {
      error(e.what());
    }
  });

  m.def("read_mesh", [](const std::string& path, bool uv) -> py::object {
    const PolygonSoup soup = io::read_mesh(path);
    if (!uv) return py::make_tuple(soup.positions, faces_to(soup));
    if (soup.corner_uv.empty()) return py::make_tuple(soup.positions, faces_to(soup), py::none(), py::none());
    return py::make_tuple(soup.positions, faces_to(soup), soup.uv, face_uv_to(soup));
  }, py::arg("path"), py::arg("uv") = false,
     "An OFF or OBJ file as (positions (N, 3) float64, faces): faces an (F, k) int64 array when every face has k "
     "corners, else a list of arrays. uv=True adds (uv (M, 2), face_uv): the OBJ's vt and each corner's vt index "
     "(-1 where none), shaped as faces; None, None for a file without vt.");
  m.def("write_mesh", [](const std::string& path, const py::object& positions, const py::object& faces, const py::object& uv,
                         const py::object& face_uv) { io::write_mesh(path, soup_from(positions, faces, uv, face_uv)); },
     py::arg("path"), py::arg("positions"), py::arg("faces"), py::arg("uv") = py::none(), py::arg("face_uv") = py::none(),
     "Writes OFF or OBJ (by extension; OBJ keeps uv) with round-trip precision, atomically.");
  m.def("topology_report_json", [](const py::object& positions, const py::object& faces, const py::object& weld) {
    return io::format_topology_report(diagnose_with_weld_note(soup_from(positions, faces), weld_options(weld)));
  }, py::arg("positions"), py::arg("faces"), py::arg("weld") = py::none());
  m.def("run_scene", [](const std::optional<std::string>& scene, const std::optional<std::string>& out,
                        const std::optional<std::string>& resume, std::optional<long> steps, std::optional<long> every,
                        std::optional<double> dt, std::optional<long> checkpoint_every, bool overwrite) {
    io::RunOptions o;
    o.scene = scene.value_or("");
    o.out = out.value_or("");
    o.resume = resume.value_or("");
    o.steps = steps.value_or(-1);
    o.every = every.value_or(-1);
    o.dt = dt.value_or(-1);
    o.checkpoint_every = checkpoint_every.value_or(0);
    o.overwrite = overwrite;
    if (o.steps < -1 || o.every == 0 || o.every < -1 || o.checkpoint_every < 0)
      throw OptionError("", "steps must be >= 0, every and checkpoint_every > 0");
    return run_scene(o);
  }, py::arg("scene") = py::none(), py::arg("out") = py::none(), py::kw_only(), py::arg("resume") = py::none(),
     py::arg("steps") = py::none(), py::arg("every") = py::none(), py::arg("dt") = py::none(),
     py::arg("checkpoint_every") = py::none(), py::arg("overwrite") = false,
     "Runs a scene file into directory `out` as `malha simulate` does; returns its summary as a dict.");
  m.def("set_threads", &set_threads, py::arg("threads"), "Threads the kernels run on (results do not depend on it).");
  m.def("threads", &threads);

  py::class_<PyProblem, std::shared_ptr<PyProblem>>(m, "Problem")
      .def(py::init([](const py::object& scene, const py::object& positions, const py::object& faces, const py::object& uv,
                       const py::object& face_uv) {
             return std::make_shared<PyProblem>(make_problem(scene, positions, faces, uv, face_uv));
           }),
           py::arg("scene"), py::arg("positions") = py::none(), py::arg("faces") = py::none(), py::arg("uv") = py::none(),
           py::arg("face_uv") = py::none(), "A problem from a scene (a dict or a file), over its own surface or over "
           "positions and faces (and uv and face_uv for \"parameters\": \"uv\").")
      .def_property_readonly("description", [](const PyProblem& p) { return p.problem->description; })
      .def_property_readonly("num_dofs", [](const PyProblem& p) { return p.problem->num_dofs(); })
      .def_property_readonly("closed", [](const PyProblem& p) { return p.problem->closed; })
      .def_property_readonly("dt", [](const PyProblem& p) { return p.problem->integrator.dt; })
      .def_property_readonly("steps", [](const PyProblem& p) { return p.scene.steps; })
      .def_property_readonly("integrator", [](const PyProblem& p) { return to_string(p.problem->integrator.kind); })
      .def_property_readonly("seam_pairs", [](const PyProblem& p) { return p.problem->seam_pairs.size(); })
      .def_property_readonly("rest_positions", [](const PyProblem& p) { return p.problem->rest; })
      .def_property_readonly("faces", [](const PyProblem& p) { return faces_to(p.problem->faces); })
      .def_property_readonly("output_faces", [](const PyProblem& p) { return faces_to(p.problem->output_soup); })
      .def("elastic_energy", [](const PyProblem& p, const py::object& positions) {
        const Eigen::MatrixX3d R = positions_from(positions);
        if (R.rows() != static_cast<Eigen::Index>(p.problem->num_dofs())) throw OptionError("positions", "wrong number of rows");
        return p.problem->elastic->energy(R);
      });

  py::class_<PySimulation, std::shared_ptr<PySimulation>>(m, "Simulation")
      .def(py::init([](std::shared_ptr<PyProblem> p) {
             py::gil_scoped_release release;
             return std::make_shared<PySimulation>(std::move(p));
           }),
           py::arg("problem"))
      .def("step", [](PySimulation& s) {
        py::gil_scoped_release release;
        s.simulation.advance(s.state);
      }, "Advances one scene step (one or more substeps near obstacles).")
      .def("run", [](py::object self, long steps, const py::object& callback) {
        return run(py::cast<PySimulation&>(self), self, steps, callback);
      }, py::arg("steps"), py::arg("callback") = py::none(),
         "Advances up to `steps` steps; callback(sim) after each, returning False stops. Returns the steps taken.")
      .def_property_readonly("problem", [](const PySimulation& s) { return s.problem; })
      .def_property_readonly("t", [](const PySimulation& s) { return s.state.t; })
      .def_property_readonly("steps", [](const PySimulation& s) { return s.simulation.steps(); })
      .def_property_readonly("positions", [](py::object self) { return view_of(py::cast<PySimulation&>(self).state.R, self); },
                             "Read-only view of the positions (N, 3); take it again after stepping.")
      .def_property_readonly("velocities", [](py::object self) { return view_of(py::cast<PySimulation&>(self).state.V, self); },
                             "Read-only view of the velocities (N, 3); take it again after stepping.")
      .def("frame", [](const PySimulation& s) { return s.problem->problem->output_frame(s.state.R).positions; },
           "Positions in the output layout (what malha simulate writes as a frame), a copy.")
      .def_property_readonly("energy", [](const PySimulation& s) { return ledger_dict(s.simulation.energy()); })
      .def_property_readonly("last_step", [](const PySimulation& s) {
        const Simulation::StepReport& r = s.simulation.last_step();
        py::dict d;
        d["substeps"] = r.substeps;
        d["iterations"] = r.iterations;
        d["residual"] = r.residual;
        return d;
      })
      .def_property_readonly("min_obstacle_distance", [](const PySimulation& s) {
        // Smallest signed node-obstacle distance after any substep among nodes in the contact
        // force's reach (inf while none has been), as the summary reports it.
        return s.simulation.min_obstacle_distance();
      })
      .def_property_readonly("contact", [](const PySimulation& s) {
        py::dict d;
        d["obstacles"] = s.simulation.collisions().obstacles().size();
        d["substeps_taken"] = s.simulation.steps() + s.simulation.extra_substeps();
        d["most_substeps"] = s.simulation.most_substeps();
        d["projections"] = s.simulation.projections();
        return d;
      })
      .def_property_readonly("max_seam_gap", [](const PySimulation& s) { return s.problem->problem->max_seam_gap(s.state.R); })
      .def_property_readonly("max_fixed_point_drift", [](const PySimulation& s) {
        return s.problem->problem->fixed.max_drift(s.state.R, s.state.t);
      });
}
