#pragma once
// Frames for ParaView: VTK XML UnstructuredGrid files (.vtu, ASCII) with per-vertex and
// per-cell fields, and the .pvd collection that lists them with their simulated times.
#include <string>
#include <utility>
#include <vector>

#include "malha/topology/polygon_soup.hpp"

namespace malha::io {

/// A named field: `components` values per point (or cell), point after point.
struct VtkField {
  std::string name;
  int components = 1;
  std::vector<double> values;
};

/// One frame: the surface's polygons, a set of line cells after them (the seams), and fields.
/// Cell fields have one value per polygon; the line cells get NaN ("no value") in them.
struct VtkFrame {
  const PolygonSoup* surface = nullptr;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> lines;
  std::vector<VtkField> point_fields, cell_fields;
};

/// The .vtu text of a frame. Throws Error when a field's size does not match.
std::string format_vtu(const VtkFrame& frame);

/// A .pvd collection: (time, file name relative to the .pvd) in order.
std::string format_pvd(const std::vector<std::pair<double, std::string>>& entries);

}  // namespace malha::io
