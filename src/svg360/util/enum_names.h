// One name table per enum: the words an option takes on the command line and in options.json,
// the manifest and the reports. A stage declares its table beside its enum (kShadingNames for
// Shading); ToString and parsing both read it, so a name is written in one place. The flag an
// option comes from is the caller's business (exe/ passes it as `what`).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "svg360/util/error.h"

namespace svg360 {

template <class Enum>
struct EnumName {
  Enum value;
  std::string_view name;
};

template <class Enum, size_t N>
using EnumNames = std::array<EnumName<Enum>, N>;

// The name of `value` ("?" for a value the table lacks; Options.EveryEnumNameTableRoundTrips
// checks that every stage's table lists its whole enum).
template <class Enum, size_t N>
std::string NameOf(const EnumNames<Enum, N>& table, Enum value) {
  for (const EnumName<Enum>& entry : table)
    if (entry.value == value) return std::string(entry.name);
  return "?";
}

// "a, b or c": the names in table order, for messages and --help.
template <class Enum, size_t N>
std::string NamesList(const EnumNames<Enum, N>& table) {
  std::string list;
  for (size_t i = 0; i < N; ++i) {
    if (i > 0) list += i + 1 == N ? " or " : ", ";
    list += table[i].name;
  }
  return list;
}

// Whether `text` names a value; writes it to `value` when it does.
template <class Enum, size_t N>
bool FindValueNamed(const EnumNames<Enum, N>& table, std::string_view text, Enum& value) {
  for (const EnumName<Enum>& entry : table)
    if (entry.name == text) {
      value = entry.value;
      return true;
    }
  return false;
}

// The value named `text`, or InputError "WHAT: expected a, b or c, got 'TEXT'".
template <class Enum, size_t N>
Enum ValueNamed(const EnumNames<Enum, N>& table, std::string_view text, std::string_view what) {
  Enum value{};
  if (!FindValueNamed(table, text, value)) {
    throw InputError(std::string(what) + ": expected " + NamesList(table) + ", got '" + std::string(text) + "'");
  }
  return value;
}

}  // namespace svg360
