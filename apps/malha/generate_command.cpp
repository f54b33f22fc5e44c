// `malha generate KIND --out FILE`: the meshes of data/meshes (and any size of them), written
// as an OFF or OBJ file the way modelling tools write theirs.
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/malha/commands.hpp"
#include "io/mesh_io.hpp"
#include "topology/error.hpp"
#include "topology/mesh_generators.hpp"
#include "topology/surface.hpp"

namespace malha::app {

namespace {

struct GenerateOptions {
  std::string kind, out;
  int rows = 17, cols = 24, level = 3;
  double radius = 0.5, tube = 0.2, width = 1.0, length = 1.0, height = 1.0, triangles = 0.15;
  unsigned seed = 1;
  bool no_uv = false, overwrite = false;
};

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
            const io::MeshFormat format = io::format_from_path(o->out);
            const PolygonSoup soup = generate(*o);
            if (format == io::MeshFormat::off && soup.uv.rows() > 0)
              throw Error("--out " + o->out + ": OFF has no texture coordinates; write .obj, or pass --no-uv");
            if (!o->overwrite && std::filesystem::exists(o->out))
              throw Error("--out " + o->out + ": exists (pass --overwrite to replace it)");
            // The mesh is checked as a simulation would build it before anything is written.
            BuildOptions b;
            b.weld_tolerance = -1.0;
            const Surface s = build_surface(soup, b);
            io::write_mesh(o->out, soup);
            const TopologyReport& r = s.report;
            std::cout << o->out << ": " << soup.num_vertices() << " vertices (" << r.vertices << " welded), " << r.faces
                      << " faces, Euler characteristic " << r.euler_characteristic << (r.closed ? ", closed" : ", open")
                      << "\n";
            return 0;
          }};
}

}  // namespace malha::app
