// core: small string helpers shared by the config reader, the unit parser and the CLI.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gravel {

/// Levenshtein edit distance.
[[nodiscard]] std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `word` if it is close enough to be a plausible typo (for "did you mean").
[[nodiscard]] std::optional<std::string> closest_match(std::string_view word,
                                                       const std::vector<std::string>& candidates);

/// Joins with a separator: join({"a","b"}, ", ") == "a, b".
[[nodiscard]] std::string join(const std::vector<std::string>& parts, std::string_view separator);

/// Shortest decimal text that reads back to exactly `value` ("%.17g" trimmed).
[[nodiscard]] std::string format_double(double value);

}  // namespace gravel
