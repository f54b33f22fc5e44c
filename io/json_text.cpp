#include "malha/io/json_text_impl.hpp"

#include <algorithm>

namespace malha::io {

using json = nlohmann::json;

namespace {
struct TooDeep {};
}  // namespace

bool valid_utf8(const std::string& text) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const auto* end = p + text.size();
  while (p < end) {
    const unsigned char c = *p;
    // The sequence length and the least code point it may encode (no overlong forms).
    const int n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (n == 0 || end - p < n) return false;
    unsigned long code = n == 1 ? c : c & (0x7f >> n);
    for (int k = 1; k < n; ++k) {
      if ((p[k] >> 6) != 2) return false;
      code = (code << 6) | (p[k] & 0x3f);
    }
    const unsigned long least[] = {0, 0, 0x80, 0x800, 0x10000};
    if (code < least[n] || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) return false;
    p += n;
  }
  return true;
}

json parse_json(const std::string& text, const std::string& file) {
  try {
    // The callback sees every value's depth as it is read, before anything deeper is built.
    return json::parse(text, [](int depth, json::parse_event_t, json&) {
      if (depth > kMaxJsonDepth) throw TooDeep{};
      return true;
    });
  } catch (const TooDeep&) {
    throw InputError(file, 0, "JSON nested more than " + std::to_string(kMaxJsonDepth) + " levels deep");
  } catch (const json::parse_error& e) {
    long line = 1;
    // Lines end at LF, CR LF or a lone CR.
    for (std::size_t i = 0; i < std::min<std::size_t>(e.byte ? e.byte - 1 : 0, text.size()); ++i)
      line += text[i] == '\n' || (text[i] == '\r' && (i + 1 >= text.size() || text[i + 1] != '\n'));
    const std::string what = e.what();
    const auto at = what.find("syntax error");
    throw InputError(file, line, "JSON " + (at != std::string::npos ? what.substr(at) : what));
  } catch (const json::exception& e) {  // a number too large for a double, and the like
    throw InputError(file, 0, std::string("JSON ") + e.what());
  }
}

long JsonFields::integer(const std::string& key, long lo, long hi) const {
  const json& v = at(key);
  if (!v.is_number_integer()) fail(key, "expected an integer");
  // JSON's non-negative integers come as unsigned: compared as such, they cannot wrap.
  const bool out = v.is_number_unsigned() ? v.get<unsigned long long>() > static_cast<unsigned long long>(hi) ||
                                                (lo > 0 && v.get<unsigned long long>() < static_cast<unsigned long long>(lo))
                                          : v.get<long long>() < lo || v.get<long long>() > hi;
  if (out) fail(key, "outside " + std::to_string(lo) + ".." + std::to_string(hi));
  return static_cast<long>(v.get<long long>());
}

double JsonFields::finite(const std::string& key, double lo) const {
  const json& v = at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < lo)
    fail(key, lo == -HUGE_VAL ? "expected a finite number" : "expected a finite number >= " + std::to_string(lo));
  return v.get<double>();
}

std::string JsonFields::string(const std::string& key) const {
  if (!at(key).is_string()) fail(key, "expected a string");
  return at(key).get<std::string>();
}

bool JsonFields::boolean(const std::string& key) const {
  if (!at(key).is_boolean()) fail(key, "expected true or false");
  return at(key).get<bool>();
}

JsonFields JsonFields::sub(const std::string& key) const {
  if (!at(key).is_object()) fail(key, "expected an object");
  return JsonFields(at(key), prefix_ + key + ".", file_);
}

}  // namespace malha::io
