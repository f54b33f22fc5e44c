#pragma once
// Reading back the JSON that Malha writes (checkpoints, run summaries, sweep manifests and
// results) and the scenes users write, with one discipline: parsing refuses nesting deeper
// than any of them has (a 100,000-deep file would otherwise exhaust the stack when copied),
// and every field is range-checked by its key path before it is converted or used, as a scene
// key is. Internal (not installed): it exposes nlohmann::json.
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "malha/topology/error.hpp"

namespace malha::io {

/// Deeper nesting is refused: what Malha writes nests at most five levels.
constexpr int kMaxJsonDepth = 64;

/// Whether `text` is well-formed UTF-8 (what a JSON string can hold: a path that is not cannot
/// be recorded in a summary or checkpoint, and is refused before a run starts).
bool valid_utf8(const std::string& text);

/// Parses `text` read from `file`. Throws InputError naming the file and the line of a syntax
/// error ("JSON syntax error ..."), or nesting deeper than kMaxJsonDepth.
nlohmann::json parse_json(const std::string& text, const std::string& file);

/// An object's fields, each checked by key path ("prefix.key") before use.
class JsonFields {
 public:
  JsonFields(const nlohmann::json& j, std::string prefix, const std::string& file)
      : j_(j), prefix_(std::move(prefix)), file_(file) {}
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(file_, 0, prefix_ + key + ": " + what);
  }
  bool has(const std::string& key) const { return j_.is_object() && j_.contains(key); }
  const nlohmann::json& at(const std::string& key) const {
    if (!has(key)) fail(key, "missing");
    return j_.at(key);
  }
  /// An integer in [lo, hi].
  long integer(const std::string& key, long lo, long hi) const;
  /// A finite number >= lo.
  double finite(const std::string& key, double lo = -HUGE_VAL) const;
  /// A finite number, or null for infinity (JSON has no number for it).
  double finite_or_null(const std::string& key) const { return at(key).is_null() ? HUGE_VAL : finite(key); }
  std::string string(const std::string& key) const;
  bool boolean(const std::string& key) const;
  /// The field as an object's fields.
  JsonFields sub(const std::string& key) const;

 private:
  const nlohmann::json& j_;
  std::string prefix_;
  const std::string& file_;
};

}  // namespace malha::io
