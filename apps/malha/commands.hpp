#pragma once
// The subcommands of the `malha` program. Each registers itself and its options on the CLI11
// app and returns the function that runs it once the command line is parsed.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>

#include "malha/topology/error.hpp"

namespace malha::app {

struct Command {
  CLI::App* subcommand;
  std::function<int()> run;  ///< exit code 0 on success; throws malha::Error on bad input
};

Command add_inspect_command(CLI::App& app);
Command add_simulate_command(CLI::App& app);
Command add_view_command(CLI::App& app);
Command add_render_command(CLI::App& app);
Command add_export_command(CLI::App& app);
Command add_sweep_command(CLI::App& app);
Command add_collect_command(CLI::App& app);
Command add_generate_command(CLI::App& app);

/// Refuses an --out that names anything already there (a dangling symlink included) unless
/// --overwrite: nothing a user has is replaced unasked.
inline void refuse_to_replace(const std::string& out, bool overwrite) {
  std::error_code ec;
  const bool exists = std::filesystem::exists(std::filesystem::symlink_status(out, ec));
  if (ec && ec != std::errc::no_such_file_or_directory) throw Error("--out " + out + ": " + ec.message());
  if (exists && !overwrite) throw Error("--out " + out + ": exists (pass --overwrite to replace it)");
}

/// Exit code for bad input (malformed file, bad option value).
constexpr int kExitBadInput = 2;

}  // namespace malha::app
