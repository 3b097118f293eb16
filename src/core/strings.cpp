#include "gravel/core/strings.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>

namespace gravel {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

namespace {

char lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

std::string lowered(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = lower(c);
  return out;
}

std::size_t common_prefix(std::string_view a, std::string_view b) {
  std::size_t n = 0;
  while (n < a.size() && n < b.size() && lower(a[n]) == lower(b[n])) ++n;
  return n;
}

}  // namespace

std::optional<std::string> closest_match(std::string_view word, const std::vector<std::string>& candidates) {
  // Ties in edit distance are common between short names ("kmm" is one edit from "km" and from "mm"). Break
  // them the way typos happen: a slip of case ("Km") first, then the candidate that starts like the word
  // (people start a name right and slip towards its end), then the first listed.
  struct Score {
    std::size_t distance, folded_distance, prefix;
    bool better_than(const Score& o) const {
      if (distance != o.distance) return distance < o.distance;
      if (folded_distance != o.folded_distance) return folded_distance < o.folded_distance;
      return prefix > o.prefix;
    }
  };
  const std::string folded = lowered(word);
  std::optional<std::string> best;
  Score best_score{};
  for (const auto& c : candidates) {
    const Score score{edit_distance(word, c), edit_distance(folded, lowered(c)), common_prefix(word, c)};
    if (!best || score.better_than(best_score)) {
      best = c;
      best_score = score;
    }
  }
  // A typo changes a few characters; beyond that a suggestion is noise.
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  if (best && best_score.distance <= limit && best_score.distance < std::max(word.size(), best->size()))
    return best;
  return std::nullopt;
}

std::string join(const std::vector<std::string>& parts, std::string_view separator) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i) out += separator;
    out += parts[i];
  }
  return out;
}

std::string format_double(double value) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  std::string s(buf, ec == std::errc() ? end : buf);
  // TOML needs a '.' or exponent to read a float back as a float.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string format_sig(double value, int digits) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (value == 0.0) return "0";
  digits = std::clamp(digits, 1, 17);
  // printf rounds the decimal digits correctly; the mantissa's digits and the exponent are then laid out
  // plainly or kept in exponent form.
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*e", digits - 1, std::abs(value));
  const std::string text(buf);
  const std::size_t e = text.find('e');
  std::string mantissa;  // the significant digits, without the point
  for (std::size_t k = 0; k < e; ++k)
    if (text[k] != '.') mantissa += text[k];
  while (mantissa.size() > 1 && mantissa.back() == '0') mantissa.pop_back();
  const int exponent = std::atoi(text.c_str() + e + 1);
  const std::string sign = value < 0 ? "-" : "";
  if (exponent < -4 || exponent >= 6) {
    std::string out = sign + mantissa.substr(0, 1);
    if (mantissa.size() > 1) out += "." + mantissa.substr(1);
    char tail[16];
    std::snprintf(tail, sizeof tail, "e%c%02d", exponent < 0 ? '-' : '+', std::abs(exponent));
    return out + tail;
  }
  if (exponent < 0) return sign + "0." + std::string(static_cast<std::size_t>(-exponent - 1), '0') + mantissa;
  const std::size_t n_int = static_cast<std::size_t>(exponent) + 1;
  if (mantissa.size() <= n_int) return sign + mantissa + std::string(n_int - mantissa.size(), '0');
  return sign + mantissa.substr(0, n_int) + "." + mantissa.substr(n_int);
}

std::string shell_quoted(std::string_view word) {
  std::string out = "'";
  for (const char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace gravel
