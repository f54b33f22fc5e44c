#pragma once
// A closed box as an OBJ mesh (six quads), for mesh-obstacle tests.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "malha/io/mesh_io.hpp"

namespace malha::testing {

// The box [lo, hi], written to the temporary directory as NAME.obj; returns its path.
inline std::string box_obj(const std::array<double, 3>& lo, const std::array<double, 3>& hi, const std::string& name) {
  PolygonSoup s;
  s.positions.resize(8, 3);
  for (int i = 0; i < 8; ++i) s.positions.row(i) << (i & 1 ? hi : lo)[0], (i & 2 ? hi : lo)[1], (i & 4 ? hi : lo)[2];
  for (const auto& f : {std::vector<std::uint32_t>{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}})
    s.add_face(f);
  const std::string path = (std::filesystem::temp_directory_path() / ("malha_" + name + ".obj")).string();
  io::write_mesh(path, s);
  return path;
}

}  // namespace malha::testing
