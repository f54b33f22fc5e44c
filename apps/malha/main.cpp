// malha: simulate physically based deformation of elastic surfaces.
#include <iostream>
#include <vector>

#include "apps/malha/commands.hpp"
#include "malha/topology/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "malha - elastically deformable surfaces: Terzopoulos's simplified model with fixed\n"
      "points, seam-correct discontinuities and collisions against sampled obstacles."};
  app.require_subcommand(1);
  const std::vector<malha::app::Command> commands = {
      malha::app::add_inspect_command(app),
      malha::app::add_simulate_command(app),
      malha::app::add_view_command(app),
      malha::app::add_render_command(app),
      malha::app::add_sweep_command(app),
      malha::app::add_collect_command(app),
      malha::app::add_generate_command(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : malha::app::kExitBadInput;
  }
  try {
    for (const auto& c : commands)
      if (c.subcommand->parsed()) return c.run();
  } catch (const malha::Error& e) {
    std::cerr << "malha: " << e.what() << "\n";
    return malha::app::kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "malha: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "malha: internal error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
