// The topology report of an OFF or OBJ file, welded (as `malha inspect FILE --weld auto
// --json` prints it): counts, Euler characteristic, genus, seams and what import repaired.
#include <iostream>

#include "malha/io/mesh_io.hpp"
#include "malha/io/topology_json.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: topology_report MESH.off|MESH.obj\n";
    return 2;
  }
  try {
    const malha::PolygonSoup soup = malha::io::read_mesh(argv[1]);  // FILE:LINE: ... on bad input
    malha::BuildOptions options;
    options.weld_tolerance = -1.0;  // the default relative tolerance: closes duplicated UV seams
    const malha::TopologyReport report = malha::diagnose_surface(soup, options);
    std::cout << malha::io::format_topology_report(report) << "\n";
    return report.closed ? 0 : 1;
  } catch (const malha::Error& e) {
    std::cerr << "topology_report: " << e.what() << "\n";
    return 2;
  }
}
