#pragma once
// OFF and OBJ polygon meshes in and out. Reading is the first stage of the two-stage import:
// every token is checked and the result is a polygon soup, all or nothing.
#include <string>

#include "malha/topology/enum_names.hpp"
#include "malha/topology/error.hpp"
#include "malha/topology/polygon_soup.hpp"

namespace malha::io {

enum class MeshFormat { off, obj };
}  // namespace malha::io
namespace malha {
template <>
struct EnumNames<io::MeshFormat> {
  static constexpr std::pair<io::MeshFormat, const char*> table[] = {{io::MeshFormat::off, "off"}, {io::MeshFormat::obj, "obj"}};
};
}  // namespace malha
namespace malha::io {

/// The format named by the file's extension (.off or .obj, any case).
/// Throws InputError for any other extension.
MeshFormat format_from_path(const std::string& path);

/// Reads an OFF or OBJ file (by extension) into a soup.
/// Throws InputError `FILE:LINE: what is wrong` for every malformed file: bad header, counts
/// that do not match, a non-number, an index out of range, a face with fewer than three
/// vertices, a non-finite coordinate, an empty or truncated file, a directory, an unreadable path.
PolygonSoup read_mesh(const std::string& path);
PolygonSoup read_off(const std::string& path);
PolygonSoup read_obj(const std::string& path);

/// Parses text already in memory; `name` is used in error messages.
PolygonSoup parse_off(const std::string& text, const std::string& name);
PolygonSoup parse_obj(const std::string& text, const std::string& name);

/// Writes the soup (format by extension). The file is written beside its destination and
/// renamed into place, so an existing file is never left half-written.
/// Throws Error if the file cannot be written.
void write_mesh(const std::string& path, const PolygonSoup& soup);
std::string format_off(const PolygonSoup& soup);
std::string format_obj(const PolygonSoup& soup);

/// Writes text to `path` through a temporary file and an atomic rename. The temporary,
/// `PATH.XXXXXX.tmp-malha` beside the destination, is created exclusively under a unique name,
/// so nothing already at any name (a planted symlink) is opened. With durable writes (the
/// default) the temporary is fsynced before the rename and the directory after it, so that
/// after a power loss the file is the old one or the new one, whole. Throws Error.
void write_file_atomically(const std::string& path, const std::string& text);

/// Appends `text` to `path` (created if missing, never through a symlink) in one write, so a
/// killed process leaves every earlier line whole; fsynced with durable writes. Throws Error.
void append_to_file(const std::string& path, const std::string& text);

/// Whether the two writes above reach the disk before they return (fsync): on by default, off
/// for scratch runs (`malha simulate --no-fsync`). Process-wide.
void set_durable_writes(bool on);
bool durable_writes();

/// Reads a whole file; throws InputError for a missing, unreadable or directory path.
std::string read_file(const std::string& path);

}  // namespace malha::io
