// An imported closed mesh inflated by a uniform pressure: its seams are welded on import and
// stay closed while it grows. Prints the seams found, the enclosed volume before and after,
// and the largest gap between nodes that were one point at rest.
#include <iostream>

#include "malha/io/mesh_io.hpp"
#include "malha/solver/discretization/geometry.hpp"
#include "malha/solver/simulation.hpp"
#include "malha/topology/weld.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: inflate_mesh CLOSED_MESH.off|.obj\n";
    return 2;
  }
  try {
    const malha::PolygonSoup soup = malha::io::read_mesh(argv[1]);
    const malha::WeldResult welded = malha::weld_vertices(soup, malha::default_weld_tolerance(soup.positions));
    const malha::SeamReport seams = malha::find_seams(soup, welded.soup);
    std::cout << "seams: " << seams.edges << " edges in " << seams.curves << " curves\n";

    malha::ProblemOptions options;
    options.surface = malha::MeshSurfaceOptions{soup, argv[1]};  // welded with the default tolerance
    options.material.eta = {2.0, 2.0, 2.0};  // isotropic: any closed mesh, texture coordinates or not
    options.material.density = 0.05;
    options.material.damping = 0.2;
    options.gravity = {0, 0, 0};
    options.pressure = 0.8;  // Pa, along the outward normal
    options.integrator = malha::IntegratorKind::quasi_newton;
    options.dt = 0.004;
    const auto problem = malha::build_problem(options);
    if (!problem->closed) throw malha::Error(std::string(argv[1]) + ": not a closed surface, pressure needs one");

    malha::Simulation simulation(problem);
    malha::State state = problem->initial_state();
    const double before = malha::enclosed_volume(problem->faces, state.R);
    simulation.run(state, 100);
    const double after = malha::enclosed_volume(problem->faces, state.R);
    std::cout << problem->description << ": volume " << before << " -> " << after << " m^3 after " << state.t
              << " s, largest seam gap " << problem->max_seam_gap(state.R) << " m\n";
    return after > before ? 0 : 1;  // a pressurised closed surface that did not grow is a failure
  } catch (const malha::Error& e) {
    std::cerr << "inflate_mesh: " << e.what() << "\n";
    return 2;
  }
}
