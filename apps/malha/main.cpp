// malha: simulate physically based deformation of elastic surfaces.
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "apps/malha/commands.hpp"
#include "malha/io/version.hpp"
#include "malha/topology/error.hpp"

namespace {

// A message as the terminal gets it: control bytes (an ESC, a newline in a file name) as \xNN,
// so that a path cannot move the cursor or forge a line of output.
std::string terminal_safe(const std::string& message) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (const char ch : message) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) out += std::string("\\x") + hex[c >> 4] + hex[c & 15];
    else out += ch;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "malha - elastically deformable surfaces: Terzopoulos's simplified model with fixed\n"
      "points, seam-correct discontinuities and collisions against sampled obstacles."};
  app.set_version_flag("--version", std::string("malha ") + malha::io::version());
  app.require_subcommand(1);
  const std::vector<malha::app::Command> commands = {
      malha::app::add_inspect_command(app),
      malha::app::add_simulate_command(app),
      malha::app::add_view_command(app),
      malha::app::add_render_command(app),
      malha::app::add_export_command(app),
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
    std::cerr << "malha: " << terminal_safe(e.what()) << "\n";
    return malha::app::kExitBadInput;
  } catch (const std::filesystem::filesystem_error& e) {
    // A directory the run cannot create or write (read-only, no space): the user's to fix.
    std::cerr << "malha: " << terminal_safe(e.path1().string()) << ": " << terminal_safe(e.code().message()) << "\n";
    return malha::app::kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "malha: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "malha: internal error: " << terminal_safe(e.what()) << "\n";
    return 1;
  }
  return 1;
}
