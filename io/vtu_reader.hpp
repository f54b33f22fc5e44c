#pragma once
// A surface read back from a .vtu frame that malha wrote (vtk_io.hpp), binary (appended raw,
// zlib-compressed) or ASCII: so a run written only as VTU can be viewed and exported.
// Only what the writer writes is read, and every count and offset is checked against the file
// before anything is allocated for it (a frame is a file anyone can edit).
#include <string>

#include "malha/topology/polygon_soup.hpp"

namespace malha::io {

/// The points and the polygon cells (triangles, quads, polygons) of FILE's UnstructuredGrid;
/// vertex and line cells (a frame's seam lines) are left out. Throws InputError naming the
/// file, the line of the element at fault and what is wrong.
PolygonSoup read_vtu_surface(const std::string& file);
/// The same from the file's text.
PolygonSoup parse_vtu_surface(const std::string& text, const std::string& file);

}  // namespace malha::io
