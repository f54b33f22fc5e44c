#include "malha/io/vtk_io.hpp"

#include <cmath>
#include <cstdio>

#include "malha/io/version.hpp"
#include "malha/topology/error.hpp"

namespace malha::io {

namespace {

// Shortest text that reads back to the same double (%.17g), NaN as VTK's reader spells it.
void put(std::string& out, double x) {
  if (std::isnan(x)) {
    out += "nan";
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  out += buf;
}

void put_field(std::string& out, const VtkField& f, std::size_t count, std::size_t padding) {
  if (f.values.size() != count * static_cast<std::size_t>(f.components))
    throw Error("VTK field '" + f.name + "' has " + std::to_string(f.values.size()) + " values for " + std::to_string(count) +
                " entries of " + std::to_string(f.components));
  out += "        <DataArray type=\"Float64\" Name=\"" + f.name + "\" NumberOfComponents=\"" + std::to_string(f.components) +
         "\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < f.values.size(); ++i) {
    put(out, f.values[i]);
    out += (i + 1) % static_cast<std::size_t>(f.components) == 0 ? '\n' : ' ';
  }
  for (std::size_t i = 0; i < padding * static_cast<std::size_t>(f.components); ++i) out += "nan\n";
  out += "        </DataArray>\n";
}

}  // namespace

std::string format_vtu(const VtkFrame& frame) {
  const PolygonSoup& s = *frame.surface;
  const std::size_t points = static_cast<std::size_t>(s.positions.rows()), faces = s.num_faces();
  const std::size_t cells = faces + frame.lines.size();
  std::string out;
  out.reserve(64 * (points + cells));
  out += std::string("<?xml version=\"1.0\"?>\n<!-- written by malha ") + version() +
         " -->\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"" + std::to_string(points) + "\" NumberOfCells=\"" +
         std::to_string(cells) + "\">\n";
  out += "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < points; ++i)
    for (int k = 0; k < 3; ++k) {
      put(out, s.positions(static_cast<Eigen::Index>(i), k));
      out += k == 2 ? '\n' : ' ';
    }
  out += "        </DataArray>\n      </Points>\n      <Cells>\n";
  out += "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t f = 0; f < faces; ++f) {
    for (std::uint32_t k = s.face_start[f]; k < s.face_start[f + 1]; ++k)
      out += std::to_string(s.face_vertices[k]) + (k + 1 < s.face_start[f + 1] ? " " : "\n");
  }
  for (const auto& [a, b] : frame.lines) out += std::to_string(a) + " " + std::to_string(b) + "\n";
  out += "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  std::size_t offset = 0;
  for (std::size_t f = 0; f < faces; ++f) {
    offset += s.face_start[f + 1] - s.face_start[f];
    out += std::to_string(offset) + "\n";
  }
  for (std::size_t l = 0; l < frame.lines.size(); ++l) out += std::to_string(offset += 2) + "\n";
  // VTK cell types: 5 triangle, 9 quad, 7 polygon, 3 line.
  out += "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t f = 0; f < faces; ++f) {
    const std::uint32_t n = s.face_start[f + 1] - s.face_start[f];
    out += n == 3 ? "5\n" : n == 4 ? "9\n" : "7\n";
  }
  for (std::size_t l = 0; l < frame.lines.size(); ++l) out += "3\n";
  out += "        </DataArray>\n      </Cells>\n      <PointData>\n";
  for (const VtkField& f : frame.point_fields) put_field(out, f, points, 0);
  out += "      </PointData>\n      <CellData>\n";
  for (const VtkField& f : frame.cell_fields) put_field(out, f, faces, frame.lines.size());
  out += "      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  return out;
}

std::string format_pvd(const std::vector<std::pair<double, std::string>>& entries) {
  std::string out = std::string("<?xml version=\"1.0\"?>\n<!-- written by malha ") + version() +
                    " -->\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& [t, file] : entries) {
    out += "    <DataSet timestep=\"";
    put(out, t);
    out += "\" part=\"0\" file=\"" + file + "\"/>\n";
  }
  out += "  </Collection>\n</VTKFile>\n";
  return out;
}

}  // namespace malha::io
