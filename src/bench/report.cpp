#include "gravel/bench/report.hpp"

#include <cmath>
#include <cstdio>

#include "gravel/core/strings.hpp"

namespace gravel::bench {

namespace {

/// s as a JSON string literal: quotes, backslashes and control characters escaped (paths and error
/// messages go into the reports).
std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char code[8];
      std::snprintf(code, sizeof code, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += code;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

std::string BenchReport::json() const {
  std::string out = "{";
  for (std::size_t k = 0; k < entries_.size(); ++k) {
    if (k) out += ", ";
    out += json_string(entries_[k].first) + ": ";
    std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, std::string>)
            out += json_string(v);
          else if constexpr (std::is_same_v<T, double>)
            out += std::isfinite(v) ? format_double(v) : "null";
          else
            out += std::to_string(v);
        },
        entries_[k].second);
  }
  return out + "}";
}

void BenchReport::print(bool as_json) const {
  if (as_json) {
    std::printf("%s\n", json().c_str());
    return;
  }
  for (const auto& [key, value] : entries_) {
    std::string text;
    std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, std::string>)
            text = v;
          else if constexpr (std::is_same_v<T, double>) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "%.4g", v);
            text = buf;
          } else
            text = std::to_string(v);
        },
        value);
    std::printf("  %-34s %s\n", key.c_str(), text.c_str());
  }
}

}  // namespace gravel::bench
