#pragma once
// Malha's small exception family. Every bad input ends in one of these, never a crash.
#include <stdexcept>
#include <string>
#include <string_view>

namespace malha {

/// A user's token as a message quotes it: at most 80 characters (the rest elided, with its
/// length), control and non-ASCII bytes escaped as \xNN, inside single quotes. A 10 MB token or
/// an escape sequence never reaches the terminal whole.
inline std::string quote_token(std::string_view token) {
  static const char* hex = "0123456789abcdef";
  std::string out = "'";
  const std::size_t shown = token.size() > 80 ? 77 : token.size();
  for (std::size_t i = 0; i < shown; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c < 0x20 || c >= 0x7f || c == '\\') {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (shown < token.size()) out += "...' (" + std::to_string(token.size()) + " characters)";
  else out += "'";
  return out;
}

/// Base of all errors Malha reports for bad input or impossible requests.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A mesh whose connectivity Malha cannot represent or was asked to refuse
/// (non-orientable, empty, indices out of range).
class TopologyError : public Error {
 public:
  using Error::Error;
};

/// Malformed input text: the message is always `FILE:LINE: what is wrong`
/// (LINE is omitted when the problem is the file as a whole, e.g. it cannot be opened).
class InputError : public Error {
 public:
  InputError(const std::string& file, long line, const std::string& what)
      : Error(line > 0 ? file + ":" + std::to_string(line) + ": " + what : file + ": " + what),
        file_(file),
        line_(line) {}
  const std::string& file() const { return file_; }
  long line() const { return line_; }

 private:
  std::string file_;
  long line_;
};

}  // namespace malha
