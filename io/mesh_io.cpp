#include "malha/io/mesh_io.hpp"
#include "malha/io/number_text_impl.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

namespace malha::io {

namespace {

/// Splits text into lines and lines into whitespace-separated tokens, dropping `#` comments.
class LineReader {
 public:
  LineReader(const std::string& text, std::string name) : text_(text), name_(std::move(name)) {
    if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;  // a UTF-8 byte-order mark
  }

  /// Advances to the next line with at least one token; false at the end of the text.
  bool next() {
    while (pos_ < text_.size()) {
      // Lines end at LF, CR LF or a lone CR (old Mac files).
      std::size_t end = text_.find_first_of("\r\n", pos_);
      if (end == std::string::npos) end = text_.size();
      std::string_view line(text_.data() + pos_, end - pos_);
      pos_ = end + (end + 1 < text_.size() && text_[end] == '\r' && text_[end + 1] == '\n' ? 2 : 1);
      ++line_no_;
      const std::size_t hash = line.find('#');
      if (hash != std::string_view::npos) line = line.substr(0, hash);
      tokens_.clear();
      std::size_t i = 0;
      while (i < line.size()) {
        while (i < line.size() && is_space(line[i])) ++i;
        std::size_t j = i;
        while (j < line.size() && !is_space(line[j])) ++j;
        if (j > i) {
          // Bounded by what a line can mean, not by its length: a file of one 1 GB line would
          // otherwise cost 16 bytes per token before anything is checked.
          if (tokens_.size() == kMaxTokens)
            fail("more than " + std::to_string(kMaxTokens) +
                 " fields on one line (a vertex or polygon per line, as OFF and OBJ have them)");
          tokens_.push_back(line.substr(i, j - i));
        }
        i = j;
      }
      if (!tokens_.empty()) return true;
    }
    return false;
  }
  const std::vector<std::string_view>& tokens() const { return tokens_; }
  long line() const { return line_no_; }
  const std::string& name() const { return name_; }

  [[noreturn]] void fail(const std::string& what) const { throw InputError(name_, line_no_, what); }

  double number(std::string_view tok, const char* what) const {
    double x = 0;
    const char* first = tok.data();
    const char* last = tok.data() + tok.size();
    if (first != last && *first == '+') ++first;
    auto [p, ec] = std::from_chars(first, last, x);
    if (ec != std::errc() || p != last) fail(quote_token(tok) + " is not a number (" + what + ")");
    return x;
  }
  double coordinate(std::string_view tok) const {
    const double x = number(tok, "vertex coordinate");
    if (!std::isfinite(x)) fail("vertex coordinate " + quote_token(tok) + " is not finite");
    return x;
  }
  long integer(std::string_view tok, const char* what) const {
    long x = 0;
    const char* first = tok.data();
    const char* last = tok.data() + tok.size();
    if (first != last && *first == '+') ++first;
    auto [p, ec] = std::from_chars(first, last, x);
    if (ec == std::errc::result_out_of_range) fail(quote_token(tok) + " is too large (" + what + ")");
    if (ec != std::errc() || p != last)
      fail(quote_token(tok) + " is not an integer (" + what + ")");
    return x;
  }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
  static constexpr std::size_t kMaxTokens = std::size_t(1) << 20;
  const std::string& text_;
  std::string name_;
  std::size_t pos_ = 0;
  long line_no_ = 0;
  std::vector<std::string_view> tokens_;
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

void finish_positions(PolygonSoup& soup, const std::vector<double>& xyz) {
  soup.positions.resize(static_cast<Eigen::Index>(xyz.size() / 3), 3);
  for (std::size_t i = 0; i < xyz.size() / 3; ++i)
    for (int k = 0; k < 3; ++k)
      soup.positions(static_cast<Eigen::Index>(i), k) = xyz[3 * i + static_cast<std::size_t>(k)];
}

}  // namespace

MeshFormat format_from_path(const std::string& path) {
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (ext == ".off") return MeshFormat::off;
  if (ext == ".obj") return MeshFormat::obj;
  throw InputError(path, 0, "unknown mesh format '" + ext + "' (expected .off or .obj)");
}

std::uintmax_t max_input_bytes() {
  if (const char* env = std::getenv("MALHA_MAX_INPUT_BYTES")) {
    std::uintmax_t v = 0;
    const char* end = env + std::strlen(env);
    const auto [p, ec] = std::from_chars(env, end, v);
    if (ec == std::errc() && p == end && v > 0) return v;
    throw Error("MALHA_MAX_INPUT_BYTES: " + quote_token(env) + " is not a positive number of bytes");
  }
  return std::uintmax_t(4) << 30;  // 4 GiB
}

std::string read_file(const std::string& path) {
  // Only regular files, and only up to the limit, are read: a FIFO, /dev/zero or a huge sparse
  // file is refused before a byte is read.
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st)) throw InputError(path, 0, std::string("cannot open: ") + std::strerror(ENOENT));
  if (std::filesystem::is_directory(st)) throw InputError(path, 0, "is a directory, not a file");
  if (!std::filesystem::is_regular_file(st)) throw InputError(path, 0, "is not a regular file (a FIFO, a device?): refused");
  const std::uintmax_t size = std::filesystem::file_size(path, ec), limit = max_input_bytes();
  if (ec) throw InputError(path, 0, "cannot read its size: " + ec.message());
  if (size > limit)
    throw InputError(path, 0, "is " + std::to_string(size) + " bytes, more than the limit of " + std::to_string(limit) +
                                  " (set MALHA_MAX_INPUT_BYTES to raise it)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, std::string("cannot open: ") + std::strerror(errno));
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (in.bad() || in.gcount() != static_cast<std::streamsize>(size)) throw InputError(path, 0, "read error");
  return text;
}

PolygonSoup read_mesh(const std::string& path) {
  const std::string text = read_file(path);  // a missing path or a directory says so first
  return format_from_path(path) == MeshFormat::off ? parse_off(text, path) : parse_obj(text, path);
}
PolygonSoup read_off(const std::string& path) { return parse_off(read_file(path), path); }
PolygonSoup read_obj(const std::string& path) { return parse_obj(read_file(path), path); }

PolygonSoup parse_off(const std::string& text, const std::string& name) {
  LineReader r(text, name);
  if (!r.next()) throw InputError(name, 0, "file is empty");
  // Header: OFF with optional prefixes (ST, C, N, 4 is refused), counts may follow on the line.
  std::size_t t = 0;
  const std::string head(r.tokens()[0]);
  const bool has_keyword = head.size() >= 3 && head.compare(head.size() - 3, 3, "OFF") == 0;
  if (has_keyword) {
    const std::string prefix = head.substr(0, head.size() - 3);
    if (prefix.find('4') != std::string::npos || prefix.find('n') != std::string::npos)
      r.fail("'" + head + "': only 3D OFF files are supported");
    for (char c : prefix)
      if (c != 'S' && c != 'T' && c != 'C' && c != 'N') r.fail("bad OFF header '" + head + "'");
    t = 1;
  } else {
    // Header keyword is optional in the format, but then the first line must be the counts.
    if (r.tokens().size() != 3) r.fail("bad header: expected 'OFF' or 'VERTICES FACES EDGES'");
  }
  if (t == r.tokens().size()) {
    if (!r.next()) r.fail("truncated: the counts line is missing");
    t = 0;
  }
  std::vector<std::string_view> counts(r.tokens().begin() + static_cast<long>(t), r.tokens().end());
  if (counts.size() < 2 || counts.size() > 3)
    r.fail("bad counts line: expected 'VERTICES FACES EDGES'");
  const long nv = r.integer(counts[0], "vertex count");
  const long nf = r.integer(counts[1], "face count");
  const long ne = counts.size() == 3 ? r.integer(counts[2], "edge count") : 0;  // unused, but checked
  if (nv < 0 || nf < 0 || ne < 0) r.fail("counts must not be negative");
  if (nv > (1L << 31) || nf > (1L << 31)) r.fail("counts are too large");

  PolygonSoup soup;
  std::vector<double> xyz;
  xyz.reserve(static_cast<std::size_t>(std::min(nv, 1L << 24)) * 3);
  for (long i = 0; i < nv; ++i) {
    if (!r.next())
      throw InputError(name, r.line(), "truncated: expected " + std::to_string(nv) +
                                           " vertices, the file ends after " + std::to_string(i));
    const auto& tk = r.tokens();
    if (tk.size() < 3) r.fail("a vertex needs 3 coordinates, this line has " + std::to_string(tk.size()));
    for (int k = 0; k < 3; ++k) xyz.push_back(r.coordinate(tk[static_cast<std::size_t>(k)]));
    for (std::size_t k = 3; k < tk.size(); ++k) (void)r.number(tk[k], "vertex attribute");
  }
  finish_positions(soup, xyz);
  soup.face_start.reserve(static_cast<std::size_t>(std::min(nf, 1L << 24)) + 1);
  soup.face_vertices.reserve(static_cast<std::size_t>(std::min(nf, 1L << 24)) * 4);
  for (long f = 0; f < nf; ++f) {
    if (!r.next())
      throw InputError(name, r.line(), "truncated: expected " + std::to_string(nf) +
                                           " faces, the file ends after " + std::to_string(f) +
                                           " (does the header's vertex count match?)");
    const auto& tk = r.tokens();
    const long k = r.integer(tk[0], "face size");
    if (k < 3) r.fail("a face needs at least 3 vertices, this one has " + std::to_string(k));
    if (static_cast<long>(tk.size()) - 1 < k)
      r.fail("face declares " + std::to_string(k) + " vertices but lists " + std::to_string(tk.size() - 1));
    const long extra = static_cast<long>(tk.size()) - 1 - k;
    if (extra > 4) r.fail("too many values after the face's " + std::to_string(k) + " vertex indices");
    for (long j = 1; j <= k; ++j) {
      const long v = r.integer(tk[static_cast<std::size_t>(j)], "vertex index");
      if (v < 0 || v >= nv)
        r.fail("vertex index " + std::to_string(v) + " out of range (the file has " +
               std::to_string(nv) + " vertices)");
      soup.face_vertices.push_back(static_cast<std::uint32_t>(v));
    }
    for (long j = k + 1; j < static_cast<long>(tk.size()); ++j)
      (void)r.number(tk[static_cast<std::size_t>(j)], "face colour");  // colours are skipped
    soup.face_start.push_back(static_cast<std::uint32_t>(soup.face_vertices.size()));
  }
  if (r.next())
    r.fail("more data than the header's " + std::to_string(nv) + " vertices and " +
           std::to_string(nf) + " faces");
  if (nf == 0) throw InputError(name, 0, "the mesh has no faces");
  return soup;
}

PolygonSoup parse_obj(const std::string& text, const std::string& name) {
  LineReader r(text, name);
  PolygonSoup soup;
  std::vector<double> xyz;
  struct PendingIndex {
    long index;
    long line;
    int kind;  // 0 vertex, 1 texture coordinate, 2 normal
  };
  std::vector<PendingIndex> pending;  // positive indices checked once the whole file is read
  std::vector<double> uv;             // vt's u and v
  std::vector<std::int32_t> corner_uv;
  static const char* kKind[3] = {"vertex", "texture coordinate", "normal"};
  static const char* kIndex[3] = {"vertex index", "texture coordinate index", "normal index"};
  long defined[3] = {0, 0, 0};  // v, vt, vn statements so far
  bool any_line = false;
  static const char* skipped[] = {"vp", "g", "o", "s", "usemtl", "mtllib", "l", "p",
                                  "cstype", "deg", "bmat", "step", "curv", "curv2", "surf",
                                  "parm", "trim", "hole", "scrv", "sp", "end", "con", "mg",
                                  "bevel", "c_interp", "d_interp", "lod", "shadow_obj",
                                  "trace_obj", "ctech", "stech", "maplib", "usemap"};
  // One index of a face corner: non-zero, relative ones within what is defined so far,
  // positive ones checked at the end. Returns the 0-based index (or the relative one resolved).
  auto index = [&](std::string_view part, int kind) {
    const long v = r.integer(part, kIndex[kind]);
    if (v == 0) r.fail(std::string(kKind[kind]) + " index 0 is not valid (OBJ indices start at 1)");
    if (v < 0) {
      const long resolved = defined[kind] + v;
      if (resolved < 0)
        r.fail("relative " + std::string(kKind[kind]) + " index " + std::to_string(v) + " reaches before the first " + kKind[kind] + " (" +
               std::to_string(defined[kind]) + " defined so far)");
      return resolved;
    }
    pending.push_back({v, r.line(), kind});
    return v - 1;
  };
  while (r.next()) {
    any_line = true;
    const auto& tk = r.tokens();
    const std::string_view kw = tk[0];
    if (kw == "v") {
      if (tk.size() < 4) r.fail("a vertex needs 3 coordinates, this line has " + std::to_string(tk.size() - 1));
      for (int k = 1; k <= 3; ++k) xyz.push_back(r.coordinate(tk[static_cast<std::size_t>(k)]));
      for (std::size_t k = 4; k < tk.size(); ++k) (void)r.number(tk[k], "vertex attribute");
      ++defined[0];
    } else if (kw == "vt" || kw == "vn") {
      const bool normal = kw == "vn";
      if (tk.size() < (normal ? 4u : 2u) || tk.size() > 4)
        r.fail(normal ? "a normal needs 3 coordinates" : "a texture coordinate needs 1 to 3 numbers");
      double t[2] = {0, 0};
      for (std::size_t k = 1; k < tk.size(); ++k) {
        const double x = r.coordinate(tk[k]);
        if (!normal && k <= 2) t[k - 1] = x;
      }
      if (!normal) uv.insert(uv.end(), {t[0], t[1]});
      ++defined[normal ? 2 : 1];
    } else if (kw == "f") {
      if (tk.size() < 4)
        r.fail("a face needs at least 3 vertices, this one has " + std::to_string(tk.size() - 1));
      int face_form = -1;  // which of v, v/vt, v//vn, v/vt/vn the face's corners use
      for (std::size_t j = 1; j < tk.size(); ++j) {
        // v, v/vt, v//vn or v/vt/vn: every part checked; only the position index is kept.
        const std::string_view corner = tk[j];
        std::string_view parts[3];
        int n = 0;
        for (std::size_t from = 0;;) {
          const std::size_t slash = corner.find('/', from);
          if (n == 3) r.fail("face corner " + quote_token(corner) + " has more than three parts (v/vt/vn)");
          parts[n++] = corner.substr(from, slash == std::string_view::npos ? std::string_view::npos : slash - from);
          if (slash == std::string_view::npos) break;
          from = slash + 1;
        }
        if (parts[0].empty()) r.fail("face corner " + quote_token(corner) + " has no vertex index");
        const bool has_vt = n >= 2 && !parts[1].empty(), has_vn = n == 3;
        if (n == 2 && !has_vt) r.fail("face corner " + quote_token(corner) + " has an empty texture index (v/vt, v//vn or v/vt/vn)");
        if (has_vn && parts[2].empty()) r.fail("face corner " + quote_token(corner) + " has an empty normal index");
        const int form = (has_vt ? 1 : 0) + (has_vn ? 2 : 0);
        if (face_form >= 0 && form != face_form)
          r.fail("face corner " + quote_token(corner) + " is written differently from the face's first corner " + quote_token(tk[1]));
        face_form = form;
        const long resolved = index(parts[0], 0);
        corner_uv.push_back(has_vt ? static_cast<std::int32_t>(std::min(index(parts[1], 1), 0x7ffffffeL)) : -1);
        if (has_vn) (void)index(parts[2], 2);
        soup.face_vertices.push_back(static_cast<std::uint32_t>(std::min(resolved, 0xfffffffeL)));
      }
      soup.face_start.push_back(static_cast<std::uint32_t>(soup.face_vertices.size()));
    } else if (std::find(std::begin(skipped), std::end(skipped), kw) == std::end(skipped)) {
      r.fail("unknown OBJ statement " + quote_token(kw));
    }
  }
  if (!any_line) throw InputError(name, 0, "file is empty");
  for (const auto& p : pending)
    if (p.index > defined[p.kind])
      throw InputError(name, p.line, std::string(kKind[p.kind]) + " index " + std::to_string(p.index) + " out of range (the file has " +
                                         std::to_string(defined[p.kind]) + " " + kKind[p.kind] + (p.kind == 1 ? "s)" : "s)"));
  if (soup.num_faces() == 0) throw InputError(name, 0, "the mesh has no faces");
  finish_positions(soup, xyz);
  if (!uv.empty()) {
    soup.uv = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(uv.data(), static_cast<Eigen::Index>(uv.size() / 2), 2);
    soup.corner_uv = std::move(corner_uv);
  }
  return soup;
}

namespace {
// One line "prefix x y z" of a vertex, each coordinate the shortest text that reads back.
void append_point(std::string& out, const char* prefix, const Eigen::RowVector3d& p) {
  out += prefix;
  append_number(out, p[0]);
  out += ' ';
  append_number(out, p[1]);
  out += ' ';
  append_number(out, p[2]);
  out += '\n';
}
}  // namespace

std::string format_off(const PolygonSoup& soup) {
  std::string out;
  out.reserve(soup.num_vertices() * 40 + soup.face_vertices.size() * 8 + 64);
  out += "OFF\n" + std::to_string(soup.num_vertices()) + " " + std::to_string(soup.num_faces()) + " 0\n";
  for (Eigen::Index i = 0; i < soup.positions.rows(); ++i) append_point(out, "", soup.positions.row(i));
  for (std::size_t f = 0; f < soup.num_faces(); ++f) {
    out += std::to_string(soup.face_size(f));
    for (auto it = soup.face_begin(f); it != soup.face_end(f); ++it) out += " " + std::to_string(*it);
    out += '\n';
  }
  return out;
}

std::string format_obj(const PolygonSoup& soup) {
  std::string out;
  out.reserve(soup.num_vertices() * 40 + soup.face_vertices.size() * 8 + 64);
  for (Eigen::Index i = 0; i < soup.positions.rows(); ++i) append_point(out, "v ", soup.positions.row(i));
  // Texture coordinates when every corner has one (an OBJ face cannot mix v and v/vt corners).
  const bool uv = soup.uv.rows() > 0 && soup.corner_uv.size() == soup.face_vertices.size() &&
                  std::all_of(soup.corner_uv.begin(), soup.corner_uv.end(), [](std::int32_t t) { return t >= 0; });
  if (uv)
    for (Eigen::Index i = 0; i < soup.uv.rows(); ++i) {
      out += "vt ";
      append_number(out, soup.uv(i, 0));
      out += ' ';
      append_number(out, soup.uv(i, 1));
      out += '\n';
    }
  for (std::size_t f = 0; f < soup.num_faces(); ++f) {
    out += 'f';
    for (std::size_t c = soup.face_start[f]; c < soup.face_start[f + 1]; ++c) {
      out += " " + std::to_string(soup.face_vertices[c] + 1);
      if (uv) out += "/" + std::to_string(soup.corner_uv[c] + 1);
    }
    out += '\n';
  }
  return out;
}

namespace {
std::atomic<bool> g_durable{true};

// fsync, retried on EINTR; false with errno set on failure.
bool sync_fd(int fd) {
  int r;
  do {
    r = ::fsync(fd);
  } while (r != 0 && errno == EINTR);
  return r == 0;
}

// The directory holding `path`, synced so that a rename into it survives a power loss.
void sync_directory_of(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const int fd = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw Error(path + ": cannot sync its directory: " + std::strerror(errno));
  const bool ok = sync_fd(fd);
  const int saved = errno;
  ::close(fd);
  // Some file systems cannot sync a directory (EINVAL): the file itself is synced.
  if (!ok && saved != EINVAL && saved != ENOTSUP) throw Error(path + ": cannot sync its directory: " + std::strerror(saved));
}
}  // namespace

void set_durable_writes(bool on) { g_durable = on; }
bool durable_writes() { return g_durable; }

void write_file_atomically(const std::string& path, const std::string& text) {
  // A temporary of our own in the destination's directory, created exclusively under a unique
  // name (mkstemps: O_CREAT | O_EXCL, so nothing planted there, a symlink included, is ever
  // opened), then renamed over the destination: an existing file is never half-written.
  // The temporary's name is the destination's with 17 bytes added; a name too long for that
  // (255 bytes is the most a file system takes) is cut first, only in the temporary's name.
  const std::filesystem::path dest(path);
  std::string stem = dest.filename().string();
  constexpr std::size_t kNameMax = 255, kAdded = 17;  // ".XXXXXX.tmp-malha"
  if (stem.size() + kAdded > kNameMax) stem.resize(kNameMax - kAdded);
  std::string tmp = (dest.parent_path() / (stem + ".XXXXXX.tmp-malha")).string();
  const int fd = ::mkstemps(tmp.data(), static_cast<int>(std::strlen(".tmp-malha")));
  if (fd < 0) throw Error(path + ": cannot write: " + std::strerror(errno));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      std::remove(tmp.c_str());
      throw Error(path + ": write failed: " + why);
    }
    done += static_cast<std::size_t>(n);
  }
  static const mode_t mask = [] {  // the mode a plain open() would give: 0666 less the umask
    const mode_t m = ::umask(0);
    ::umask(m);
    return m;
  }();
  if (::fchmod(fd, 0666 & ~mask) != 0 || (g_durable && !sync_fd(fd))) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    std::remove(tmp.c_str());
    throw Error(path + ": write failed: " + why);
  }
  if (::close(fd) != 0) {
    std::remove(tmp.c_str());
    throw Error(path + ": write failed: " + std::strerror(errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw Error(path + ": cannot replace: " + why);
  }
  if (g_durable) sync_directory_of(path);
}

void append_to_file(const std::string& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) throw Error(path + ": cannot write: " + std::strerror(errno));
  ssize_t n;
  do {
    n = ::write(fd, text.data(), text.size());
  } while (n < 0 && errno == EINTR);
  int saved = errno;
  if (n == static_cast<ssize_t>(text.size()) && g_durable && !sync_fd(fd)) {
    saved = errno;
    n = -1;
  }
  ::close(fd);
  if (n != static_cast<ssize_t>(text.size())) throw Error(path + ": write failed: " + std::strerror(saved));
}

void write_mesh(const std::string& path, const PolygonSoup& soup) {
  write_file_atomically(path, format_from_path(path) == MeshFormat::off ? format_off(soup) : format_obj(soup));
}

}  // namespace malha::io
