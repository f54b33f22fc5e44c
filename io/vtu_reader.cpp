#include "malha/io/vtu_reader.hpp"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <vector>

#include "malha/io/mesh_io.hpp"
#include "malha/topology/error.hpp"

namespace malha::io {

namespace {

// zlib expands a block at most about 1032-fold: no array decodes to more than this many
// bytes per byte of file, so counts past it are refused before allocating.
constexpr double kMostExpansion = 1100;

struct Reader {
  const std::string& text;
  const std::string& file;
  bool compressed = false;
  std::size_t appended = std::string::npos;  // where the appended data's bytes start

  [[noreturn]] void fail(std::size_t at, const std::string& what) const {
    const long line = 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(std::min(at, text.size())), '\n'));
    throw InputError(file, line, what);
  }

  // The value of attribute `name` in the tag starting at `tag` (up to its '>'), if present.
  std::optional<std::string> attribute(std::size_t tag, const std::string& name) const {
    const std::size_t end = text.find('>', tag);
    const std::string needle = " " + name + "=\"";
    const std::size_t at = text.find(needle, tag);
    if (at == std::string::npos || at > end) return std::nullopt;
    const std::size_t from = at + needle.size(), to = text.find('"', from);
    if (to == std::string::npos || to > end) fail(tag, "attribute " + name + " is not closed");
    return text.substr(from, to - from);
  }
  std::string required(std::size_t tag, const std::string& name) const {
    const std::optional<std::string> v = attribute(tag, name);
    if (!v) fail(tag, "the element has no " + name + " attribute");
    return *v;
  }
  std::uint64_t count(std::size_t tag, const std::string& name) const {
    const std::string v = required(tag, name);
    if (v.empty() || v.size() > 19 || v.find_first_not_of("0123456789") != std::string::npos)
      fail(tag, name + "=\"" + v.substr(0, 40) + "\" is not a count");
    return std::stoull(v);
  }

  // The bytes of the appended block at `offset`: its header, then its data (inflated).
  std::string appended_block(std::size_t tag, std::uint64_t offset, std::uint64_t expect) const {
    if (appended == std::string::npos) fail(tag, "an appended array, but no <AppendedData> section");
    if (offset > text.size() - appended) fail(tag, "offset " + std::to_string(offset) + " is past the end of the file");
    const std::size_t at = appended + offset;
    auto word = [&](std::size_t i) {
      if (at + 8 * (i + 1) > text.size()) fail(tag, "the array's header runs past the end of the file");
      std::uint64_t w = 0;
      std::memcpy(&w, text.data() + at + 8 * i, 8);
      return w;
    };
    if (!compressed) fail(tag, "appended data without a compressor: malha writes its appended arrays zlib-compressed");
    const std::uint64_t blocks = word(0), block = word(1), last = word(2);
    if (blocks > (text.size() - at) / 8 || block == 0 || block > (1u << 30) || last > block)
      fail(tag, "the compressed array's header is not a vtkZLibDataCompressor header");
    const std::uint64_t total = blocks == 0 ? 0 : (blocks - 1) * block + (last ? last : block);
    if (total != expect) fail(tag, "the array inflates to " + std::to_string(total) + " bytes, " + std::to_string(expect) + " expected");
    std::string out(total, '\0');
    std::size_t from = at + 8 * (3 + blocks);
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const std::uint64_t packed = word(3 + b);
      if (from > text.size() || packed > text.size() - from) fail(tag, "a compressed block runs past the end of the file");
      uLongf size = static_cast<uLongf>(b + 1 == blocks && last ? last : block);
      const uLongf want = size;
      if (uncompress(reinterpret_cast<Bytef*>(&out[b * block]), &size, reinterpret_cast<const Bytef*>(text.data() + from),
                     static_cast<uLong>(packed)) != Z_OK ||
          size != want)
        fail(tag, "compressed block " + std::to_string(b) + " does not inflate to its size");
      from += packed;
    }
    return out;
  }

  // The DataArray named by its tag at `tag`: `expect` values of its type, as doubles.
  std::vector<double> values(std::size_t tag, std::uint64_t expect) const {
    const std::string type = required(tag, "type"), format = required(tag, "format");
    std::size_t size = 0;
    if (type == "Float64" || type == "Int64" || type == "UInt64") size = 8;
    else if (type == "Float32" || type == "Int32" || type == "UInt32") size = 4;
    else if (type == "UInt8" || type == "Int8") size = 1;
    else fail(tag, "DataArray type \"" + type.substr(0, 40) + "\" is not one malha writes");
    if (static_cast<double>(expect) * static_cast<double>(size) > kMostExpansion * static_cast<double>(text.size()) + 64)
      fail(tag, std::to_string(expect) + " values cannot be in a file of " + std::to_string(text.size()) + " bytes");
    std::vector<double> out;
    if (format == "ascii") {
      const std::size_t open_end = text.find('>', tag);
      if (open_end == std::string::npos) fail(tag, "the DataArray's tag is not closed");
      const std::size_t from = open_end + 1, to = text.find("</DataArray>", from);
      if (to == std::string::npos) fail(tag, "the DataArray is not closed");
      // Each value takes a character and a separator: a count past that is not in the text.
      if (expect > (to - from + 1) / 2) fail(tag, std::to_string(expect) + " values cannot be in the DataArray's text");
      out.reserve(expect);
      const char* p = text.c_str() + from;
      const char* end = text.c_str() + to;
      while (out.size() < expect) {
        while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
        if (p >= end) break;
        char* next = nullptr;
        const double v = std::strtod(p, &next);
        if (next == p || next > end) fail(tag, "a value of the DataArray is not a number");
        out.push_back(v);
        p = next;
      }
      while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
      if (out.size() != expect || p != end) fail(tag, "the DataArray does not hold " + std::to_string(expect) + " values");
      return out;
    }
    if (format != "appended") fail(tag, "DataArray format \"" + format.substr(0, 40) + "\" is not ascii or appended");
    const std::string bytes = appended_block(tag, count(tag, "offset"), expect * size);
    out.reserve(expect);
    for (std::uint64_t i = 0; i < expect; ++i) {
      const char* b = bytes.data() + i * size;
      if (type == "Float64") { double v; std::memcpy(&v, b, 8); out.push_back(v); }
      else if (type == "Float32") { float v; std::memcpy(&v, b, 4); out.push_back(v); }
      else if (type == "Int64") { std::int64_t v; std::memcpy(&v, b, 8); out.push_back(static_cast<double>(v)); }
      else if (type == "UInt64") { std::uint64_t v; std::memcpy(&v, b, 8); out.push_back(static_cast<double>(v)); }
      else if (type == "Int32") { std::int32_t v; std::memcpy(&v, b, 4); out.push_back(v); }
      else if (type == "UInt32") { std::uint32_t v; std::memcpy(&v, b, 4); out.push_back(v); }
      else if (type == "Int8") out.push_back(static_cast<signed char>(*b));
      else out.push_back(static_cast<unsigned char>(*b));
    }
    return out;
  }

  // The tag of the DataArray named `name` between `from` and `to` (the first unnamed one when
  // `name` is empty).
  std::size_t array(std::size_t from, std::size_t to, const std::string& name, const std::string& where) const {
    for (std::size_t at = text.find("<DataArray", from); at != std::string::npos && at < to; at = text.find("<DataArray", at + 1)) {
      const std::optional<std::string> n = attribute(at, "Name");
      if (name.empty() ? true : n && *n == name) return at;
    }
    fail(from, where + " has no DataArray" + (name.empty() ? std::string() : " named " + name));
  }
};

// An exact whole number in [0, below).
std::uint64_t whole(const Reader& r, std::size_t tag, double v, double below, const std::string& what) {
  if (!(v >= 0 && v < below) || v != std::floor(v)) r.fail(tag, what);
  return static_cast<std::uint64_t>(v);
}

}  // namespace

PolygonSoup parse_vtu_surface(const std::string& text, const std::string& file) {
  Reader r{text, file};
  const std::size_t head = text.find("<VTKFile");
  if (head == std::string::npos) r.fail(0, "not a VTK XML file (no <VTKFile>)");
  if (r.attribute(head, "type").value_or("") != "UnstructuredGrid") r.fail(head, "not an UnstructuredGrid (.vtu) file");
  if (r.attribute(head, "byte_order").value_or("LittleEndian") != "LittleEndian") r.fail(head, "only LittleEndian files are read");
  if (r.attribute(head, "header_type").value_or("UInt32") != "UInt64") r.fail(head, "only header_type=\"UInt64\" (malha's) is read");
  if (const auto c = r.attribute(head, "compressor")) {
    if (*c != "vtkZLibDataCompressor") r.fail(head, "compressor \"" + c->substr(0, 40) + "\" is not zlib");
    r.compressed = true;
  }
  const std::size_t data = text.find("<AppendedData");
  if (data != std::string::npos) {
    if (r.attribute(data, "encoding").value_or("") != "raw") r.fail(data, "only raw appended data is read");
    const std::size_t mark = text.find('_', text.find('>', data));
    if (mark == std::string::npos) r.fail(data, "the appended data has no '_' mark");
    r.appended = mark + 1;
  }
  const std::size_t piece = text.find("<Piece");
  if (piece == std::string::npos || (data != std::string::npos && piece > data)) r.fail(head, "the file has no <Piece>");
  const std::uint64_t points = r.count(piece, "NumberOfPoints"), cells = r.count(piece, "NumberOfCells");
  // Before any product of them is formed: a point is 24 bytes, a cell at least 9 (offset and
  // type), and no array inflates beyond kMostExpansion bytes per byte of the file.
  const double most = kMostExpansion * static_cast<double>(text.size()) + 64;
  if (static_cast<double>(points) * 24 > most) r.fail(piece, std::to_string(points) + " points cannot be in a file of " + std::to_string(text.size()) + " bytes");
  if (static_cast<double>(cells) * 9 > most) r.fail(piece, std::to_string(cells) + " cells cannot be in a file of " + std::to_string(text.size()) + " bytes");
  const std::size_t xml_end = data == std::string::npos ? text.size() : data;
  const std::size_t points_at = text.find("<Points", piece), cells_at = text.find("<Cells", piece);
  if (points_at == std::string::npos || points_at > xml_end) r.fail(piece, "the piece has no <Points>");
  if (cells_at == std::string::npos || cells_at > xml_end) r.fail(piece, "the piece has no <Cells>");
  const std::size_t p_tag = r.array(points_at, cells_at > points_at ? cells_at : xml_end, "", "<Points>");
  if (r.attribute(p_tag, "NumberOfComponents").value_or("") != "3") r.fail(p_tag, "points must have 3 components");
  const std::vector<double> xyz = r.values(p_tag, 3 * points);
  const std::size_t cells_end = std::min(xml_end, text.find("</Cells>", cells_at));
  const std::size_t o_tag = r.array(cells_at, cells_end, "offsets", "<Cells>"), t_tag = r.array(cells_at, cells_end, "types", "<Cells>");
  const std::size_t c_tag = r.array(cells_at, cells_end, "connectivity", "<Cells>");
  const std::vector<double> offsets = r.values(o_tag, cells), types = r.values(t_tag, cells);
  const double corners = cells ? offsets.back() : 0;
  const std::vector<double> connectivity =
      r.values(c_tag, whole(r, o_tag, corners, kMostExpansion * static_cast<double>(text.size()) + 1, "the last offset is not a corner count"));

  PolygonSoup soup;
  soup.positions.resize(static_cast<Eigen::Index>(points), 3);
  for (std::uint64_t i = 0; i < points; ++i)
    for (int c = 0; c < 3; ++c) {
      const double v = xyz[3 * i + static_cast<std::uint64_t>(c)];
      if (!std::isfinite(v)) r.fail(p_tag, "point " + std::to_string(i) + " is not finite");
      soup.positions(static_cast<Eigen::Index>(i), c) = v;
    }
  std::uint64_t start = 0;
  for (std::uint64_t k = 0; k < cells; ++k) {
    const std::uint64_t end = whole(r, o_tag, offsets[k], corners + 1, "offset " + std::to_string(k) + " is not in order");
    if (end < start) r.fail(o_tag, "offset " + std::to_string(k) + " is less than the one before");
    const std::uint64_t type = whole(r, t_tag, types[k], 256, "type " + std::to_string(k) + " is not a cell type");
    std::vector<std::uint32_t> face;
    for (std::uint64_t j = start; j < end; ++j)
      face.push_back(static_cast<std::uint32_t>(whole(r, c_tag, connectivity[j], static_cast<double>(points),
                                                      "cell " + std::to_string(k) + " names a point that does not exist")));
    start = end;
    if (type == 1 || type == 3) continue;  // vertices and lines: not the surface
    if (!((type == 5 && face.size() == 3) || (type == 9 && face.size() == 4) || (type == 7 && face.size() >= 3)))
      r.fail(t_tag, "cell " + std::to_string(k) + " has type " + std::to_string(type) + " and " + std::to_string(face.size()) +
                        " corners: not a triangle, quad or polygon");
    soup.add_face(face);
  }
  if (soup.num_faces() == 0) r.fail(piece, "the piece has no polygon cells");
  return soup;
}

PolygonSoup read_vtu_surface(const std::string& file) { return parse_vtu_surface(read_file(file), file); }

}  // namespace malha::io
