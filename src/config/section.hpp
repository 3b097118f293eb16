// config (internal): reading one TOML table with key tracking, units, defaults and located errors.
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <toml.hpp>
#include <vector>

#include "gravel/config/config.hpp"
#include "gravel/config/key_spec.hpp"
#include "gravel/config/toml_text.hpp"
#include "gravel/core/units.hpp"

namespace gravel::config {

/// A view of one table of the config. Each accessor takes the key's declaration (keys.hpp): its type,
/// default and allowed range, so that the errors ("must be in (0, 1], got 1.5") come from the tables.
/// It records the key as known (for the unknown-key check) and as resolved (for `gravel check`). Errors
/// name file:line and the dotted key. An accessor that does not fit the declaration (an integer read as a
/// number, a derived key read without its derived value) is a bug of the reader: std::logic_error.
class Section {
 public:
  /// `table` may be null (section absent: every key takes its default).
  Section(const toml::value* table, std::string path, std::string file, std::vector<ResolvedKey>* resolved);

  [[nodiscard]] bool present() const { return table_ != nullptr; }
  [[nodiscard]] bool has(std::string_view key) const;
  [[nodiscard]] bool has(const KeySpec& key) const { return has(key.name); }
  /// Whether the key holds a string, and its text (without recording the key as read).
  [[nodiscard]] bool is_string(const KeySpec& key) const;
  [[nodiscard]] std::string peek_text(const KeySpec& key) const;
  [[nodiscard]] const std::string& path() const { return path_; }

  /// Need::value or Need::required keys: the value, or the declared default, or the "is required" error.
  /// Need::derived keys: the value, or `derived` (the default the reader computed). Need::optional (and
  /// derived keys whose default a module computes later): the value, or nothing. Range-checked.
  double number(const KeySpec& key);
  std::optional<double> optional_number(const KeySpec& key);
  double quantity(const KeySpec& key);
  double quantity(const KeySpec& key, double derived);
  std::optional<double> optional_quantity(const KeySpec& key);
  std::int64_t integer(const KeySpec& key);
  std::optional<std::int64_t> optional_integer(const KeySpec& key);
  bool boolean(const KeySpec& key);
  std::string text(const KeySpec& key);
  std::string text(const KeySpec& key, const std::string& derived);
  /// One of the declared options; the error lists them (and suggests the closest).
  std::string choice(const KeySpec& key);
  /// A 3-vector of numbers, e.g. normal = [0, 0, 1] (units: SI of the key's dimension).
  std::array<double, 3> vector3(const KeySpec& key);
  /// The key holds its declared word instead of a value (run.dt = "auto"): records it as read.
  void word(const KeySpec& key);

  /// A sub-table (absent: a Section with present() == false), known as a key of this section.
  Section sub(const Table& table);
  /// An array of tables ([[section.key]]): one Section each (none if absent).
  std::vector<Section> table_array(const Table& table);
  /// Declares keys that are valid here but read elsewhere (or deliberately ignored).
  void allow(std::string_view key);

  /// Throws for the first key in the table that nobody asked for, with a "did you mean" suggestion.
  void reject_unknown_keys() const;

  /// "file:line: <path>.<key> <what>" as a ConfigError; line of the key if present, else of the table.
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  [[noreturn]] void fail(const KeySpec& key, const std::string& what) const { fail(key.name, what); }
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
  // The readers of one value: the fallback is the default (nullopt: required).
  double read_quantity(std::string_view key, units::Dimension dimension, std::optional<double> fallback);
  double read_number(std::string_view key, std::optional<double> fallback);
  std::int64_t read_integer(std::string_view key, std::optional<std::int64_t> fallback);
  std::string read_text(std::string_view key, std::optional<std::string> fallback);
  /// Throws "must be in (0, 1] (hint), got 1.5" if `value` is outside the key's range; `shown` is how
  /// the value reads in the message ("-5.0 s").
  void check_range(const KeySpec& key, double value, const std::string& shown) const;
  /// std::logic_error unless the key is declared with this type and one of these needs.
  void expect(const KeySpec& key, Type type, std::initializer_list<Need> needs) const;
  [[nodiscard]] std::string dotted(std::string_view key) const;

  const toml::value* table_;
  std::string path_;
  std::string file_;
  std::vector<ResolvedKey>* resolved_;
  std::vector<std::string> known_;
};

/// The options of a choice, in the declared order.
[[nodiscard]] std::vector<std::string> options_of(const KeySpec& key);

/// "in (0, 1]", "> 0", ">= 5": the allowed values, as the errors and docs/config.md say them.
[[nodiscard]] std::string describe_range(const Range& range);

/// "3600.0 s" style rendering of a value for messages.
[[nodiscard]] std::string with_unit(double value, units::Dimension dimension);

}  // namespace gravel::config
