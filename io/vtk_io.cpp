#include "malha/io/vtk_io.hpp"

#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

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
void put(std::string& out, std::int64_t x) { out += std::to_string(x); }
void put(std::string& out, std::uint8_t x) { out += std::to_string(static_cast<int>(x)); }

template <class T>
const char* vtk_type();
template <>
const char* vtk_type<double>() { return "Float64"; }
template <>
const char* vtk_type<std::int64_t>() { return "Int64"; }
template <>
const char* vtk_type<std::uint8_t>() { return "UInt8"; }

// `bytes` as vtkZLibDataCompressor writes them with UInt64 headers: the block count, the
// uncompressed block size, the last block's size when partial (else 0), each block's
// compressed size; then the blocks. Level 1: doubles barely compress further at higher levels.
void append_compressed(std::string& out, const void* data, std::size_t bytes) {
  constexpr std::size_t kBlock = 32768;
  const std::size_t blocks = (bytes + kBlock - 1) / kBlock;
  std::vector<std::uint64_t> header(3 + blocks);
  header[0] = blocks;
  header[1] = kBlock;
  header[2] = bytes % kBlock;
  std::string body;
  const auto* src = static_cast<const Bytef*>(data);
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t size = std::min(kBlock, bytes - b * kBlock);
    uLongf packed = compressBound(static_cast<uLong>(size));
    const std::size_t at = body.size();
    body.resize(at + packed);
    if (compress2(reinterpret_cast<Bytef*>(&body[at]), &packed, src + b * kBlock, static_cast<uLong>(size), 1) != Z_OK)
      throw Error("zlib could not compress a VTK array");
    body.resize(at + packed);
    header[3 + b] = packed;
  }
  out.append(reinterpret_cast<const char*>(header.data()), header.size() * sizeof(std::uint64_t));
  out += body;
}

// The file's XML and, binary, the appended data its arrays point into.
struct VtuWriter {
  VtkEncoding encoding;
  std::string xml, appended;

  // One DataArray of `values` (`per_tuple` to a line in ASCII) with the attributes `attributes`.
  template <class T>
  void array(const std::string& attributes, const std::vector<T>& values, std::size_t per_tuple) {
    xml += std::string("        <DataArray type=\"") + vtk_type<T>() + "\"" + attributes;
    if (encoding == VtkEncoding::binary) {
      xml += " format=\"appended\" offset=\"" + std::to_string(appended.size()) + "\"/>\n";
      append_compressed(appended, values.data(), values.size() * sizeof(T));
      return;
    }
    xml += " format=\"ascii\">\n";
    for (std::size_t i = 0; i < values.size(); ++i) {
      put(xml, values[i]);
      xml += (i + 1) % per_tuple == 0 ? '\n' : ' ';
    }
    xml += "        </DataArray>\n";
  }

  void field(const VtkField& f, std::size_t count, std::size_t padding) {
    if (f.values.size() != count * static_cast<std::size_t>(f.components))
      throw Error("VTK field '" + f.name + "' has " + std::to_string(f.values.size()) + " values for " + std::to_string(count) +
                  " entries of " + std::to_string(f.components));
    std::vector<double> values = f.values;
    values.resize(values.size() + padding * static_cast<std::size_t>(f.components), std::nan(""));
    array(" Name=\"" + f.name + "\" NumberOfComponents=\"" + std::to_string(f.components) + "\"", values,
          static_cast<std::size_t>(f.components));
  }
};

}  // namespace

std::string format_vtu(const VtkFrame& frame, VtkEncoding encoding) {
  const PolygonSoup& s = *frame.surface;
  const std::size_t points = static_cast<std::size_t>(s.positions.rows()), faces = s.num_faces();
  const std::size_t cells = faces + frame.lines.size();
  VtuWriter w{encoding, {}, {}};
  std::string& out = w.xml;
  out.reserve(encoding == VtkEncoding::ascii ? 64 * (points + cells) : 4096);
  out += std::string("<?xml version=\"1.0\"?>\n<!-- written by malha ") + version() +
         " -->\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"";
  if (encoding == VtkEncoding::binary) out += " compressor=\"vtkZLibDataCompressor\"";
  out += ">\n  <UnstructuredGrid>\n    <FieldData>\n"
         "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">";
  put(out, frame.time);
  out += "</DataArray>\n    </FieldData>\n";
  out += "    <Piece NumberOfPoints=\"" + std::to_string(points) + "\" NumberOfCells=\"" + std::to_string(cells) + "\">\n";
  out += "      <Points>\n";
  std::vector<double> xyz(3 * points);
  for (std::size_t i = 0; i < points; ++i)
    for (int k = 0; k < 3; ++k) xyz[3 * i + static_cast<std::size_t>(k)] = s.positions(static_cast<Eigen::Index>(i), k);
  w.array(" NumberOfComponents=\"3\"", xyz, 3);
  out += "      </Points>\n      <Cells>\n";
  // Connectivity a polygon per line; VTK cell types: 1 vertex, 3 line, 5 triangle, 9 quad, 7 polygon.
  std::vector<std::int64_t> connectivity(s.face_vertices.begin(), s.face_vertices.end()), offsets;
  std::vector<std::uint8_t> types;
  std::int64_t offset = 0;
  for (std::size_t f = 0; f < faces; ++f) {
    const std::uint32_t n = s.face_start[f + 1] - s.face_start[f];
    offsets.push_back(offset += n);
    types.push_back(n == 1 ? 1 : n == 2 ? 3 : n == 3 ? 5 : n == 4 ? 9 : 7);
  }
  for (const auto& [a, b] : frame.lines) {
    connectivity.push_back(a);
    connectivity.push_back(b);
    offsets.push_back(offset += 2);
    types.push_back(3);
  }
  w.array(" Name=\"connectivity\"", connectivity, 1);
  w.array(" Name=\"offsets\"", offsets, 1);
  w.array(" Name=\"types\"", types, 1);
  out += "      </Cells>\n      <PointData>\n";
  for (const VtkField& f : frame.point_fields) w.field(f, points, 0);
  out += "      </PointData>\n      <CellData>\n";
  for (const VtkField& f : frame.cell_fields) w.field(f, faces, frame.lines.size());
  out += "      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n";
  if (encoding == VtkEncoding::binary) {
    out += "  <AppendedData encoding=\"raw\">\n   _";
    out += w.appended;
    out += "\n  </AppendedData>\n";
  }
  out += "</VTKFile>\n";
  return std::move(out);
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
