// `malha export DIR --out FILE.glb`: a run as one animated glTF asset (io/gltf_io.hpp).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/malha/commands.hpp"
#include "apps/malha/run_reader.hpp"
#include "malha/io/gltf_io.hpp"
#include "malha/io/mesh_io.hpp"
#include "malha/io/version.hpp"
#include "malha/solver/memory_limit.hpp"

namespace malha::app {

namespace {

namespace fs = std::filesystem;

struct ExportOptions {
  std::string dir, out;
  long every = 1;
  bool overwrite = false;
};

int export_run(const ExportOptions& o) {
  const fs::path out = fs::absolute(o.out);
  if (out.extension() != ".glb") throw Error("--out: " + o.out + " is not a .glb file");
  refuse_to_replace(o.out, o.overwrite);
  const RunFrames run = read_run(o.dir);
  for (const std::string& note : run.notes) std::cerr << "malha: " << o.dir << ": " << note << "\n";
  io::GltfRun g;
  g.generator = std::string("malha ") + io::version();
  const PolygonSoup first = run.read_frame(0);
  // Every frame's positions are held at once (double, then float32 in the asset).
  const double frames = static_cast<double>((run.frames + o.every - 1) / o.every);
  // Positions in double and float32, and the weights animation's frames x (frames - 1) floats,
  // each copied into the asset's buffer and out.
  const double needed = frames * static_cast<double>(first.positions.rows()) * 40 + frames * frames * 12 + 50e6;
  if (needed > memory_limit())
    throw Error(o.dir + ": " + std::to_string(static_cast<long>(frames)) + " frames of " + std::to_string(first.positions.rows()) +
                " vertices need about " + std::to_string(static_cast<long>(needed / 1e6)) +
                " MB, more than this process may use: export fewer (--every)");
  for (std::size_t f = 0; f < first.num_faces(); ++f)
    for (std::uint32_t k = first.face_start[f] + 1; k + 1 < first.face_start[f + 1]; ++k)
      for (const std::uint32_t v : {first.face_vertices[first.face_start[f]], first.face_vertices[k], first.face_vertices[k + 1]})
        g.triangles.push_back(v);
  for (long k = 0; k < run.frames; k += o.every) {
    const PolygonSoup f = k == 0 ? first : run.read_frame(k);
    if (f.positions.rows() != first.positions.rows()) throw Error(run.frame_path(k) + ": a different vertex count than frame 0");
    g.frames.push_back(f.positions);
    g.times.push_back(run.times[static_cast<std::size_t>(k)]);
  }
  if (run.problem)
    for (std::size_t j = 0; j < run.problem->obstacles.size(); ++j) {
      const Obstacle& ob = run.problem->obstacles[j];
      io::GltfRun::Obstacle x;
      x.name = "obstacle " + std::to_string(j);
      x.vertices = ob.drawing().vertices;
      x.triangles = ob.drawing().triangles;
      for (const double t : g.times) x.poses.push_back(ob.pose(t));
      g.obstacles.push_back(std::move(x));
    }
  io::write_file_atomically(out.string(), io::format_glb(g));
  std::cout << out.string() << ": " << g.frames.size() << " frames of " << first.positions.rows() << " vertices, "
            << g.obstacles.size() << " obstacles\n";
  return 0;
}

}  // namespace

Command add_export_command(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* sub = app.add_subcommand(
      "export", "Write a run as one animated glTF 2.0 asset (.glb): the surface's frames as morph targets\n"
                "played at their simulated times, the obstacles as nodes of their shapes in their pose.\n"
                "Blender, three.js and game engines open it.");
  sub->add_option("DIR", o->dir, "a run directory (malha simulate --out DIR)")->required();
  sub->add_option("--out", o->out, "the .glb to write")->required();
  sub->add_option("--every", o->every, "every K-th frame only (default 1: all)")->check(CLI::Range(1L, 100000000L));
  sub->add_flag("--overwrite", o->overwrite, "replace FILE if it exists");
  sub->footer("Exit status: 0 on success, 2 for a directory that is not a run, a bad option or an unwritable file.");
  return {sub, [o]() { return export_run(*o); }};
}

}  // namespace malha::app
