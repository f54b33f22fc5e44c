#pragma once
// Scene files (JSON): what to simulate, with a default for every parameter, so a minimal
// scene is a few lines. The reader checks every key and value, reads the mesh files a scene
// names, and hands the solver its typed ProblemOptions; the run's length and output stay here.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "malha/io/mesh_io.hpp"
#include "malha/io/mesh_layout.hpp"
#include "malha/io/vtk_io.hpp"
#include "malha/solver/problem.hpp"

namespace malha::io {

/// A file a scene reads (its surface mesh, obstacle meshes, initial shape) and a hash of the
/// contents it read (64-bit FNV-1a, hexadecimal): a checkpoint records them, so that a resume
/// over a changed file is refused instead of continuing another run.
struct InputFile {
  std::string path, hash;
};

/// The hash InputFile records.
std::string content_hash(const std::string& text);

struct Scene {
  std::string file;  ///< the scene file, for messages; relative mesh paths resolve beside it
  std::vector<InputFile> inputs;  ///< every file read, in the order read
  ProblemOptions problem;
  // Time.
  long steps = 200;
  std::optional<double> duration;  ///< when given, steps = duration / dt
  // Output.
  long output_every = 10;
  std::vector<MeshFormat> formats{MeshFormat::obj};
  /// ParaView frames too ("vtu" in formats): frame_NNNNN.vtu with fields and frames.pvd.
  bool vtu = false;
  VtkEncoding vtu_encoding = VtkEncoding::binary;  ///< "vtu_encoding": "binary" or "ascii"
  /// A mesh surface's file layout: frames in the file's own format keep it (MeshLayout).
  std::shared_ptr<const MeshLayout> surface_layout;
  /// "integrator": "auto": the method and dt are the cheapest run of a sweep's results.csv
  /// ("front", beside the scene) whose error is within "tolerance" metres; the run resolves
  /// them (problem.integrator and dt stay the scene's until it does).
  struct AutoIntegrator {
    double tolerance = 0;
    std::string front;
  };
  std::optional<AutoIntegrator> auto_integrator;
};

/// Reads and checks a scene. Throws InputError: `FILE:LINE: ...` for JSON syntax,
/// `FILE: KEY.PATH: ...` for unknown keys, wrong types and out-of-range values, and the mesh
/// file's own `FILE:LINE: ...` for a mesh that cannot be read.
Scene read_scene(const std::string& path);
Scene parse_scene(const std::string& text, const std::string& name);
/// The same for a surface the caller holds (arrays from a program or NumPy): the scene's
/// "surface" may be left out, or say only "weld" and "parameters"; frames then use the
/// soup's own vertex layout (no file layout to keep).
Scene parse_scene(const std::string& text, const std::string& name, const PolygonSoup& surface);

/// build_problem() for the scene: its OptionErrors become `FILE: KEY.PATH: what is wrong`.
/// Refuses a scene whose "integrator": "auto" is not resolved yet (SceneRun resolves it; a
/// caller that does not care which integrator runs may reset auto_integrator).
std::shared_ptr<const Problem> build_problem(const Scene& scene);

}  // namespace malha::io
