// bench: the key-value report of a benchmark or accuracy command, printed as one JSON object (--json) or
// as aligned text; `gravel handoff --json` prints its report with it too.
#pragma once

#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace gravel::bench {

/// Key-value results printed as one JSON object (--json) or as aligned text.
class BenchReport {
 public:
  using Value = std::variant<std::int64_t, double, std::string>;
  template <class T>
  BenchReport& add(const std::string& key, const T& value) {
    if constexpr (std::is_integral_v<T>)
      entries_.emplace_back(key, Value(static_cast<std::int64_t>(value)));
    else if constexpr (std::is_floating_point_v<T>)
      entries_.emplace_back(key, Value(static_cast<double>(value)));
    else
      entries_.emplace_back(key, Value(std::string(value)));
    return *this;
  }
  void print(bool json) const;
  [[nodiscard]] std::string json() const;

 private:
  std::vector<std::pair<std::string, Value>> entries_;
};

}  // namespace gravel::bench
