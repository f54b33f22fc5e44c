// OFF and OBJ reading and writing: round trips and one test per kind of malformed input.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>

#include "malha/io/mesh_io.hpp"

namespace malha::io {
namespace {

std::string data(const std::string& name) { return std::string(MALHA_DATA_DIR) + "/" + name; }

TEST(MeshIO, ReadsOffQuads) {
  const PolygonSoup s = read_mesh(data("cube.off"));
  EXPECT_EQ(s.num_vertices(), 8u);
  EXPECT_EQ(s.num_faces(), 6u);
  EXPECT_EQ(s.face_size(0), 4u);
  EXPECT_DOUBLE_EQ(s.positions(6, 2), 1.0);
}

TEST(MeshIO, ReadsObjFaceFormsAndNegativeIndicesAndSkipsStatements) {
  const PolygonSoup s = read_mesh(data("tetrahedron.obj"));
  EXPECT_EQ(s.num_vertices(), 4u);
  ASSERT_EQ(s.num_faces(), 4u);
  EXPECT_EQ(s.face_begin(0)[1], 1u);  // "2/1/1"
  EXPECT_EQ(s.face_begin(1)[1], 2u);  // "3//1"
  // "f -3 -2 -1" after four vertices: vertices 2, 3, 4 (zero-based 1, 2, 3).
  EXPECT_EQ(s.face_begin(3)[0], 1u);
  EXPECT_EQ(s.face_begin(3)[2], 3u);
}

TEST(MeshIO, OffHeaderVariantsAndColours) {
  const PolygonSoup s = parse_off("COFF 3 1 0\n0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n0 1 0 0 0 1 1\n3 0 1 2 255 0 0\n", "x.off");
  EXPECT_EQ(s.num_vertices(), 3u);
  EXPECT_EQ(s.num_faces(), 1u);
  const PolygonSoup t = parse_off("3 1 0\n0 0 0\n1 0 0\n0 1 0\n5 0 1 2 0 1\n", "y.off");
  (void)t;
}

TEST(MeshIO, RoundTripsExactly) {
  const auto dir = std::filesystem::temp_directory_path() / "malha_io_test";
  std::filesystem::create_directories(dir);
  for (const char* name : {"cube.off", "uv_sphere_seams.obj", "torus.off"}) {
    const PolygonSoup a = read_mesh(data(name));
    for (const char* ext : {".off", ".obj"}) {
      const std::string path = (dir / (std::string("rt") + ext)).string();
      write_mesh(path, a);
      const PolygonSoup b = read_mesh(path);
      EXPECT_EQ(a.positions, b.positions) << name << " via " << ext;  // the shortest round-trip text is exact
      EXPECT_EQ(a.face_start, b.face_start);
      EXPECT_EQ(a.face_vertices, b.face_vertices);
      EXPECT_FALSE(std::filesystem::exists(path + ".tmp-malha"));
    }
  }
}

struct Malformed {
  const char* file;
  long line;           // 0: the message names the file alone
  const char* phrase;  // part of the message
};

class MalformedFiles : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedFiles, OneErrorWithFileLineAndReason) {
  const Malformed m = GetParam();
  const std::string path = data(std::string("malformed/") + m.file);
  try {
    read_mesh(path);
    FAIL() << m.file << " was accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    const std::string prefix = m.line > 0 ? path + ":" + std::to_string(m.line) + ": " : path + ": ";
    EXPECT_EQ(msg.rfind(prefix, 0), 0u) << msg;
    EXPECT_NE(msg.find(m.phrase), std::string::npos) << msg;
    EXPECT_EQ(e.line(), m.line);
  }
}

INSTANTIATE_TEST_SUITE_P(
    All, MalformedFiles,
    ::testing::Values(Malformed{"bad_header.off", 1, "bad header"},
                      Malformed{"count_mismatch.off", 6, "truncated: expected 1 faces"},
                      Malformed{"extra_data.off", 7, "more data than the header"},
                      Malformed{"not_a_number.off", 4, "'zero' is not a number"},
                      Malformed{"index_out_of_range.off", 6, "vertex index 3 out of range"},
                      Malformed{"index_out_of_range.obj", 4, "vertex index 4 out of range"},
                      Malformed{"relative_index_out_of_range.obj", 4, "reaches before the first vertex"},
                      Malformed{"mixed_corner_forms.obj", 7, "is written differently from the face's first corner"},
                      Malformed{"texture_index_out_of_range.obj", 5, "texture coordinate index 2 out of range"},
                      Malformed{"relative_normal_out_of_range.obj", 5, "relative normal index -2 reaches before the first normal"},
                      Malformed{"empty_texture_index.obj", 4, "has an empty texture index"},
                      Malformed{"corner_with_four_parts.obj", 6, "has more than three parts"},
                      Malformed{"small_face.off", 6, "at least 3 vertices"},
                      Malformed{"small_face.obj", 4, "at least 3 vertices"},
                      Malformed{"nan_coordinate.off", 4, "not finite"},
                      Malformed{"inf_coordinate.obj", 2, "not finite"},
                      Malformed{"empty.off", 0, "file is empty"},
                      Malformed{"empty.obj", 0, "file is empty"},
                      Malformed{"truncated.off", 4, "truncated: expected 3 vertices"},
                      Malformed{"zero_index.obj", 4, "index 0 is not valid"},
                      Malformed{"unknown_statement.obj", 4, "unknown OBJ statement 'foo'"},
                      Malformed{"negative_count.off", 2, "must not be negative"},
                      Malformed{"negative_edge_count.off", 2, "must not be negative"},
                      Malformed{"short_vertex.obj", 1, "needs 3 coordinates"},
                      Malformed{"empty_corner.obj", 4, "has no vertex index"}),
    [](const auto& p) {
      std::string n = p.param.file;
      for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return n;
    });

// A file of one enormous line is refused by its field count, before its fields take memory
// in proportion to the line (a 1 GB one-line OFF once needed more than 14 GB).
TEST(MeshIO, OneLineWithMillionsOfFieldsIsRefusedByItsFieldCount) {
  std::string line;
  for (int i = 0; i < (1 << 20) + 1; ++i) line += "0 ";
  for (const auto& [text, name] : {std::pair{"OFF\n3 1 0\n" + line + "\n", std::string("one_line.off")},
                                   std::pair{"v 0 0 0\nf " + line + "\n", std::string("one_line.obj")}}) {
    try {
      (void)(name.back() == 'f' ? parse_off(text, name) : parse_obj(text, name));
      ADD_FAILURE() << name << " was read";
    } catch (const InputError& e) {
      const int line_no = name.back() == 'f' ? 3 : 2;
      EXPECT_EQ(std::string(e.what()), name + ":" + std::to_string(line_no) +
                                           ": more than 1048576 fields on one line (a vertex or polygon per line, as OFF "
                                           "and OBJ have them)");
    }
  }
}

TEST(MeshIO, DirectoryAndMissingPathAndUnknownExtension) {
  EXPECT_THROW(read_mesh(data("")), InputError);  // the data directory itself
  try {
    read_mesh(data("malformed"));
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos);
  }
  try {
    read_mesh(data("no_such_file.off"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_mesh(data("cube.stl")), InputError);
}

TEST(MeshIO, UnreadablePath) {
  // A path that runs through a regular file cannot be opened by anyone, root included.
  const std::string path = data("cube.off") + "/inner.off";
  try {
    read_mesh(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": cannot open", 0), 0u) << e.what();
  }
}

TEST(MeshIO, FailedWriteLeavesTheOldFileWhole) {
  const auto dir = std::filesystem::temp_directory_path() / "malha_io_keep";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "keep.off").string();
  const PolygonSoup a = read_mesh(data("cube.off"));
  write_mesh(path, a);
  EXPECT_THROW(write_mesh((dir / "missing_dir" / "x.off").string(), a), Error);
  EXPECT_EQ(read_mesh(path).num_faces(), 6u);
}

TEST(MeshIO, ANameOfTheLongestLengthIsWritten) {
  // 255 bytes, the most a file system takes: the temporary's name, 17 bytes longer, is cut.
  const auto dir = std::filesystem::temp_directory_path() / "malha_io_long";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / (std::string(251, 'f') + ".off")).string();
  write_mesh(path, read_mesh(data("cube.off")));
  EXPECT_EQ(read_mesh(path).num_faces(), 6u);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u) << "the file, and no temporary left behind";
}

TEST(MeshIO, ByteOrderMarkAndEveryLineEndingAreRead) {
  for (const std::string& eol : {std::string("\n"), std::string("\r\n"), std::string("\r")}) {
    const std::string obj = "\xEF\xBB\xBFv 0 0 0" + eol + "v 1 0 0" + eol + "v 0 1 0" + eol + "f 1 2 3" + eol;
    const PolygonSoup s = parse_obj(obj, "bom.obj");
    EXPECT_EQ(s.num_vertices(), 3u);
    EXPECT_EQ(s.num_faces(), 1u);
    const std::string off = "\xEF\xBB\xBFOFF" + eol + "3 1 0" + eol + "0 0 0" + eol + "1 0 0" + eol + "0 1 0" + eol + "3 0 1 2" + eol;
    EXPECT_EQ(parse_off(off, "bom.off").num_faces(), 1u);
    // Lines are counted the same way in errors.
    try {
      parse_obj("v 0 0 0" + eol + "v 1 x 0" + eol, "cr.obj");
      FAIL();
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), 2);
    }
  }
}

TEST(MeshIO, MessagesQuoteAtMostEightyEscapedCharacters) {
  const std::string huge(10'000'000, 'x');
  try {
    parse_obj("v 0 " + huge + " 0\n", "huge.obj");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_LT(std::string(e.what()).size(), 200u) << "a 10 MB token is not echoed whole";
    EXPECT_NE(std::string(e.what()).find("(10000000 characters)"), std::string::npos) << e.what();
  }
  try {
    parse_obj("v 0 \x1b[31mred 0\n", "esc.obj");
    FAIL();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\x1b'), std::string::npos) << "no raw escape byte reaches the terminal";
    EXPECT_NE(what.find("\\x1b[31mred"), std::string::npos) << what;
  }
}

TEST(MeshIO, OnlyRegularFilesWithinTheSizeLimitAreRead) {
  const auto dir = std::filesystem::temp_directory_path() / "malha_special_files";
  std::filesystem::create_directories(dir);
  const std::string fifo = (dir / "pipe.off").string();
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    read_mesh(fifo);  // would block forever if it were opened
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  std::filesystem::remove(fifo);
  ::setenv("MALHA_MAX_INPUT_BYTES", "100", 1);
  try {
    read_mesh(std::string(MALHA_DATA_DIR) + "/cube.off");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the limit of 100"), std::string::npos) << e.what();
  }
  ::unsetenv("MALHA_MAX_INPUT_BYTES");
  EXPECT_EQ(read_mesh(std::string(MALHA_DATA_DIR) + "/cube.off").num_faces(), 6u);
}

}  // namespace
}  // namespace malha::io
