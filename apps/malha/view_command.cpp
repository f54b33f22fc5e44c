// `malha view DIR`: DIR/index.html, one self-contained page that plays a run's frames (three.js
// inlined, the frames as base64 Float32 data); `malha render DIR`: a PNG of that page drawn by
// headless Chromium, so pictures come from the same code a user looks at.
#include <fcntl.h>
#include <unistd.h>
#include <sys/wait.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "apps/malha/commands.hpp"
#include "apps/malha/run_reader.hpp"
#include "malha/io/json_text_impl.hpp"
#include "malha/io/paraview_output.hpp"
#include "malha/io/run_directory.hpp"
#include "malha/io/mesh_io.hpp"
#include "malha/io/scene.hpp"
#include "viewer_html.hpp"

namespace malha::app {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string base64(const std::vector<float>& values) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* b = reinterpret_cast<const unsigned char*>(values.data());
  const std::size_t n = values.size() * sizeof(float);
  std::string out;
  out.reserve(4 * ((n + 2) / 3));
  for (std::size_t i = 0; i < n; i += 3) {
    const unsigned v = (b[i] << 16) | ((i + 1 < n ? b[i + 1] : 0) << 8) | (i + 2 < n ? b[i + 2] : 0);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < n ? table[(v >> 6) & 63] : '=';
    out += i + 2 < n ? table[v & 63] : '=';
  }
  return out;
}

std::string three_dir() {
  const char* d = std::getenv("MALHA_THREE_DIR");
  return d ? d : "/usr/share/javascript/three";
}

std::string read_script(const std::string& path) {
  if (!fs::is_regular_file(path))
    throw Error(path + ": missing; the viewer inlines three.js from Debian's libjs-three (apt-get install libjs-three, "
                       "or set MALHA_THREE_DIR)");
  std::string text = io::read_file(path);
  // Inlined in a <script>: an end tag inside would end it early.
  for (std::size_t p = 0; (p = text.find("</script", p)) != std::string::npos;) text.replace(p, 2, "<\\/");
  return text;
}

}  // namespace

// The axis nearest to against gravity, as the camera's up ([0, 1, 0] without a problem or gravity).
json up_axis(const Problem* problem) {
  json up = {0, 1, 0};
  if (!problem || problem->gravity.norm() == 0) return up;
  Eigen::Index axis = 0;
  problem->gravity.cwiseAbs().maxCoeff(&axis);
  up = {0, 0, 0};
  up[static_cast<std::size_t>(axis)] = problem->gravity[axis] < 0 ? 1 : -1;
  return up;
}

/// Writes DIR/index.html; returns its path. `frames`, when given, receives the run's frame count.
std::string write_viewer(const std::string& dir, long* frame_count = nullptr) {
  const RunFrames run = read_run(dir);
  const json& summary = run.summary;
  const long frames = run.frames;
  if (frame_count) *frame_count = frames;
  const std::string three = read_script(three_dir() + "/three.min.js");
  const std::string orbit = read_script(three_dir() + "/examples/js/controls/OrbitControls.js");
  const std::vector<std::string>& notes = run.notes;
  const std::shared_ptr<const Problem>& problem = run.problem;
  const PolygonSoup first = io::read_mesh(run.frame_path(0));
  const std::size_t n = static_cast<std::size_t>(first.positions.rows());
  std::optional<io::FrameFields> fields;
  if (problem) fields.emplace(*problem);
  const std::vector<Obstacle> obstacles = problem ? problem->obstacles : std::vector<Obstacle>{};

  json data;
  data["summary"] = summary;
  data["n"] = n;
  json triangles = json::array();
  for (std::size_t f = 0; f < first.num_faces(); ++f)
    for (std::uint32_t k = first.face_start[f] + 1; k + 1 < first.face_start[f + 1]; ++k) {
      triangles.push_back(first.face_vertices[first.face_start[f]]);
      triangles.push_back(first.face_vertices[k]);
      triangles.push_back(first.face_vertices[k + 1]);
    }
  data["triangles"] = triangles;
  json fixed = json::array(), seams = json::array();
  if (fields) {
    for (std::size_t i = 0; i < n; ++i)
      if (fields->fixed()[i]) fixed.push_back(i);
    for (const auto& [a, b] : fields->seam_lines()) {
      seams.push_back(a);
      seams.push_back(b);
    }
  }
  data["fixed"] = fixed;
  data["seams"] = seams;
  data["has_obstacles"] = !obstacles.empty();
  data["up"] = up_axis(problem.get());
  const bool self_contact = fields && fields->problem().self_contact;
  data["has_self_contact"] = self_contact;
  const std::vector<double>& times = run.times;
  json frame_list = json::array();
  for (long k = 0; k < frames; ++k) {
    const PolygonSoup f = k == 0 ? first : io::read_mesh(run.frame_path(k));
    if (static_cast<std::size_t>(f.positions.rows()) != n) throw Error(run.frame_path(k) + ": a different vertex count than frame 0");
    std::vector<float> values;
    values.reserve(5 * n);
    for (std::size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) values.push_back(static_cast<float>(f.positions(static_cast<Eigen::Index>(i), c)));
    const std::vector<double> stretch = fields ? fields->stretch_ratio(f) : std::vector<double>(n, 1.0);
    for (double s : stretch) values.push_back(static_cast<float>(s));
    if (!obstacles.empty())
      for (double d : io::FrameFields::contact_distance(f, obstacles, times[static_cast<std::size_t>(k)])) values.push_back(static_cast<float>(d));
    if (self_contact)
      for (double d : fields->self_contact_distance(f)) values.push_back(static_cast<float>(d));
    frame_list.push_back({{"t", times[static_cast<std::size_t>(k)]}, {"data", base64(values)}});
  }
  data["frames"] = frame_list;
  json obstacle_list = json::array();
  for (const Obstacle& o : obstacles) {
    const Points samples = o.drawing_samples(20000);
    std::vector<float> values;
    for (Eigen::Index i = 0; i < samples.rows(); ++i)
      for (int c = 0; c < 3; ++c) values.push_back(static_cast<float>(samples(i, c)));
    json poses = json::array();
    for (double t : times) {
      const Eigen::Matrix<double, 3, 4> m = o.pose(t);
      json row = json::array();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) row.push_back(m(r, c));
      poses.push_back(row);
    }
    obstacle_list.push_back({{"samples", base64(values)}, {"poses", poses}});
  }
  data["obstacles"] = obstacle_list;
  data["notes"] = notes;
  // Inside <script>, "</script" ends the element and "<!--" followed by "<script" changes how
  // the rest is read: every < and > goes as a JSON escape (they can only be inside strings).
  std::string payload;
  for (const char c : data.dump()) {
    if (c == '<') payload += "\\u003c";
    else if (c == '>') payload += "\\u003e";
    else payload += c;
  }

  std::string page = kViewerHtml;
  auto fill = [&page](const std::string& mark, const std::string& text) {
    const std::size_t p = page.find(mark);
    if (p == std::string::npos) throw Error("viewer template lacks " + mark);
    page.replace(p, mark.size(), text);
  };
  fill("/*MALHA_THREE*/", three);
  fill("/*MALHA_ORBIT*/", orbit);
  fill("/*MALHA_DATA*/", payload);
  io::RunDirectory directory(dir, false, true);  // refused while a run writes there; listed in its manifest
  const std::string out = directory.file("index.html");
  io::write_file_atomically(out, page);
  return out;
}

namespace {

struct RenderOptions {
  std::string dir, out, frames, field = "none", range, up, title;
  long frame = -1;
  int width = 960, height = 720;
};

// "a,b" with finite a < b, as the page reads it.
std::string checked_range(const std::string& text) {
  const std::size_t comma = text.find(',');
  try {
    std::size_t used_a = 0, used_b = 0;
    if (comma == std::string::npos) throw std::invalid_argument("no comma");
    const std::string a_text = text.substr(0, comma), b_text = text.substr(comma + 1);
    const double a = std::stod(a_text, &used_a), b = std::stod(b_text, &used_b);
    if (used_a != a_text.size() || used_b != b_text.size() || !std::isfinite(a) || !std::isfinite(b) || !(a < b))
      throw std::invalid_argument("not a range");
    char out[64];
    std::snprintf(out, sizeof out, "%.17g,%.17g", a, b);
    return out;
  } catch (const std::exception&) {
    throw Error("--range: " + quote_token(text) + " is not two finite numbers a,b with a < b");
  }
}

// Every byte but letters and digits as %XX: the title reaches the page through the URL.
std::string url_encoded(const std::string& text) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (const char c : text) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (std::isalnum(u)) out += c;
    else out += {'%', hex[u >> 4], hex[u & 15]};
  }
  return out;
}

int render(const RenderOptions& o) {
  const std::string range = o.range.empty() ? std::string() : checked_range(o.range);
  long frames = 0;
  const std::string page = fs::absolute(write_viewer(o.dir, &frames)).string();
  auto check_frame = [&](long k, const char* option) {
    if (k >= frames) throw Error(std::string(option) + ": frame " + std::to_string(k) + " does not exist; the run has frames 0 to " + std::to_string(frames - 1));
  };
  if (o.frame >= 0) check_frame(o.frame, "--frame");
  if (!o.frames.empty() && std::regex_match(o.frames, std::regex("[0-9]{1,9}(,[0-9]{1,9})*"))) {
    std::stringstream list(o.frames);
    for (std::string k; std::getline(list, k, ',');) check_frame(std::stol(k), "--frames");
  }
  const fs::path out = fs::absolute(o.out);
  if (out.extension() != ".png") throw Error("--out: " + o.out + " is not a .png file");
  if (!fs::is_directory(out.parent_path())) throw Error("--out: " + out.parent_path().string() + " is not a directory");
  std::string hash = "render&field=" + o.field + "&width=" + std::to_string(o.width) + "&height=" + std::to_string(o.height);
  if (!range.empty()) hash += "&range=" + url_encoded(range);  // "1e+20": a '+' would read as a space
  if (!o.up.empty()) hash += "&up=" + o.up;
  if (!o.title.empty()) hash += "&title=" + url_encoded(o.title);
  if (!o.frames.empty()) {
    if (!std::regex_match(o.frames, std::regex("[0-9]{1,9}(,[0-9]{1,9})*"))) throw Error("--frames: '" + o.frames + "' is not a list like 0,10,20");
    hash += "&frames=" + o.frames;
  } else {
    hash += "&frame=" + std::to_string(o.frame < 0 ? 0 : o.frame);
  }
  const fs::path tmp = out.parent_path() / (out.filename().string() + ".tmp-malha.png");
  fs::remove(tmp);
  const std::string url = "file://" + page + "#" + hash;
  const std::string size = "--window-size=" + std::to_string(o.width) + "," + std::to_string(o.height);
  const std::string shot = "--screenshot=" + tmp.string();
  const pid_t pid = fork();
  if (pid < 0) throw Error("cannot start chromium");
  if (pid == 0) {
    // Software WebGL (SwiftShader): the same page on any machine, GPU or not.
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) {
      dup2(null, 1);
      dup2(null, 2);
    }
    execlp("chromium", "chromium", "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           "--hide-scrollbars", "--disable-gpu-sandbox", "--virtual-time-budget=20000", size.c_str(), shot.c_str(), url.c_str(),
           static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
    throw Error("chromium is not installed (apt-get install chromium): malha render draws through it");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !fs::is_regular_file(tmp)) {
    fs::remove(tmp);
    throw Error("chromium did not write the picture (exit status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  }
  fs::rename(tmp, out);
  std::cout << out.string() << "\n";
  return 0;
}

}  // namespace

Command add_view_command(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("view", "Write DIR/index.html: a page that plays the run's frames (time slider, play, orbit\n"
                                             "camera, obstacles, fixed points, seams, colour by stretch, speed or contact distance,\n"
                                             "the run's summary). Self-contained: open it from disk, no network needed.");
  sub->add_option("DIR", *dir, "a run directory (malha simulate --out DIR)")->required();
  return {sub, [dir]() {
            std::cout << write_viewer(*dir) << "\n";
            return 0;
          }};
}

Command add_render_command(CLI::App& app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* sub = app.add_subcommand("render", "Draw a run's frame (or frames side by side) to a PNG through the viewer page, with\n"
                                               "headless Chromium (Debian's chromium). Writes DIR/index.html too.");
  sub->add_option("DIR", o->dir, "a run directory")->required();
  sub->add_option("--out", o->out, "the PNG to write")->required();
  sub->add_option("--frame", o->frame, "the frame to draw (default 0)")->check(CLI::NonNegativeNumber);
  sub->add_option("--frames", o->frames, "frames side by side, e.g. 0,20,40 (in place of --frame)");
  sub->add_option("--field", o->field, "colour: none, stretch, speed, contact_distance, self_contact_distance")
      ->check(CLI::IsMember({"none", "stretch", "speed", "contact_distance", "self_contact_distance"}));
  sub->add_option("--range", o->range, "the colour bar's range a,b for every panel (default: the drawn frames' own)")
      ->type_name("A,B");
  sub->add_option("--up", o->up, "the camera's up axis (default: the axis nearest to against the scene's gravity)")
      ->check(CLI::IsMember({"x", "y", "z", "-x", "-y", "-z"}));
  sub->add_option("--title", o->title, "a line of text above the picture")->check([](const std::string& t) {
    return t.size() <= 200 ? std::string() : std::string("at most 200 characters");
  });
  sub->add_option("--width", o->width, "picture width in pixels")->check(CLI::Range(16, 8192));
  sub->add_option("--height", o->height, "picture height in pixels")->check(CLI::Range(16, 8192));
  return {sub, [o]() { return render(*o); }};
}

}  // namespace malha::app
