#include "malha/io/mesh_layout.hpp"
#include "malha/io/number_text_impl.hpp"

#include <Eigen/Geometry>
#include <charconv>
#include <cstdio>
#include <string_view>

#include "malha/topology/error.hpp"

namespace malha::io {

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// One physical line: its text with its terminator, and its tokens (before any '#') with
// their offsets in the line. Lines end at LF, CR LF or a lone CR, as the readers have it.
struct Line {
  std::string_view whole;
  std::vector<std::pair<std::size_t, std::size_t>> tokens;  // (offset, length)
  std::string_view token(std::size_t k) const { return whole.substr(tokens[k].first, tokens[k].second); }
  std::size_t end_of(std::size_t k) const { return tokens[k].first + tokens[k].second; }
};

std::vector<Line> split_lines(std::string_view text) {
  std::vector<Line> lines;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find_first_of("\r\n", pos);
    std::size_t next = end == std::string_view::npos ? text.size()
                                                     : end + (end + 1 < text.size() && text[end] == '\r' && text[end + 1] == '\n' ? 2 : 1);
    if (end == std::string_view::npos) end = text.size();
    Line l;
    l.whole = text.substr(pos, next - pos);
    std::string_view content = text.substr(pos, end - pos);
    const std::size_t hash = content.find('#');
    if (hash != std::string_view::npos) content = content.substr(0, hash);
    for (std::size_t i = 0; i < content.size();) {
      while (i < content.size() && is_space(content[i])) ++i;
      std::size_t j = i;
      while (j < content.size() && !is_space(content[j])) ++j;
      if (j > i) l.tokens.emplace_back(i, j - i);
      i = j;
    }
    lines.push_back(l);
    pos = next;
  }
  return lines;
}

long to_long(std::string_view s) {  // as the readers take it: an optional '+'
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  long v = 0;
  std::from_chars(s.data(), s.data() + s.size(), v);
  return v;
}

}  // namespace

MeshLayout MeshLayout::from_text(const std::string& text, MeshFormat format) {
  MeshLayout m;
  m.format_ = format;
  std::string_view body(text);
  if (body.compare(0, 3, "\xEF\xBB\xBF") == 0) {  // a byte-order mark stays
    m.pieces_.push_back({Piece::Kind::text, 0, "\xEF\xBB\xBF"});
    body.remove_prefix(3);
  }
  auto keep = [&](std::string_view t) {
    if (!m.pieces_.empty() && m.pieces_.back().kind == Piece::Kind::text) m.pieces_.back().text += t;
    else m.pieces_.push_back({Piece::Kind::text, 0, std::string(t)});
  };
  // A line whose first three numbers (after `skip` tokens) are written anew.
  auto rewrite = [&](const Line& l, Piece::Kind kind, std::size_t index, std::size_t skip) {
    m.pieces_.push_back({kind, index, std::string(l.whole.substr(l.end_of(skip + 2)))});
  };
  const std::vector<Line> lines = split_lines(body);
  if (format == MeshFormat::obj) {
    long defined_v = 0, defined_vn = 0;
    std::vector<std::string_view> normal_lines;
    for (const Line& l : lines) {
      if (l.tokens.empty()) {
        keep(l.whole);
        continue;
      }
      const std::string_view kw = l.token(0);
      if (kw == "v") {
        rewrite(l, Piece::Kind::vertex, static_cast<std::size_t>(defined_v++), 1);
      } else if (kw == "vn") {
        rewrite(l, Piece::Kind::normal, static_cast<std::size_t>(defined_vn++), 1);
        normal_lines.push_back(l.whole);
      } else {
        if (kw == "f") {
          std::vector<std::pair<long, long>> face;
          for (std::size_t j = 1; j < l.tokens.size(); ++j) {
            const std::string_view corner = l.token(j);
            const std::size_t s1 = corner.find('/');
            const long v = to_long(corner.substr(0, s1));
            long vn = -1;
            if (s1 != std::string_view::npos) {
              const std::size_t s2 = corner.find('/', s1 + 1);
              if (s2 != std::string_view::npos) {
                const long n = to_long(corner.substr(s2 + 1));
                vn = n < 0 ? defined_vn + n : n - 1;
              }
            }
            face.emplace_back(v < 0 ? defined_v + v : v - 1, vn);
          }
          m.faces_.push_back(std::move(face));
        }
        keep(l.whole);
      }
    }
    m.vertices_ = static_cast<std::size_t>(defined_v);
    m.normals_ = static_cast<std::size_t>(defined_vn);
    // A normal no face corner uses has nothing to be recomputed from: it stays as written.
    std::vector<char> used(m.normals_, 0);
    for (const auto& face : m.faces_)
      for (const auto& corner : face)
        if (corner.second >= 0 && static_cast<std::size_t>(corner.second) < used.size()) used[static_cast<std::size_t>(corner.second)] = 1;
    for (Piece& piece : m.pieces_)
      if (piece.kind == Piece::Kind::normal && !used[piece.index]) {
        piece.text = std::string(normal_lines[piece.index]);
        piece.kind = Piece::Kind::text;
      }
    return m;
  }
  // OFF: the header and counts, then one vertex per line (its colour kept), then faces.
  std::size_t k = 0, seen = 0;
  long nv = -1;
  for (; k < lines.size() && nv < 0; ++k) {
    const Line& l = lines[k];
    keep(l.whole);
    if (l.tokens.empty()) continue;
    const std::string_view head = l.token(0);
    const bool keyword = head.size() >= 3 && head.compare(head.size() - 3, 3, "OFF") == 0;
    if (keyword && l.tokens.size() == 1) continue;  // the counts are on the next line
    nv = to_long(l.token(keyword ? 1 : 0));
  }
  for (; k < lines.size(); ++k) {
    const Line& l = lines[k];
    if (l.tokens.empty() || static_cast<long>(seen) >= nv) {
      keep(l.whole);
      continue;
    }
    rewrite(l, Piece::Kind::vertex, seen++, 0);
  }
  m.vertices_ = seen;
  return m;
}

std::string MeshLayout::format_with(const Eigen::MatrixX3d& positions) const {
  if (static_cast<std::size_t>(positions.rows()) != vertices_)
    throw Error("the frame has " + std::to_string(positions.rows()) + " vertices for the file's " + std::to_string(vertices_));
  Eigen::MatrixX3d normals = Eigen::MatrixX3d::Zero(static_cast<Eigen::Index>(normals_), 3);
  for (const auto& face : faces_) {
    // The face's vector area (Newell): exact for a planar polygon, the mean plane's otherwise.
    Eigen::RowVector3d area = Eigen::RowVector3d::Zero();
    bool inside = true;
    for (const auto& corner : face) inside = inside && corner.first >= 0 && corner.first < positions.rows();
    if (!inside) throw Error("a face of the mesh file's layout has a vertex index out of range");
    for (std::size_t c = 0; c < face.size(); ++c) {
      const Eigen::RowVector3d p = positions.row(face[c].first), q = positions.row(face[(c + 1) % face.size()].first);
      area += 0.5 * p.cross(q);
    }
    for (const auto& [v, n] : face)
      if (n >= 0 && n < normals.rows()) normals.row(n) += area;
  }
  std::string out;
  out.reserve(static_cast<std::size_t>(positions.rows()) * 60 + normals_ * 60);
  char buf[96];
  for (const Piece& p : pieces_) {
    if (p.kind == Piece::Kind::text) {
      out += p.text;
      continue;
    }
    const auto i = static_cast<Eigen::Index>(p.index);
    if (p.kind == Piece::Kind::vertex) {
      if (format_ == MeshFormat::obj) out += "v ";
      for (Eigen::Index c = 0; c < 3; ++c) {
        if (c) out += ' ';
        append_number(out, positions(i, c));
      }
    } else {
      const double len = normals.row(i).norm();
      const Eigen::RowVector3d n = len > 0 ? Eigen::RowVector3d(normals.row(i) / len) : Eigen::RowVector3d::Zero();
      std::snprintf(buf, sizeof buf, "vn %.9g %.9g %.9g", n[0], n[1], n[2]);
      out += buf;
    }
    out += p.text;
  }
  return out;
}

}  // namespace malha::io
