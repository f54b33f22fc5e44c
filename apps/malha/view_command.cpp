// `malha view DIR`: DIR/index.html, a page that plays a run's frames, with its data in chunk
// files beside it (viewer_*.js: three.js, the mesh, one per frame) that it loads as it shows
// them; `--serve` serves DIR on 127.0.0.1. `malha render DIR`: a PNG of that page drawn by
// headless Chromium, so pictures come from the same code a user looks at.
#include <fcntl.h>
#include <unistd.h>
#include <sys/wait.h>

#include <cctype>
#include <chrono>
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
#include "apps/malha/serve.hpp"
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

std::string base64(const unsigned char* b, std::size_t n) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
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

// Float32 or Uint32 values as the page's typed arrays read them (little-endian, as written).
template <class T>
std::string base64(const std::vector<T>& values) {
  static_assert(sizeof(T) == 4);
  return base64(reinterpret_cast<const unsigned char*>(values.data()), values.size() * sizeof(T));
}

std::string three_dir() {
  const char* d = std::getenv("MALHA_THREE_DIR");
  return d ? d : "/usr/share/javascript/three";
}

std::string read_script(const std::string& path) {
  if (!fs::is_regular_file(path))
    throw Error(path + ": missing; the viewer copies three.js from Debian's libjs-three (apt-get install libjs-three, "
                       "or set MALHA_THREE_DIR)");
  return io::read_file(path);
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

namespace {

// Text for inside a <script>: "</script" ends the element and "<!--" followed by "<script"
// changes how the rest is read, so every < and > goes as a JSON escape (JSON has them only
// inside strings).
std::string script_safe(const json& data) {
  std::string out;
  for (const char c : data.dump()) {
    if (c == '<') out += "\\u003c";
    else if (c == '>') out += "\\u003e";
    else out += c;
  }
  return out;
}

std::string frame_chunk_name(long k) {
  char name[40];
  std::snprintf(name, sizeof name, "viewer_frame_%05ld.js", k);
  return name;
}

// A chunk is a classic script that hands its data to the page: <script src> loads it from disk
// (a file:// page may not fetch) and from `malha view --serve` alike.
void write_chunk(io::RunDirectory& directory, const std::string& name, const std::string& kind, long index,
                 const std::string& data, const std::string& generation) {
  io::write_file_atomically(directory.file(name), "MALHA_CHUNK(\"" + kind + "\", " + std::to_string(index) + ", " + data +
                                                      ", \"" + generation + "\");\n");
}

// Chunks are made again by another `malha view`: not worth an fsync each (two per file).
struct NotDurable {
  bool was = io::durable_writes();
  NotDurable() { io::set_durable_writes(false); }
  ~NotDurable() { io::set_durable_writes(was); }
  NotDurable(const NotDurable&) = delete;
  NotDurable& operator=(const NotDurable&) = delete;
};

// The surface's triangles, fixed points, seams, each obstacle's drawing and its pose at every
// frame, and the frames' times: what every frame shares.
json mesh_chunk(const RunFrames& run, const PolygonSoup& first, const std::optional<io::FrameFields>& fields) {
  json mesh;
  std::vector<std::uint32_t> triangles;
  for (std::size_t f = 0; f < first.num_faces(); ++f)
    for (std::uint32_t k = first.face_start[f] + 1; k + 1 < first.face_start[f + 1]; ++k)
      triangles.insert(triangles.end(), {first.face_vertices[first.face_start[f]], first.face_vertices[k], first.face_vertices[k + 1]});
  mesh["triangles"] = base64(triangles);
  json fixed = json::array(), seams = json::array();
  if (fields) {
    const std::size_t n = static_cast<std::size_t>(first.positions.rows());
    for (std::size_t i = 0; i < n; ++i)
      if (fields->fixed()[i]) fixed.push_back(i);
    for (const auto& [a, b] : fields->seam_lines()) {
      seams.push_back(a);
      seams.push_back(b);
    }
  }
  mesh["fixed"] = fixed;
  mesh["seams"] = seams;
  mesh["times"] = run.times;
  json obstacle_list = json::array();
  static const std::vector<Obstacle> none;
  for (const Obstacle& o : run.problem ? run.problem->obstacles : none) {
    const ObstacleDrawing& d = o.drawing();
    std::vector<float> vertices;
    for (Eigen::Index i = 0; i < d.vertices.rows(); ++i)
      for (int c = 0; c < 3; ++c) vertices.push_back(static_cast<float>(d.vertices(i, c)));
    json poses = json::array();
    for (const double t : run.times) {
      const Eigen::Matrix<double, 3, 4> m = o.pose(t);
      json row = json::array();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) row.push_back(m(r, c));
      poses.push_back(row);
    }
    obstacle_list.push_back(
        {{"vertices", base64(vertices)}, {"triangles", base64(d.triangles)}, {"smooth", d.smooth}, {"poses", poses}});
  }
  mesh["obstacles"] = obstacle_list;
  return mesh;
}

// Frame k: Float32 positions, then stretch, then (with obstacles) the obstacle distance and
// (with self-contact) the self-contact distance, per vertex.
std::string frame_data(const RunFrames& run, const PolygonSoup& f, long k, const std::optional<io::FrameFields>& fields) {
  const std::size_t n = static_cast<std::size_t>(f.positions.rows());
  std::vector<float> values;
  values.reserve(6 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) values.push_back(static_cast<float>(f.positions(static_cast<Eigen::Index>(i), c)));
  const std::vector<double> stretch = fields ? fields->stretch_ratio(f) : std::vector<double>(n, 1.0);
  for (const double s : stretch) values.push_back(static_cast<float>(s));
  if (run.problem && !run.problem->obstacles.empty())
    for (const double d : io::FrameFields::contact_distance(f, run.problem->obstacles, run.times[static_cast<std::size_t>(k)]))
      values.push_back(static_cast<float>(d));
  if (fields && fields->problem().self_contact)
    for (const double d : fields->self_contact_distance(f, run.times[static_cast<std::size_t>(k)]))
      values.push_back(static_cast<float>(d));
  return "\"" + base64(values) + "\"";
}

}  // namespace

/// Writes the run's DIR/index.html and the chunks it loads beside it; returns the page's path.
/// The page holds the summary and a few counts only; a frame is read (as a chunk file) when it
/// is shown, so the page's size does not grow with the run.
std::string write_viewer(const RunFrames& run) {
  const std::string& dir = run.dir;
  const long frames = run.frames;
  const std::string three = read_script(three_dir() + "/three.min.js");
  const std::string orbit = read_script(three_dir() + "/examples/js/controls/OrbitControls.js");
  const PolygonSoup first = run.read_frame(0);
  const std::size_t n = static_cast<std::size_t>(first.positions.rows());
  std::optional<io::FrameFields> fields;
  if (run.problem) fields.emplace(*run.problem);

  io::RunDirectory directory(dir, false, true);  // refused while a run writes there; listed in its manifest
  // The page goes first and comes back last: a view that fails midway leaves no page in front
  // of a mix of old and new chunks. Each chunk carries this view's generation, which the page
  // checks, so no chunk of another view is taken for one of its own.
  std::filesystem::remove(directory.file("index.html"));
  const std::string generation = std::to_string(std::chrono::system_clock::now().time_since_epoch().count()) + "-" +
                                 std::to_string(::getpid());
  const NotDurable chunks_not_synced;
  io::write_file_atomically(directory.file("viewer_three.js"), three);
  io::write_file_atomically(directory.file("viewer_orbit.js"), orbit);
  write_chunk(directory, "viewer_mesh.js", "mesh", 0, script_safe(mesh_chunk(run, first, fields)), generation);
  for (long k = 0; k < frames; ++k) {
    const PolygonSoup f = k == 0 ? first : run.read_frame(k);
    if (static_cast<std::size_t>(f.positions.rows()) != n) throw Error(run.frame_path(k) + ": a different vertex count than frame 0");
    write_chunk(directory, frame_chunk_name(k), "frame", k, frame_data(run, f, k, fields), generation);
  }

  json data;
  data["summary"] = run.summary;
  data["n"] = n;
  data["frames"] = frames;
  data["has_obstacles"] = run.problem && !run.problem->obstacles.empty();
  data["has_self_contact"] = fields && fields->problem().self_contact;
  data["up"] = up_axis(run.problem.get());
  data["notes"] = run.notes;
  data["generation"] = generation;
  std::string page = kViewerHtml;
  const std::string mark = "/*MALHA_DATA*/";
  const std::size_t p = page.find(mark);
  if (p == std::string::npos) throw Error("viewer template lacks " + mark);
  page.replace(p, mark.size(), script_safe(data));
  const std::string out = directory.file("index.html");
  io::set_durable_writes(chunks_not_synced.was);  // the page is durable when writes are
  io::write_file_atomically(out, page);            // last: a page never names chunks not yet written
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
  const RunFrames run = read_run(o.dir);
  {
    const bool obstacles = run.problem && !run.problem->obstacles.empty();
    const bool self_contact = run.problem && run.problem->self_contact;
    if ((o.field == "contact_distance" && !obstacles) || (o.field == "self_contact_distance" && !self_contact))
      throw Error("--field " + o.field + ": the run has no " + (o.field == "contact_distance" ? "obstacles" : "self-contact") +
                  (run.problem ? "" : " that can be shown (its scene could not be read)"));
  }
  const long frames = run.frames;
  const std::string page = fs::absolute(write_viewer(run)).string();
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

// The files a served view gives out: the page and its chunks, nothing else of the run's.
bool viewer_file(const std::string& name) {
  return name == "index.html" || (name.rfind("viewer_", 0) == 0 && name.size() > 10 && name.compare(name.size() - 3, 3, ".js") == 0);
}

Command add_view_command(CLI::App& app) {
  struct ViewOptions {
    std::string dir;
    bool serve = false;
    int port = 0;
  };
  auto o = std::make_shared<ViewOptions>();
  CLI::App* sub = app.add_subcommand("view", "Write DIR/index.html: a page that plays the run's frames (time slider, play, orbit\n"
                                             "camera, obstacles, fixed points, seams, colour by stretch, speed or contact distance,\n"
                                             "the run's summary), with its data beside it in DIR/viewer_*.js, loaded as frames\n"
                                             "are shown. Open it from disk (no network needed), or with --serve.");
  sub->add_option("DIR", o->dir, "a run directory (malha simulate --out DIR)")->required();
  CLI::Option* serve = sub->add_flag("--serve", o->serve, "then serve the page on 127.0.0.1 (its URL printed) until Ctrl-C or SIGTERM");
  sub->add_option("--port", o->port, "with --serve: the port (default: a free one)")->check(CLI::Range(0, 65535))->needs(serve);
  return {sub, [o]() {
            const std::string page = write_viewer(read_run(o->dir));
            if (!o->serve) {
              std::cout << page << "\n";
              return 0;
            }
            return serve_directory(o->dir, "index.html", o->port, viewer_file);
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
