#include "malha/io/topology_json.hpp"

#include <nlohmann/json.hpp>

namespace malha::io {

std::string format_topology_report(const TopologyReport& r) {
  nlohmann::json j;
  j["vertices"] = r.vertices;
  j["edges"] = r.edges;
  j["faces"] = r.faces;
  j["boundary_loops"] = r.boundary_loops;
  j["components"] = r.components;
  j["euler_characteristic"] = r.euler_characteristic;
  j["genus"] = r.genus ? nlohmann::json(*r.genus) : nlohmann::json(nullptr);
  j["closed"] = r.closed;
  j["manifold"] = r.manifold;
  j["orientable"] = r.orientable;
  j["welded_vertices"] = r.welded_vertices;
  j["seam_edges"] = r.seam_edges;
  j["seam_curves"] = r.seam_curves;
  j["reoriented_faces"] = r.reoriented_faces;
  j["degenerate_faces"] = r.degenerate_faces;
  j["repeated_faces"] = r.repeated_faces;
  j["unreferenced_vertices"] = r.unreferenced_vertices;
  j["nonmanifold_edges"] = r.nonmanifold_edges;
  j["nonmanifold_vertices"] = r.nonmanifold_vertices;
  j["problems"] = r.problems;
  return j.dump(2);
}

}  // namespace malha::io
