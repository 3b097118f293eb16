// core: the one unit parser. "50 km", "2.5 g/cm^3", "5 km/s", "3 h", "1e-8 yr" -> SI numbers.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace gravel::units {

/// Physical dimension as integer exponents of length, mass and time (angles are dimensionless).
struct Dimension {
  int length = 0;
  int mass = 0;
  int time = 0;
  friend constexpr bool operator==(const Dimension&, const Dimension&) = default;
};

inline constexpr Dimension dimensionless{0, 0, 0};
inline constexpr Dimension length{1, 0, 0};
inline constexpr Dimension mass{0, 1, 0};
inline constexpr Dimension time{0, 0, 1};
inline constexpr Dimension speed{1, 0, -1};
inline constexpr Dimension acceleration{1, 0, -2};
inline constexpr Dimension density{-3, 1, 0};
inline constexpr Dimension frequency{0, 0, -1};  // also angular speed (rad/s)
inline constexpr Dimension force{1, 1, -2};
inline constexpr Dimension stiffness{0, 1, -2};  // N/m = kg s^-2
inline constexpr Dimension pressure{-1, 1, -2};  // Pa
inline constexpr Dimension energy{2, 1, -2};
inline constexpr Dimension gravitational_constant{3, -1, -2};

/// A value in SI with its dimension.
struct Quantity {
  double value = 0.0;
  Dimension dimension;
};

/// The SI unit of a dimension written out, e.g. "kg m^-3" or "m/s"; "" for dimensionless.
[[nodiscard]] std::string si_unit(Dimension d);

/// Parses "<number> [unit expression]". Units combine with spaces or '*', '/' (applies to the next
/// factor only) and '^' with an integer exponent, e.g. "kg m^-3", "g/cm^3", "m/s^2". Throws
/// std::invalid_argument with a sentence naming the offending part (and a suggestion when a unit is
/// misspelt), never returns a partial result.
[[nodiscard]] Quantity parse(std::string_view text);

/// Parses `text` and requires dimension `expected`; a bare number (no unit) is taken as SI.
[[nodiscard]] double parse_as(std::string_view text, Dimension expected);

/// Human-readable name of a dimension for error messages ("length", "speed", ...), or its SI unit.
[[nodiscard]] std::string describe(Dimension d);

/// Formats an SI value with a readable unit for logs, e.g. format_time(5400) == "1.5 h".
[[nodiscard]] std::string format_time(double seconds);

}  // namespace gravel::units
