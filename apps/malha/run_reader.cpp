#include "apps/malha/run_reader.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <sstream>

#include "malha/io/json_text_impl.hpp"
#include "malha/io/mesh_io.hpp"
#include "malha/io/scene.hpp"
#include "malha/io/vtu_reader.hpp"

namespace malha::app {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// A frame file of the run: OBJ if it wrote OBJ, else OFF, else VTU.
std::string frame_path(const std::string& dir, const json& summary, long k) {
  char name[32];
  bool obj = false, off = false, vtu = false;
  for (const auto& f : summary.at("frame_formats")) {
    obj = obj || f == "obj";
    off = off || f == "off";
    vtu = vtu || f == "vtu";
  }
  if (!obj && !off && !vtu) throw Error(dir + ": the run wrote no OBJ, OFF or VTU frames");
  std::snprintf(name, sizeof name, "frame_%05ld.%s", k, obj ? "obj" : off ? "off" : "vtu");
  return (fs::path(dir) / name).string();
}

// Each frame's simulated time: DIR/frames.csv, else frames.pvd, else from the step count.
std::vector<double> frame_times(const std::string& dir, const json& summary, long frames) {
  std::vector<double> t;
  // DIR/frames.csv (step,frame,t), when it lists every frame in order.
  const fs::path csv = fs::path(dir) / "frames.csv";
  if (fs::exists(csv)) {
    std::istringstream rows(io::read_file(csv.string()));
    std::string row;
    std::getline(rows, row);  // the header
    long step = 0, frame = 0;
    double time = 0;
    while (std::getline(rows, row) && std::sscanf(row.c_str(), "%ld,%ld,%lf", &step, &frame, &time) == 3 &&
           frame == static_cast<long>(t.size()) && std::isfinite(time))
      t.push_back(time);
    if (static_cast<long>(t.size()) == frames) return t;
    t.clear();
  }
  const fs::path pvd = fs::path(dir) / "frames.pvd";
  if (fs::exists(pvd)) {
    const std::string text = io::read_file(pvd.string());
    const std::regex entry("timestep=\"([^\"]+)\"");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), entry); it != std::sregex_iterator(); ++it)
      t.push_back(std::stod((*it)[1].str()));
    if (static_cast<long>(t.size()) == frames) return t;
    t.clear();
  }
  const double dt = summary.at("dt").get<double>();
  const long every = summary.value("output_every", 1L);
  for (long k = 0; k < frames; ++k) t.push_back(static_cast<double>(k * every) * dt);
  if (frames > 1) t.back() = std::min(t.back(), summary.at("simulated_seconds").get<double>());
  return t;
}

// The summary's fields the page uses, checked before any is used (a summary is a file anyone
// can edit): the frame count, and that its last frame is there before anything is allocated
// for them all. Returns the frame count.
long checked_summary(const json& summary, const std::string& file, const std::string& dir) {
  const io::JsonFields f(summary, "", file);
  if (!summary.is_object()) throw InputError(file, 0, "not a run summary (a JSON object)");
  const long frames = f.integer("frames", 0, 100000000);
  if (frames < 1) throw Error(dir + ": the run wrote no frames");
  if (!f.at("frame_formats").is_array()) f.fail("frame_formats", "expected an array of format names");
  for (const json& x : f.at("frame_formats"))
    if (!x.is_string()) f.fail("frame_formats", "expected an array of format names");
  f.finite("dt", 0);
  f.finite("simulated_seconds", 0);
  if (f.has("output_every")) f.integer("output_every", 1, 1000000000);
  if (f.has("scene")) f.string("scene");
  const std::string last = frame_path(dir, summary, frames - 1);
  if (!fs::is_regular_file(last)) f.fail("frames", std::to_string(frames) + ", but " + last + " is missing");
  return frames;
}

}  // namespace

std::string RunFrames::frame_path(long k) const { return app::frame_path(dir, summary, k); }

PolygonSoup RunFrames::read_frame(long k) const {
  const std::string path = frame_path(k);
  const bool vtu = path.size() > 4 && path.compare(path.size() - 4, 4, ".vtu") == 0;
  return vtu ? io::read_vtu_surface(path) : io::read_mesh(path);
}

RunFrames read_run(const std::string& dir) {
  RunFrames r;
  r.dir = dir;
  const fs::path summary_path = fs::path(dir) / "summary.json";
  if (!fs::is_regular_file(summary_path)) throw Error(dir + ": no summary.json: not a malha run directory");
  r.summary = io::parse_json(io::read_file(summary_path.string()), summary_path.string());
  r.frames = checked_summary(r.summary, summary_path.string(), dir);
  r.times = frame_times(dir, r.summary, r.frames);
  const std::string scene = r.summary.value("scene", std::string());
  try {
    io::Scene s = io::read_scene(scene);
    s.auto_integrator.reset();  // the integrator does not change what is drawn
    r.problem = io::build_problem(s);
  } catch (const Error& e) {
    r.notes.push_back("Fixed points, seams and obstacles are not shown: the scene could not be read (" + std::string(e.what()) +
                      ").");
  }
  if (r.problem) {
    const PolygonSoup first = r.read_frame(0);
    if (r.problem->output_dof.size() != static_cast<std::size_t>(first.positions.rows())) {
      r.notes.push_back("The scene " + scene + " no longer matches the frames; fixed points, seams and obstacles are not shown.");
      r.problem.reset();
    }
  }
  return r;
}

}  // namespace malha::app
