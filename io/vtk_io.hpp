#pragma once
// Frames for ParaView: VTK XML UnstructuredGrid files (.vtu) with per-vertex and per-cell
// fields and the frame's time (field data TimeValue), and the .pvd collection that lists them
// with their simulated times. Binary by default: the arrays appended raw after the XML,
// zlib-compressed in 32 KiB blocks (VTK's vtkZLibDataCompressor, UInt64 headers), which
// ParaView, VTK and meshio read; ASCII on request.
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

/// One frame: the surface's polygons (a polygon of one corner is a vertex cell, of two a line:
/// a point set is a soup of one-corner faces), a set of line cells after them (the seams), and
/// fields.
/// Cell fields have one value per polygon; the line cells get NaN ("no value") in them.
struct VtkFrame {
  const PolygonSoup* surface = nullptr;
  double time = 0;  ///< simulated time, as the file's TimeValue
  std::vector<std::pair<std::uint32_t, std::uint32_t>> lines;
  std::vector<VtkField> point_fields, cell_fields;
};

enum class VtkEncoding { binary, ascii };

/// The .vtu file of a frame. Throws Error when a field's size does not match.
std::string format_vtu(const VtkFrame& frame, VtkEncoding encoding = VtkEncoding::binary);

/// A .pvd collection: (time, file name relative to the .pvd) in order.
std::string format_pvd(const std::vector<std::pair<double, std::string>>& entries);

}  // namespace malha::io
