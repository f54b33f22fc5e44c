#include "malha/io/gltf_io.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "malha/topology/error.hpp"

namespace malha::io {

namespace {

using json = nlohmann::json;

// glTF's constants.
constexpr int kFloat = 5126, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kTriangles = 4;

// The binary chunk and the JSON that describes it, grown together: each added array becomes a
// buffer view and an accessor, 4-byte aligned.
struct Builder {
  json gltf;
  std::string bin;

  int accessor(const void* data, std::size_t bytes, std::size_t count, const char* type, int component, int target,
               const json& min = nullptr, const json& max = nullptr) {
    while (bin.size() % 4) bin.push_back('\0');
    json view = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
    if (target) view["target"] = target;
    bin.append(static_cast<const char*>(data), bytes);
    gltf["bufferViews"].push_back(view);
    json a = {{"bufferView", gltf["bufferViews"].size() - 1}, {"componentType", component}, {"count", count}, {"type", type}};
    if (!min.is_null()) a["min"] = min;
    if (!max.is_null()) a["max"] = max;
    gltf["accessors"].push_back(a);
    return static_cast<int>(gltf["accessors"].size() - 1);
  }

  // Float32 VEC3 positions with the bounds glTF requires of POSITION accessors.
  int positions(const std::vector<float>& xyz) {
    json lo = json::array(), hi = json::array();
    for (int c = 0; c < 3; ++c) {
      float a = std::numeric_limits<float>::infinity(), b = -a;
      for (std::size_t i = static_cast<std::size_t>(c); i < xyz.size(); i += 3) {
        a = std::min(a, xyz[i]);
        b = std::max(b, xyz[i]);
      }
      if (xyz.empty()) a = b = 0;
      lo.push_back(a);
      hi.push_back(b);
    }
    return accessor(xyz.data(), xyz.size() * sizeof(float), xyz.size() / 3, "VEC3", kFloat, kArrayBuffer, lo, hi);
  }

  int scalars(const std::vector<float>& v, bool bounds) {
    json lo = nullptr, hi = nullptr;
    if (bounds && !v.empty()) {
      lo = json::array({*std::min_element(v.begin(), v.end())});
      hi = json::array({*std::max_element(v.begin(), v.end())});
    }
    return accessor(v.data(), v.size() * sizeof(float), v.size(), "SCALAR", kFloat, 0, lo, hi);
  }
};

std::vector<float> as_float(const Points& P) {
  std::vector<float> out(static_cast<std::size_t>(3 * P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    for (int c = 0; c < 3; ++c) out[static_cast<std::size_t>(3 * i + c)] = static_cast<float>(P(i, c));
  return out;
}

// A triangle primitive over float32 positions `xyz`, its indices checked.
json triangles(Builder& b, const std::vector<float>& xyz, const std::vector<std::uint32_t>& indices) {
  const std::size_t n = xyz.size() / 3;
  for (const std::uint32_t v : indices)
    if (v >= n) throw Error("glTF: a triangle names vertex " + std::to_string(v) + " of " + std::to_string(n));
  std::uint32_t least = 0, most = 0;
  if (!indices.empty()) {
    least = *std::min_element(indices.begin(), indices.end());
    most = *std::max_element(indices.begin(), indices.end());
  }
  const int at = b.accessor(indices.data(), indices.size() * 4, indices.size(), "SCALAR", kUnsignedInt, kElementArrayBuffer,
                            json::array({least}), json::array({most}));
  return {{"attributes", {{"POSITION", b.positions(xyz)}}}, {"indices", at}, {"mode", kTriangles}};
}

// The surface: frame 0 as the base, every later frame a morph target (its difference from frame
// 0), and the weights that play them: at frame k's time target k alone at 1.
void add_surface(const GltfRun& run, Builder& b, const std::vector<float>& times) {
  const std::size_t n = static_cast<std::size_t>(run.frames[0].rows()), f = run.frames.size();
  const std::vector<float> base = as_float(run.frames[0]);
  json primitive = triangles(b, base, run.triangles);
  json targets = json::array();
  for (std::size_t k = 1; k < f; ++k) {
    if (static_cast<std::size_t>(run.frames[k].rows()) != n) throw Error("glTF: frame " + std::to_string(k) + " has another vertex count");
    std::vector<float> delta = as_float(run.frames[k]);
    for (std::size_t i = 0; i < delta.size(); ++i) delta[i] -= base[i];
    targets.push_back({{"POSITION", b.positions(delta)}});
  }
  json mesh = {{"name", "surface"}, {"primitives", json::array({primitive})}};
  if (f > 1) {
    mesh["primitives"][0]["targets"] = targets;
    mesh["weights"] = std::vector<float>(f - 1, 0.0f);
  }
  b.gltf["meshes"].push_back(mesh);
  b.gltf["nodes"].push_back({{"name", "surface"}, {"mesh", b.gltf["meshes"].size() - 1}});
  if (f < 2) return;
  std::vector<float> weights(f * (f - 1), 0.0f);
  for (std::size_t k = 1; k < f; ++k) weights[k * (f - 1) + (k - 1)] = 1.0f;
  json& animation = b.gltf["animations"][0];
  const int input = animation["samplers"].empty() ? b.scalars(times, true) : animation["samplers"][0]["input"].get<int>();
  animation["samplers"].push_back({{"input", input}, {"output", b.scalars(weights, false)}, {"interpolation", "LINEAR"}});
  animation["channels"].push_back(
      {{"sampler", animation["samplers"].size() - 1}, {"target", {{"node", b.gltf["nodes"].size() - 1}, {"path", "weights"}}}});
}

// glTF's rotation (x, y, z, w) of a rotation matrix.
std::vector<float> quaternion(const Eigen::Matrix3d& Q) {
  const Eigen::Quaterniond q(Q);
  return {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()), static_cast<float>(q.w())};
}

// Each obstacle: its shape as triangles, its pose at frame 0 as the node's, and translation and
// rotation channels when it moves.
void add_obstacles(const GltfRun& run, Builder& b, const std::vector<float>& times) {
  for (const GltfRun::Obstacle& o : run.obstacles) {
    if (o.poses.size() != run.frames.size()) throw Error("glTF: obstacle " + o.name + " has a pose per frame missing");
    b.gltf["meshes"].push_back({{"name", o.name}, {"primitives", json::array({triangles(b, as_float(o.vertices), o.triangles)})}});
    json node = {{"name", o.name}, {"mesh", b.gltf["meshes"].size() - 1}};
    const Eigen::Vector3d t0 = o.poses[0].col(3);
    node["translation"] = {t0.x(), t0.y(), t0.z()};
    node["rotation"] = quaternion(o.poses[0].leftCols<3>());
    b.gltf["nodes"].push_back(node);
    bool moves = false;
    for (const auto& p : o.poses) moves = moves || !p.isApprox(o.poses[0], 0.0);
    if (!moves || run.frames.size() < 2) continue;
    std::vector<float> translation, rotation;
    for (const auto& p : o.poses) {
      for (int c = 0; c < 3; ++c) translation.push_back(static_cast<float>(p(c, 3)));
      std::vector<float> q = quaternion(p.leftCols<3>());
      // q and -q are one rotation: keep consecutive keys on one side, so that a reader that
      // interpolates the components does not spin the obstacle the long way round.
      if (rotation.size() >= 4) {
        float dot = 0;
        for (int c = 0; c < 4; ++c) dot += q[static_cast<std::size_t>(c)] * rotation[rotation.size() - 4 + static_cast<std::size_t>(c)];
        if (dot < 0)
          for (float& x : q) x = -x;
      }
      rotation.insert(rotation.end(), q.begin(), q.end());
    }
    json& animation = b.gltf["animations"][0];
    const int input = animation["samplers"].empty() ? b.scalars(times, true) : animation["samplers"][0]["input"].get<int>();
    const int node_index = static_cast<int>(b.gltf["nodes"].size() - 1);
    const int tr = b.accessor(translation.data(), translation.size() * 4, o.poses.size(), "VEC3", kFloat, 0);
    const int ro = b.accessor(rotation.data(), rotation.size() * 4, o.poses.size(), "VEC4", kFloat, 0);
    for (const auto& [output, path] : {std::pair{tr, "translation"}, std::pair{ro, "rotation"}}) {
      animation["samplers"].push_back({{"input", input}, {"output", output}, {"interpolation", "LINEAR"}});
      animation["channels"].push_back(
          {{"sampler", animation["samplers"].size() - 1}, {"target", {{"node", node_index}, {"path", path}}}});
    }
  }
}

void put_u32(std::string& out, std::uint32_t x) {
  char b[4];
  std::memcpy(b, &x, 4);  // glb is little-endian, as every machine this builds on
  out.append(b, 4);
}

}  // namespace

std::string format_glb(const GltfRun& run) {
  if (run.frames.empty() || run.frames.size() != run.times.size()) throw Error("glTF: a time per frame, and at least one frame");
  std::vector<float> times;
  for (const double t : run.times) {
    times.push_back(static_cast<float>(t));
    if (times.size() > 1 && !(times.back() > times[times.size() - 2]))
      throw Error("glTF: frame times must increase (as float32): " + std::to_string(t));
  }
  Builder b;
  b.gltf = {{"asset", {{"version", "2.0"}, {"generator", run.generator}}},
            {"scene", 0},
            {"buffers", json::array()},
            {"bufferViews", json::array()},
            {"accessors", json::array()},
            {"meshes", json::array()},
            {"nodes", json::array()},
            {"animations", json::array({{{"name", "run"}, {"samplers", json::array()}, {"channels", json::array()}}})}};
  add_surface(run, b, times);
  add_obstacles(run, b, times);
  if (b.gltf["animations"][0]["channels"].empty()) b.gltf.erase("animations");
  json scene_nodes = json::array();
  for (std::size_t k = 0; k < b.gltf["nodes"].size(); ++k) scene_nodes.push_back(k);
  b.gltf["scenes"] = json::array({{{"nodes", scene_nodes}}});
  while (b.bin.size() % 4) b.bin.push_back('\0');
  b.gltf["buffers"].push_back({{"byteLength", b.bin.size()}});
  std::string text = b.gltf.dump();
  while (text.size() % 4) text.push_back(' ');
  if (12 + 8 + text.size() + 8 + b.bin.size() > 0xffffffffull)
    throw Error("glTF: the asset would be " + std::to_string(text.size() + b.bin.size()) +
                " bytes, more than a .glb can hold (4 GiB): export fewer frames (--every)");
  std::string out;
  put_u32(out, 0x46546C67);  // "glTF"
  put_u32(out, 2);
  put_u32(out, static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + b.bin.size()));
  put_u32(out, static_cast<std::uint32_t>(text.size()));
  put_u32(out, 0x4E4F534A);  // "JSON"
  out += text;
  put_u32(out, static_cast<std::uint32_t>(b.bin.size()));
  put_u32(out, 0x004E4942);  // "BIN"
  out += b.bin;
  return out;
}

}  // namespace malha::io
