// config: how one config key is declared — its type, unit, default, allowed range and a line of help.
// Plain constexpr data (config/keys.hpp holds the tables); the reader, `gravel check` and docs/config.md
// all read these declarations, so that each key is written down once.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>

#include "gravel/core/units.hpp"

namespace gravel::config {

/// What a key holds in TOML.
enum class Type {
  number,    // a pure number (integers accepted)
  integer,   // a whole number (1e5 accepted)
  quantity,  // a number in SI or a string with a unit, of `dimension`
  boolean,   // true or false
  text,      // a string
  choice,    // one of `options`
  vector3,   // three numbers (or quantities) of `dimension`
};

/// Where a key's value comes from when the file does not give it.
enum class Need {
  value,     // the default written in the declaration
  required,  // none: the key must be given (when its reader asks for it)
  optional,  // none: absent means "not set" (e.g. a spin period)
  derived,   // computed from other keys by `rule`, in the reader or the module that uses it
};

/// The allowed values of a number: lo and hi, each open or closed; infinite bounds are absent.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  [[nodiscard]] constexpr bool has_lo() const { return lo != -std::numeric_limits<double>::infinity(); }
  [[nodiscard]] constexpr bool has_hi() const { return hi != std::numeric_limits<double>::infinity(); }
  [[nodiscard]] constexpr bool bounded() const { return has_lo() || has_hi(); }
  /// Whether v is allowed (NaN never is).
  [[nodiscard]] constexpr bool contains(double v) const {
    const bool above = lo_open ? v > lo : v >= lo;
    const bool below = hi_open ? v < hi : v <= hi;
    return above && below;
  }
};

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();
/// (lo, inf), [lo, inf), [lo, hi], (lo, hi], [lo, hi), (lo, hi).
[[nodiscard]] constexpr Range above(double lo) {
  return {lo, kInfinity, true, false};
}
[[nodiscard]] constexpr Range at_least(double lo) {
  return {lo, kInfinity, false, false};
}
[[nodiscard]] constexpr Range closed(double lo, double hi) {
  return {lo, hi, false, false};
}
[[nodiscard]] constexpr Range open_closed(double lo, double hi) {
  return {lo, hi, true, false};
}
[[nodiscard]] constexpr Range closed_open(double lo, double hi) {
  return {lo, hi, false, true};
}
[[nodiscard]] constexpr Range open(double lo, double hi) {
  return {lo, hi, true, true};
}

/// One key. Only the fields of its type matter: `number` is the default of a number or quantity (in SI),
/// `integer` of an integer, `flag` of a boolean, `text` of a string or choice, `vector` of a vector3.
struct KeySpec {
  std::string_view name{};
  Type type = Type::number;
  units::Dimension dimension = units::dimensionless;  // quantity, vector3
  Need need = Need::value;
  double number = 0.0;
  std::int64_t integer = 0;
  bool flag = false;
  std::string_view text{};
  std::array<double, 3> vector{};
  std::string_view options{};  // choice: the allowed strings, separated by spaces
  Range range{};               // number, integer, quantity
  std::string_view rule{};     // Need::derived: how the default follows from other keys
  std::string_view doc{};      // one line for docs/config.md
  std::string_view hint{};     // completes a range error: "must be in (0, 1] (<hint>), got 1.5"
  std::string_view word{};     // a string accepted instead of a value ("auto" for run.dt)
};

/// One table of the config ([gravity], [handoff.split], [[contacts.ssdem.walls]], ...): its keys in the
/// order of the docs. Several tables may share a path when the keys depend on a choice (`when`): the
/// [initial] keys of each kind.
struct Table {
  std::string_view path{};  // dotted, as in error messages
  std::span<const KeySpec> keys{};
  std::string_view doc{};
  std::string_view when{};  // "kind = \"plummer\"": the choice these keys belong to ("": always)
  bool array = false;       // an array of tables ([[path]])

  [[nodiscard]] constexpr const KeySpec* find(std::string_view name) const {
    for (const KeySpec& k : keys)
      if (k.name == name) return &k;
    return nullptr;
  }
  /// The key called `name`, checked at compile time: a misspelt name does not compile.
  [[nodiscard]] consteval const KeySpec& operator[](std::string_view name) const {
    const KeySpec* k = find(name);
    if (k == nullptr) throw "config: no such key in this table";
    return *k;
  }
  /// The last part of the path: the key of this table in its parent ("split" for "handoff.split").
  [[nodiscard]] constexpr std::string_view name() const { return path.substr(path.rfind('.') + 1); }
};

/// Whether `word` is one of the space-separated `options`.
[[nodiscard]] constexpr bool is_option(std::string_view options, std::string_view word) {
  while (!options.empty()) {
    const std::size_t end = options.find(' ');
    if (options.substr(0, end) == word) return true;
    if (end == std::string_view::npos) break;
    options.remove_prefix(end + 1);
  }
  return false;
}

/// The checks a table must pass (static_assert'ed over every table in config/reference.cpp): names
/// unique; defaults of the key's type and in its range; choices' defaults among their options; a rule
/// for every derived default and none for the others.
[[nodiscard]] constexpr bool well_formed(const KeySpec& k) {
  if (k.name.empty() || k.doc.empty()) return false;
  if ((k.need == Need::derived) != !k.rule.empty()) return false;
  const bool ranged = k.type == Type::number || k.type == Type::integer || k.type == Type::quantity;
  if (!ranged && k.range.bounded()) return false;
  if (k.type == Type::choice && k.options.empty()) return false;
  if (k.type != Type::choice && !k.options.empty()) return false;
  if (k.type == Type::quantity || k.type == Type::vector3) {
    if (k.type == Type::quantity && k.dimension == units::dimensionless) return false;
  } else if (!(k.dimension == units::dimensionless)) {
    return false;
  }
  if (k.need != Need::value) return true;
  switch (k.type) {
    case Type::number:
    case Type::quantity:
      return k.range.contains(k.number);
    case Type::integer:
      return k.range.contains(static_cast<double>(k.integer));
    case Type::choice:
      return is_option(k.options, k.text);
    default:
      return true;
  }
}
[[nodiscard]] constexpr bool well_formed(const Table& t) {
  for (std::size_t i = 0; i < t.keys.size(); ++i) {
    if (!well_formed(t.keys[i])) return false;
    for (std::size_t j = 0; j < i; ++j)
      if (t.keys[j].name == t.keys[i].name) return false;
  }
  return !t.path.empty() && !t.doc.empty();
}

}  // namespace gravel::config
