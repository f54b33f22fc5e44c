// A .vtu frame reads back to the surface it was written from, binary (zlib) and ASCII, with
// its seam lines left out; an edited or truncated frame is refused by line, never read past
// its end or allowed to allocate what its counts claim.
#include <gtest/gtest.h>

#include <string>

#include "malha/io/vtk_io.hpp"
#include "malha/io/vtu_reader.hpp"
#include "malha/topology/error.hpp"
#include "malha/topology/mesh_generators.hpp"

namespace malha::io {
namespace {

// A genus-2 surface (triangles) with a quad and a pentagon added, two seam lines and a field.
PolygonSoup surface() {
  PolygonSoup s = genus2(2);
  const std::uint32_t n = static_cast<std::uint32_t>(s.positions.rows());
  s.positions.conservativeResize(n + 5, 3);
  for (std::uint32_t k = 0; k < 5; ++k) s.positions.row(n + k) << 3 + 0.1 * k, 0.3 * k * k, -1.0 / (k + 1);
  s.add_face({n, n + 1, n + 2, n + 3});
  s.add_face({n, n + 1, n + 2, n + 3, n + 4});
  return s;
}

std::string written(const PolygonSoup& s, VtkEncoding encoding) {
  VtkFrame f;
  f.surface = &s;
  f.time = 0.25;
  f.lines = {{0, 1}, {2, 3}};
  f.point_fields.push_back({"stretch", 1, std::vector<double>(static_cast<std::size_t>(s.positions.rows()), 1.5)});
  return format_vtu(f, encoding);
}

void expect_same(const PolygonSoup& a, const PolygonSoup& b) {
  ASSERT_EQ(a.positions.rows(), b.positions.rows());
  EXPECT_EQ((a.positions - b.positions).cwiseAbs().maxCoeff(), 0.0);  // %.17g and raw doubles are exact
  EXPECT_EQ(a.face_start, b.face_start);
  EXPECT_EQ(a.face_vertices, b.face_vertices);
}

TEST(VtuReader, BinaryAndAsciiFramesReadBackToTheirSurfaceExactly) {
  const PolygonSoup s = surface();
  for (const VtkEncoding e : {VtkEncoding::binary, VtkEncoding::ascii}) expect_same(parse_vtu_surface(written(s, e), "f.vtu"), s);
}

// The message of the InputError that parsing `text` throws ("" when it parses).
std::string refusal(const std::string& text) {
  try {
    parse_vtu_surface(text, "f.vtu");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(VtuReader, EditedFramesAreRefusedByLineAndReason) {
  const std::string binary = written(surface(), VtkEncoding::binary), ascii = written(surface(), VtkEncoding::ascii);
  auto edit = [](std::string t, const std::string& from, const std::string& to) {
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? t : t.replace(at, from.size(), to);
  };
  // Truncated inside the compressed blocks.
  EXPECT_NE(refusal(binary.substr(0, binary.size() / 2)).find("past the end of the file"), std::string::npos);
  // A point count the file cannot hold: refused before allocating 10^15 points.
  std::string huge = edit(binary, "NumberOfPoints=\"", "NumberOfPoints=\"1000000000000000");
  EXPECT_NE(refusal(huge).find("cannot be in a file of"), std::string::npos) << refusal(huge);
  // A count whose triple wraps around 2^64 (to 2 values) is refused as a count, not read.
  const std::string npoints_ = "NumberOfPoints=\"" + std::to_string(surface().positions.rows()) + "\"";
  const std::string wrap = edit(ascii, npoints_, "NumberOfPoints=\"6148914691236517206\"");
  EXPECT_NE(refusal(wrap).find("points cannot be in a file of"), std::string::npos) << refusal(wrap);
  // Appended data without the compressor malha writes with.
  EXPECT_NE(refusal(edit(binary, " compressor=\"vtkZLibDataCompressor\"", "")).find("without a compressor"), std::string::npos);
  // Another point count than the data holds.
  const std::string npoints = "NumberOfPoints=\"" + std::to_string(surface().positions.rows()) + "\"";
  EXPECT_NE(refusal(edit(binary, npoints, "NumberOfPoints=\"7\"")).find("inflates to"), std::string::npos);
  EXPECT_NE(refusal(edit(ascii, npoints, "NumberOfPoints=\"7\"")).find("does not hold 21 values"), std::string::npos);
  // A connectivity index past the points (ASCII: its first value), and the line named.
  const std::size_t c = ascii.find("Name=\"connectivity\"");
  const std::size_t first = ascii.find('\n', c) + 1;
  std::string bad = ascii;
  bad.replace(first, ascii.find_first_of(" \n", first) - first, "99999999");
  const std::string why = refusal(bad);
  const long line = 1 + static_cast<long>(std::count(ascii.begin(), ascii.begin() + static_cast<long>(c), '\n'));
  EXPECT_NE(why.find("f.vtu:" + std::to_string(line) + ":"), std::string::npos) << why;
  EXPECT_NE(why.find("names a point that does not exist"), std::string::npos) << why;
  // Not a VTU file, another compressor, a point that is not finite.
  EXPECT_NE(refusal("{}").find("not a VTK XML file"), std::string::npos);
  EXPECT_NE(refusal(edit(binary, "vtkZLibDataCompressor", "vtkLZ4DataCompressor")).find("is not zlib"), std::string::npos);
  const std::size_t p = ascii.find('\n', ascii.find("<Points>") + 40) + 1;
  std::string nan = ascii;
  nan.replace(p, ascii.find(' ', p) - p, "nan");
  EXPECT_NE(refusal(nan).find("is not finite"), std::string::npos) << refusal(nan);
}

}  // namespace
}  // namespace malha::io
