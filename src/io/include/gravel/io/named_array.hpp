// io: a named table of numbers that is not a ParticleSet column (checkpoint extras, exports, test files).
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace gravel::io {

/// One rank's rows of a named array: values.size() / components rows of `components` numbers each. Written
/// as dataset [rows] (components == 1) or [rows, components], the rows of all ranks concatenated in rank
/// order. The number of rows need not equal the number of particles: variable-length per-particle data
/// (e.g. SSDEM contact histories) is stored flattened, with the owning particle's id in the row itself.
struct NamedArray {
  using Values = std::variant<std::vector<double>, std::vector<std::int64_t>, std::vector<std::uint64_t>,
                              std::vector<std::int32_t>>;
  std::string name;  // dataset name: letters, digits, '_' (no '/')
  std::string unit;  // SI unit, written as the `units` attribute ("" for pure numbers)
  std::size_t components = 1;
  Values values;

  [[nodiscard]] std::size_t rows() const {
    const std::size_t n = std::visit([](const auto& v) { return v.size(); }, values);
    return components == 0 ? 0 : n / components;
  }
};

}  // namespace gravel::io
