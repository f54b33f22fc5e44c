// `malha generate KIND --out FILE`: the meshes of data/meshes (and any size of them), written
// as an OFF or OBJ file the way modelling tools write theirs.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/malha/commands.hpp"
#include "malha/io/mesh_io.hpp"
#include "malha/solver/memory_limit.hpp"
#include "malha/topology/error.hpp"
#include "malha/topology/mesh_generators.hpp"
#include "malha/topology/surface.hpp"

namespace malha::app {

namespace {

struct GenerateOptions {
  std::string kind, out;
  int rows = 17, cols = 24, level = 3;
  double radius = 0.5, tube = 0.2, width = 1.0, length = 1.0, height = 1.0, triangles = 0.15;
  unsigned seed = 1;
  bool no_uv = false, overwrite = false;
};

bool is_grid_kind(const std::string& kind) { return kind == "plane" || kind == "cylinder" || kind == "sphere" || kind == "torus"; }

// Sizes a generator can make and a simulation can take: the scene reader's grid limits, and
// lengths from 1e-6 to 1e6 (below, welding at its default tolerance would merge the nodes).
void check(const GenerateOptions& o) {
  if (is_grid_kind(o.kind)) {
    if (o.rows < 2 || o.rows > 4096) throw Error("--rows: " + std::to_string(o.rows) + " is outside [2, 4096]");
    if (o.cols < 2 || o.cols > 4096) throw Error("--cols: " + std::to_string(o.cols) + " is outside [2, 4096]");
  }
  const std::pair<const char*, double> lengths[] = {{"--radius", o.radius}, {"--tube", o.tube},     {"--width", o.width},
                                                    {"--length", o.length}, {"--height", o.height}};
  for (const auto& [name, value] : lengths)
    if (!(value >= 1e-6 && value <= 1e6)) {
      char text[64];
      std::snprintf(text, sizeof text, "%g", value);
      throw Error(std::string(name) + ": " + text + " is not a length in [1e-6, 1e6]");
    }
}

// Generating, welding and checking a mesh peaks at about 650 bytes per vertex (measured: 490 to
// 630 for planes from 512^2 to 2048^2, 600 for the irregular sphere, 430 for the quad sphere),
// checked before anything is generated against what the process may use.
void check_memory(const GenerateOptions& o) {
  const double l = o.level;
  const double vertices = is_grid_kind(o.kind)        ? (o.rows + 1.0) * (o.cols + 1.0)
                          : o.kind == "irregular_sphere" ? 1.31 * l * l + 2
                          : o.kind == "genus2"           ? 50 * l * l
                                                         : 6 * l * l + 2;
  const double needed = 650 * vertices + 30e6, limit = memory_limit();
  if (needed > limit) {
    char what[256];
    std::snprintf(what, sizeof what,
                  "%s of about %.3g vertices needs about %.2g GB to generate and check, more than the %.2g GB this process may "
                  "use (the least of MemAvailable, its cgroup's limit, RLIMIT_AS and MALHA_MAX_MEMORY_BYTES)",
                  o.kind.c_str(), vertices, needed / 1e9, limit / 1e9);
    throw Error(what);
  }
}

PolygonSoup generate(const GenerateOptions& o) {
  if (o.kind == "irregular_sphere") return irregular_sphere(o.level, o.radius, o.seed);
  if (o.kind == "genus2") return genus2(o.level, o.width);
  if (o.kind == "quad_sphere") return quad_sphere(o.level, o.radius, o.triangles, o.seed);
  GridSpec spec;
  spec.kind = o.kind == "plane" ? GridKind::plane
              : o.kind == "cylinder" ? GridKind::cylinder
              : o.kind == "sphere" ? GridKind::sphere
                                   : GridKind::torus;
  spec.rows = o.rows;
  spec.cols = o.cols;
  spec.radius = o.radius;
  spec.tube = o.tube;
  spec.width = o.width;
  spec.length = o.length;
  spec.height = o.height;
  return exported_grid(spec, !o.no_uv).soup;
}

}  // namespace

Command add_generate_command(CLI::App& app) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* sub = app.add_subcommand(
      "generate", "Write a generated mesh as an OFF or OBJ file. Grid kinds (plane, cylinder, sphere,\n"
                  "torus) are written as UV-mapped exports: one vertex per grid node, seam and pole\n"
                  "vertices duplicated, vt = the node's (a1, a2) scaled to [0, 1]. The others have\n"
                  "no vt: irregular_sphere (LEVEL rings, valences 3 to 11+), genus2 (LEVEL cells per\n"
                  "unit), quad_sphere (LEVEL x LEVEL quads per cube side, some split in two).");
  sub->add_option("KIND", o->kind, "plane, cylinder, sphere, torus, irregular_sphere, genus2 or quad_sphere")
      ->required()
      ->check(CLI::IsMember({"plane", "cylinder", "sphere", "torus", "irregular_sphere", "genus2", "quad_sphere"}));
  sub->add_option("--out", o->out, "the file to write (.off or .obj; vt need .obj)")->required();
  sub->add_option("--rows", o->rows, "grid kinds: rows (as a scene's surface.rows)")->capture_default_str();
  sub->add_option("--cols", o->cols, "grid kinds: columns")->capture_default_str();
  sub->add_option("--level", o->level, "the other kinds' resolution")->capture_default_str();
  sub->add_option("--radius", o->radius, "sphere, cylinder, torus ring, irregular and quad sphere radius")->capture_default_str();
  sub->add_option("--tube", o->tube, "torus tube radius")->capture_default_str();
  sub->add_option("--width", o->width, "plane width (x); genus2's length")->capture_default_str();
  sub->add_option("--length", o->length, "plane length (z)")->capture_default_str();
  sub->add_option("--height", o->height, "cylinder height")->capture_default_str();
  sub->add_option("--triangles", o->triangles, "quad_sphere: the fraction of quads split into triangles")->capture_default_str();
  sub->add_option("--seed", o->seed, "irregular_sphere, quad_sphere: the random numbers' seed")->capture_default_str();
  sub->add_flag("--no-uv", o->no_uv, "grid kinds: leave the texture coordinates out");
  sub->add_flag("--overwrite", o->overwrite, "replace FILE if it exists");
  sub->footer("Exit status: 0 on success, 2 for a bad option or an unwritable file (message on stderr).");
  return {sub, [o]() {
            // What can be refused without generating anything first.
            const io::MeshFormat format = io::format_from_path(o->out);
            if (format == io::MeshFormat::off && is_grid_kind(o->kind) && !o->no_uv)
              throw Error("--out " + o->out + ": OFF has no texture coordinates; write .obj, or pass --no-uv");
            refuse_to_replace(o->out, o->overwrite);
            check(*o);
            check_memory(*o);
            const PolygonSoup soup = generate(*o);
            // The mesh is checked as a simulation would build it before anything is written.
            BuildOptions b;
            b.weld_tolerance = -1.0;
            const Surface s = build_surface(soup, b);
            const TopologyReport& r = s.report;
            if (r.faces == 0 || r.degenerate_faces > 0 || r.collapsed_corners > 0 || !r.manifold)
              throw Error(o->kind + ": these sizes make a mesh a simulation cannot take (" + std::to_string(r.faces) + " faces, " +
                          std::to_string(r.degenerate_faces) + " degenerate)");
            io::write_mesh(o->out, soup);
            std::cout << o->out << ": " << soup.num_vertices() << " vertices (" << r.vertices << " welded), " << r.faces
                      << " faces, Euler characteristic " << r.euler_characteristic << (r.closed ? ", closed" : ", open")
                      << "\n";
            return 0;
          }};
}

}  // namespace malha::app
