#pragma once
// Two parallel sheets as one mesh, for the self-contact tests.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "malha/io/mesh_io.hpp"

namespace malha::testing {

// Two n x n sheets in horizontal planes, the first of side L, the second of side `upper` L,
// `gap` above the first and shifted by `shift` in x and z (so that its nodes lie over the
// first's faces), written as an OBJ in the temporary directory (removed at exit).
inline std::string two_sheets(int n, double L, double gap, double shift, double upper = 1) {
  PolygonSoup s;
  s.positions.resize(2 * n * n, 3);
  for (int sheet = 0; sheet < 2; ++sheet)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double l = sheet ? upper * L : L;
        s.positions.row(sheet * n * n + i * n + j) << -l / 2 + l * j / (n - 1) + sheet * shift, sheet * gap,
            -l / 2 + l * i / (n - 1) + sheet * shift;
      }
  for (int sheet = 0; sheet < 2; ++sheet)
    for (int i = 0; i + 1 < n; ++i)
      for (int j = 0; j + 1 < n; ++j) {
        const std::uint32_t a = static_cast<std::uint32_t>(sheet * n * n + i * n + j);
        s.add_face({a, a + static_cast<std::uint32_t>(n), a + static_cast<std::uint32_t>(n) + 1, a + 1});
      }
  struct Written {
    std::vector<std::string> paths;
    ~Written() {
      for (const std::string& p : paths) std::remove(p.c_str());
    }
  };
  static Written written;
  const std::string path = (std::filesystem::temp_directory_path() / ("malha_self_contact_" + std::to_string(::getpid()) + "_" +
                                                        std::to_string(written.paths.size()) + ".obj"))
                               .string();
  io::write_mesh(path, s);
  written.paths.push_back(path);
  return path;
}

}  // namespace malha::testing
