#pragma once
// One table of names per option enum, so that a name is spelled once: the scene reader parses
// with it, summaries and messages print with it, and the list of choices in an error comes from
// it. Specialise EnumNames<E> next to the enum with a `table` of {value, name} pairs.
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace malha {

template <class E>
struct EnumNames;

/// The name of an enum value (its table's spelling).
template <class E>
std::string name_of(E value) {
  for (const auto& [v, name] : EnumNames<E>::table)
    if (v == value) return name;
  return "?";
}

/// The value a name stands for, or nullopt.
template <class E>
std::optional<E> from_name(std::string_view name) {
  for (const auto& [v, n] : EnumNames<E>::table)
    if (name == n) return v;
  return std::nullopt;
}

/// "a, b, c": the choices, for messages.
template <class E>
std::string choices() {
  std::string out;
  for (const auto& [v, n] : EnumNames<E>::table) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

}  // namespace malha
