// config (internal): reading one TOML table with key tracking, units, defaults and located errors.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <toml.hpp>
#include <vector>

#include "gravel/config/config.hpp"
#include "gravel/core/units.hpp"

namespace gravel::config {

/// A view of one table of the config. Each accessor records the key as known (for the unknown-key check)
/// and as resolved (for `gravel check`). Errors name file:line and the dotted key.
class Section {
 public:
  /// `table` may be null (section absent: every key takes its default).
  Section(const toml::value* table, std::string path, std::string file, std::vector<ResolvedKey>* resolved);

  [[nodiscard]] bool present() const { return table_ != nullptr; }
  /// Whether `key` holds a string, and its text (without recording the key as read).
  [[nodiscard]] bool is_string(std::string_view key) const;
  [[nodiscard]] std::string peek_text(std::string_view key) const;
  /// An array of tables ([[section.key]]): one Section each (none if absent).
  std::vector<Section> table_array(std::string_view key);
  /// A 3-vector of numbers, e.g. normal = [0, 0, 1] (units: SI of `dimension`).
  std::array<double, 3> vector3(std::string_view key, units::Dimension dimension,
                                std::optional<std::array<double, 3>> fallback);
  [[nodiscard]] bool has(std::string_view key) const;
  [[nodiscard]] const std::string& path() const { return path_; }

  /// A quantity: a bare number (SI) or a string with units ("50 km"). Missing and no default: error.
  double quantity(std::string_view key, units::Dimension dimension, std::optional<double> fallback);
  std::optional<double> optional_quantity(std::string_view key, units::Dimension dimension);
  /// A pure number (integers are accepted).
  double number(std::string_view key, std::optional<double> fallback);
  std::int64_t integer(std::string_view key, std::optional<std::int64_t> fallback);
  std::optional<std::int64_t> optional_integer(std::string_view key);
  bool boolean(std::string_view key, std::optional<bool> fallback);
  std::string text(std::string_view key, std::optional<std::string> fallback);
  std::optional<std::string> optional_text(std::string_view key);
  /// One of `options`; the error lists them (and suggests the closest).
  std::string choice(std::string_view key, const std::vector<std::string>& options,
                     std::optional<std::string> fallback);

  /// A sub-table (absent: a Section with present() == false). Known as a key of this section.
  Section sub(std::string_view key);
  /// Declares keys that are valid here but read elsewhere (or deliberately ignored).
  void allow(std::string_view key);

  /// Throws for the first key in the table that nobody asked for, with a "did you mean" suggestion.
  void reject_unknown_keys() const;

  /// "file:line: <path>.<key> <what>" as a ConfigError; line of the key if present, else of the table.
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  /// Location prefix "file:line" of a key (or of the table).
  [[nodiscard]] std::string where(std::string_view key) const;

 private:
  const toml::value* find(std::string_view key) const;
  /// Throws the "not a known key" error for `key` of the table, suggesting `suggestion` (or the closest).
  [[noreturn]] void unknown_key(const std::string& key, std::optional<std::string> suggestion) const;
  /// If `missing` is absent because the table has a misspelling of it (or of another declared key that is
  /// absent), throws the unknown-key error for the misspelling: the typo is the mistake, not the omission.
  void reject_misspelling_of(std::string_view missing) const;
  void record(std::string_view key, std::string value, std::string unit, bool from_default);
  [[nodiscard]] std::string dotted(std::string_view key) const;

  const toml::value* table_;
  std::string path_;
  std::string file_;
  std::vector<ResolvedKey>* resolved_;
  std::vector<std::string> known_;
};

/// TOML literal of a string (quoted, escaped; control characters as escapes, so it is always valid TOML).
[[nodiscard]] std::string toml_string(std::string_view text);

/// `text` with line breaks and other control characters escaped: an error message stays one line.
[[nodiscard]] std::string one_line(std::string_view text);

}  // namespace gravel::config
