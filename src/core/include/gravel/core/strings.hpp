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

/// Shortest decimal text that reads back to exactly `value` ("%.17g" trimmed). For values a user typed,
/// echoed back (config errors, `gravel check`), and for files that must read back exactly.
[[nodiscard]] std::string format_double(double value);

/// A measured or derived value for logs, notes and reports: rounded to `digits` significant digits (1 to
/// 17), trailing zeros dropped; plain for 1e-4 <= |value| < 1e6 ("30", "0.152", "33.8", "25700"), else in
/// exponent form ("3.9e+13", "1.23e-07"). A round-off tail such as 29.999999999999996 says nothing
/// about the measurement; three digits are what a log line needs. JSON keeps full precision instead.
[[nodiscard]] std::string format_sig(double value, int digits = 3);

/// One word for /bin/sh or bash, whatever it holds: 'it'\''s' (single quotes, each ' written '\'').
[[nodiscard]] std::string shell_quoted(std::string_view word);

}  // namespace gravel
