#pragma once

// One table of names per enum, beside the enum: its to_string, its parser, the choices a YAML key
// or a command-line option lists, and the values a stage key takes all read the same table, so
// a new value is one line (docs/architecture.md, "Where to add").
//
//   inline constexpr io::EnumName<Kernel> kKernelNames[] = {{Kernel::None, "none"}, ...};
//   const char* to_string(Kernel k) { return io::name_of(kKernelNames, k); }

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tb::io {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

// The value's name; "unknown" for a value the table lacks (a cast integer).
template <class E, std::size_t N>
constexpr const char* name_of(const EnumName<E> (&table)[N], E value) {
  for (const EnumName<E>& e : table)
    if (e.value == value) return e.name;
  return "unknown";
}

// The value named `text`, if any.
template <class E, std::size_t N>
std::optional<E> value_of(const EnumName<E> (&table)[N], std::string_view text) {
  for (const EnumName<E>& e : table)
    if (text == e.name) return e.value;
  return std::nullopt;
}

template <class E, std::size_t N>
std::vector<std::string> names_of(const EnumName<E> (&table)[N]) {
  std::vector<std::string> out;
  for (const EnumName<E>& e : table) out.emplace_back(e.name);
  return out;
}

// The names joined by `separator`, in the table's order: "a|b|c".
template <class E, std::size_t N>
std::string joined_names(const EnumName<E> (&table)[N], std::string_view separator) {
  std::string out;
  for (const EnumName<E>& e : table) {
    if (!out.empty()) out += separator;
    out += e.name;
  }
  return out;
}

}  // namespace tb::io
