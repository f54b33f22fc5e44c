// `malha inspect FILE`: the topology report of a mesh file, welded as `malha simulate` welds an
// imported surface unless --no-weld; where welding changes the topology, both are said.
#include <charconv>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "apps/malha/commands.hpp"
#include "malha/io/mesh_io.hpp"
#include "malha/io/topology_json.hpp"
#include "malha/topology/mesh_report.hpp"

namespace malha::app {

namespace {

struct InspectOptions {
  std::string file;
  std::string weld = "auto";  // "auto": relative default (simulate's); else an absolute tolerance
  bool no_weld = false;
  bool json = false;
};

void print_human(const std::string& file, const TopologyReport& r) {
  auto yes = [](bool b) { return b ? "yes" : "no"; };
  std::cout << file << "\n"
            << "  vertices              " << r.vertices << "\n"
            << "  edges                 " << r.edges << "\n"
            << "  faces                 " << r.faces << "\n"
            << "  boundary loops        " << r.boundary_loops << "\n"
            << "  components            " << r.components << "\n"
            << "  Euler characteristic  " << r.euler_characteristic << "\n"
            << "  genus                 " << (r.genus ? std::to_string(*r.genus) : "undefined")
            << "\n"
            << "  closed                " << yes(r.closed) << "\n"
            << "  manifold              " << yes(r.manifold) << "\n"
            << "  orientable            " << yes(r.orientable) << "\n"
            << "  welded vertices       " << r.welded_vertices << "\n";
  if (r.problems.empty()) {
    std::cout << "  no problems found\n";
  } else {
    std::cout << "  notes:\n";
    for (const auto& p : r.problems) std::cout << "    - " << p << "\n";
  }
}

BuildOptions build_options(const InspectOptions& o) {
  BuildOptions b;
  if (o.no_weld) return b;
  if (o.weld == "auto") {
    b.weld_tolerance = -1.0;
    return b;
  }
  // A decimal number, nothing else: no empty string, no hexadecimal (0x10), no trailing text.
  double tol = 0;
  const char* first = o.weld.data();
  const char* last = first + o.weld.size();
  const auto [p, ec] = std::from_chars(first, last, tol);
  if (o.weld.empty() || ec != std::errc() || p != last || !std::isfinite(tol) || tol < 0)
    throw Error("--weld: " + quote_token(o.weld) + " is not 'auto' or a decimal tolerance >= 0");
  b.weld_tolerance = tol;
  return b;
}

}  // namespace

Command add_inspect_command(CLI::App& app) {
  auto opts = std::make_shared<InspectOptions>();
  CLI::App* sub = app.add_subcommand(
      "inspect", "Print the topology report of an OFF or OBJ mesh: counts, boundary loops,\n"
                 "components, Euler characteristic, genus, and what import had to repair.");
  sub->add_option("FILE", opts->file, "mesh file (.off or .obj)")->required();
  sub->add_option("--weld", opts->weld,
                  "merge vertices closer than TOLERANCE first (an absolute distance, or 'auto', the\n"
                  "default and what simulate does: 1e-6 of the bounding-box diagonal); closes duplicated\n"
                  "UV seams")
      ->type_name("TOLERANCE");
  sub->add_flag("--no-weld", opts->no_weld, "report the file's own vertices, unwelded");
  sub->add_flag("--json", opts->json, "print one JSON object instead of the table");
  sub->footer("Exit status: 0 on success, 2 for a malformed file or bad option (message on stderr).");
  return {sub, [opts]() {
            const BuildOptions b = build_options(*opts);
            const PolygonSoup soup = io::read_mesh(opts->file);
            const TopologyReport r = diagnose_with_weld_note(soup, b);
            if (opts->json)
              std::cout << io::format_topology_report(r) << "\n";
            else
              print_human(opts->file, r);
            return 0;
          }};
}

}  // namespace malha::app
