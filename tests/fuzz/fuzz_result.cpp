// libFuzzer harness: any bytes as the result.json files of a sweep's three entries (a run, the
// reference and its check), read back by `malha collect`. collect_sweep() must write
// results.csv or throw an Error, never index past a trajectory whose node counts or sample
// times were edited. The input holds up to three results separated by a line "----"; an entry
// without its own part gets the last one. Each entry's trajectory.f64 is sized as its result
// says (when it says so plausibly), so edited grids reach the comparison with the reference.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/malha/sweep.hpp"
#include "malha/io/mesh_io.hpp"

namespace fs = std::filesystem;

namespace {

// A sweep of tests/fuzz/result_scene.json (a 4 x 4 sheet, 4 steps of 0.01 s): explicit at
// 0.01 s, two samples, and the two reference runs. Its seeds are the results `malha sweep`
// writes for the same plan (quickstart.sh).
std::string sweep_directory() {
  static const std::string dir = [] {
    malha::io::set_durable_writes(false);  // results.csv is written at every input
    const fs::path d = fs::temp_directory_path() / ("malha-fuzz-result-" + std::to_string(::getpid()));
    fs::create_directories(d);
    const std::string scene = MALHA_FUZZ_RESULT_SCENE_FILE;
    malha::app::SweepChoices c;
    c.methods = {malha::app::parse_sweep_method("explicit")};
    c.dts = {0.01};
    c.samples = 2;
    const malha::app::SweepPlan plan = malha::app::plan_sweep(scene, c);
    malha::io::write_file_atomically((d / "manifest.json").string(), malha::app::plan_to_json(plan).dump(1) + "\n");
    return d.string();
  }();
  return dir;
}

std::vector<std::string> parts_of(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t from = 0;
  for (std::size_t at; parts.size() < 2 && (at = text.find("\n----\n", from)) != std::string::npos; from = at + 6)
    parts.push_back(text.substr(from, at - from));
  parts.push_back(text.substr(from));
  while (parts.size() < 3) parts.push_back(parts.back());
  return parts;
}

// Doubles the result's own counts call for, when they are small; otherwise a 4 x 4 grid's.
std::size_t trajectory_doubles(const std::string& result) {
  const nlohmann::json j = nlohmann::json::parse(result, nullptr, false);
  if (j.is_object() && j.contains("nodes") && j["nodes"].is_number_integer() && j.contains("sample_times") &&
      j["sample_times"].is_array()) {
    const double n = j["nodes"].get<double>() * static_cast<double>(j["sample_times"].size()) * 3;
    if (n >= 0 && n <= 1e5) return static_cast<std::size_t>(n);
  }
  return 2 * 16 * 3;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string dir = sweep_directory();
  const std::vector<std::string> parts = parts_of(std::string(reinterpret_cast<const char*>(data), size));
  for (int k = 0; k < 3; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "runs/%04d", k);
    const fs::path entry = fs::path(dir) / name;
    fs::create_directories(entry);
    const std::string& result = parts[static_cast<std::size_t>(k)];
    std::ofstream(entry / "result.json", std::ios::binary | std::ios::trunc) << result;
    std::vector<double> xyz(trajectory_doubles(result));
    for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = std::sin(static_cast<double>(i));
    std::ofstream(entry / "trajectory.f64", std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(xyz.data()), static_cast<std::streamsize>(xyz.size() * sizeof(double)));
  }
  try {
    (void)malha::app::collect_sweep(dir);
  } catch (const malha::Error&) {
  }
  return 0;
}
