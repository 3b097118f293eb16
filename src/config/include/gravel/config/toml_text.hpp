// config: TOML text -> toml::value with gravel's errors, for files that are not run configs (suite files).
#pragma once

#include <string>
#include <string_view>
#include <toml.hpp>

namespace gravel::config {

/// Parses TOML `text`; a syntax error is one ConfigError sentence "name:line: TOML syntax error: ...".
[[nodiscard]] toml::value parse_toml_text(const std::string& text, const std::string& name);

/// `root` (a table) as a TOML document: the keys parsed from `file` in its order, then the others (e.g.
/// overrides); floats in their shortest exact form; sub-tables as [a.b] headers, arrays of tables as [[a.b]].
[[nodiscard]] std::string write_toml(const toml::value& root, const std::string& file);

/// TOML literal of a string (quoted, escaped; control characters as escapes, so it is always valid TOML).
[[nodiscard]] std::string toml_string(std::string_view text);

/// `text` with line breaks and other control characters escaped: an error message stays one line.
[[nodiscard]] std::string one_line(std::string_view text);

}  // namespace gravel::config
