#include "gravel/core/units.hpp"

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "gravel/core/constants.hpp"
#include "gravel/core/strings.hpp"

namespace gravel::units {
namespace {

struct UnitSymbol {
  std::string_view symbol;
  double factor;  // SI value of one unit
  Dimension dimension;
};

constexpr double deg = constants::pi / 180.0;

// Only explicit symbols (no automatic SI prefixes): "Mm" or "ms" are ambiguous enough in practice.
constexpr std::array kSymbols = {
    UnitSymbol{"m", 1.0, length},
    UnitSymbol{"mm", 1e-3, length},
    UnitSymbol{"cm", 1e-2, length},
    UnitSymbol{"km", 1e3, length},
    UnitSymbol{"au", constants::au, length},
    UnitSymbol{"AU", constants::au, length},
    UnitSymbol{"kg", 1.0, mass},
    UnitSymbol{"g", 1e-3, mass},
    UnitSymbol{"t", 1e3, mass},
    UnitSymbol{"M_sun", constants::solar_mass, mass},
    UnitSymbol{"M_earth", constants::earth_mass, mass},
    UnitSymbol{"s", 1.0, time},
    UnitSymbol{"ms", 1e-3, time},
    UnitSymbol{"us", 1e-6, time},
    UnitSymbol{"min", 60.0, time},
    UnitSymbol{"h", 3600.0, time},
    UnitSymbol{"hr", 3600.0, time},
    UnitSymbol{"d", 86400.0, time},
    UnitSymbol{"day", 86400.0, time},
    UnitSymbol{"yr", constants::julian_year, time},
    UnitSymbol{"kyr", 1e3 * constants::julian_year, time},
    UnitSymbol{"Myr", 1e6 * constants::julian_year, time},
    UnitSymbol{"Hz", 1.0, frequency},
    UnitSymbol{"rpm", 2.0 * constants::pi / 60.0, frequency},
    UnitSymbol{"N", 1.0, force},
    UnitSymbol{"J", 1.0, energy},
    UnitSymbol{"Pa", 1.0, pressure},
    UnitSymbol{"kPa", 1e3, pressure},
    UnitSymbol{"MPa", 1e6, pressure},
    UnitSymbol{"GPa", 1e9, pressure},
    UnitSymbol{"rad", 1.0, dimensionless},
    UnitSymbol{"deg", deg, dimensionless},
    UnitSymbol{"rev", 2.0 * constants::pi, dimensionless},
};

Dimension scaled(Dimension d, int power) {
  return {d.length * power, d.mass * power, d.time * power};
}
Dimension combined(Dimension a, Dimension b) {
  return {a.length + b.length, a.mass + b.mass, a.time + b.time};
}

[[noreturn]] void fail(std::string_view text, const std::string& why) {
  throw std::invalid_argument("cannot read \"" + std::string(text) + "\" as a quantity: " + why);
}

const UnitSymbol& find_symbol(std::string_view text, std::string_view symbol) {
  for (const auto& u : kSymbols)
    if (u.symbol == symbol) return u;
  std::vector<std::string> names;
  for (const auto& u : kSymbols) names.emplace_back(u.symbol);
  std::string why = "unknown unit \"" + std::string(symbol) + "\"";
  if (auto guess = closest_match(symbol, names)) why += " (did you mean \"" + *guess + "\"?)";
  fail(text, why);
}

bool is_symbol_char(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
}
bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

// Exponents beyond this are typos ("m^30" for "m^3"); the limit also keeps the dimension arithmetic small.
constexpr int kMaxExponent = 12;

struct Parsed {
  Quantity quantity;
  bool has_unit = false;  // false: a bare number
};

Parsed parse_text(std::string_view text) {
  std::size_t pos = 0;
  const auto skip_space = [&] {
    while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
  };
  skip_space();
  if (pos == text.size()) fail(text, "it is empty (write a number and a unit, e.g. \"50 km\")");

  // from_chars takes no leading '+', but "+5 km" is a fine way to write 5 km.
  if (text[pos] == '+' && pos + 1 < text.size() && (is_digit(text[pos + 1]) || text[pos + 1] == '.')) ++pos;
  double number = 0.0;
  const char* begin = text.data() + pos;
  const auto [end, ec] = std::from_chars(begin, text.data() + text.size(), number);
  if (ec == std::errc::result_out_of_range)
    fail(text, "the number " + std::string(begin, end) + " is out of range");
  if (ec != std::errc() || end == begin)
    fail(text, "it does not start with a number (write a number and a unit, e.g. \"50 km\")");
  if (!std::isfinite(number)) fail(text, "the number is not finite");
  pos += static_cast<std::size_t>(end - begin);

  Parsed out{{number, dimensionless}, false};
  Quantity& q = out.quantity;
  bool divide = false;
  bool expect_factor = false;
  for (;;) {
    skip_space();
    if (pos >= text.size()) break;
    const char c = text[pos];
    if (c == '/' || c == '*') {
      if (expect_factor) fail(text, std::string("two operators in a row at '") + c + "'");
      divide = (c == '/');
      expect_factor = true;
      ++pos;
      continue;
    }
    if (!is_symbol_char(c)) fail(text, std::string("unexpected character '") + c + "'");
    const std::size_t start = pos;
    while (pos < text.size() && is_symbol_char(text[pos])) ++pos;
    const UnitSymbol& unit = find_symbol(text, text.substr(start, pos - start));
    int power = 1;
    if (pos < text.size() && text[pos] == '^') {
      ++pos;
      if (pos + 1 < text.size() && text[pos] == '+' && is_digit(text[pos + 1])) ++pos;
      const char* p = text.data() + pos;
      const auto [e, perr] = std::from_chars(p, text.data() + text.size(), power);
      const bool is_integer = e != p && (e == text.data() + text.size() || *e != '.');
      if (perr == std::errc::result_out_of_range || (is_integer && std::abs(power) > kMaxExponent))
        fail(text, "the exponent " + std::string(p, e) + " is too large (at most " +
                       std::to_string(kMaxExponent) + ")");
      if (perr != std::errc() || !is_integer) fail(text, "'^' must be followed by an integer exponent");
      pos += static_cast<std::size_t>(e - p);
    }
    if (divide) power = -power;
    q.value *= std::pow(unit.factor, power);
    q.dimension = combined(q.dimension, scaled(unit.dimension, power));
    out.has_unit = true;
    divide = false;
    expect_factor = false;
  }
  if (expect_factor) fail(text, "it ends with an operator");
  if (!std::isfinite(q.value)) fail(text, "its value in SI units is not finite (too large)");
  return out;
}

/// "a length", "an acceleration".
std::string with_article(const std::string& noun) {
  const bool vowel = !noun.empty() && std::string_view("aeiou").find(noun[0]) != std::string_view::npos;
  return (vowel ? "an " : "a ") + noun;
}

}  // namespace

Quantity parse(std::string_view text) {
  return parse_text(text).quantity;
}

double parse_as(std::string_view text, Dimension expected) {
  const Parsed p = parse_text(text);
  // A bare number is SI by convention; anything with a unit must match the expected dimension.
  if (p.has_unit && !(p.quantity.dimension == expected)) {
    std::string why = "\"";  // appended piecewise: GCC 12 warns falsely (-Wrestrict) on "literal" + string
    why.append(text).append("\" is ").append(with_article(describe(p.quantity.dimension)));
    why.append(", expected ").append(with_article(describe(expected)));
    if (expected == dimensionless)
      why += " (no unit, or rad/deg/rev)";
    else
      why += " (SI unit: " + si_unit(expected) + ")";
    throw std::invalid_argument(why);
  }
  return p.quantity.value;
}

std::string si_unit(Dimension d) {
  std::string out;
  const auto term = [&](const char* symbol, int power) {
    if (power == 0) return;
    if (!out.empty()) out += ' ';
    out += symbol;
    if (power != 1) {
      out += '^';
      out += std::to_string(power);
    }
  };
  if (d == speed) return "m/s";
  if (d == acceleration) return "m/s^2";
  term("kg", d.mass);
  term("m", d.length);
  term("s", d.time);
  return out;
}

std::string describe(Dimension d) {
  struct Named {
    Dimension d;
    const char* name;
  };
  static constexpr std::array names = {
      Named{dimensionless, "pure number"},
      Named{length, "length"},
      Named{mass, "mass"},
      Named{time, "time"},
      Named{speed, "speed"},
      Named{acceleration, "acceleration"},
      Named{density, "density"},
      Named{frequency, "rate"},
      Named{force, "force"},
      Named{stiffness, "stiffness"},
      Named{pressure, "pressure"},
      Named{energy, "energy"},
  };
  for (const auto& n : names)
    if (n.d == d) return n.name;
  return "quantity in " + si_unit(d);
}

std::string format_time(double seconds) {
  struct Scale {
    double s;
    const char* unit;
  };
  static constexpr std::array scales = {Scale{constants::julian_year, "yr"},
                                        Scale{86400.0, "d"},
                                        Scale{3600.0, "h"},
                                        Scale{60.0, "min"},
                                        Scale{1.0, "s"},
                                        Scale{1e-3, "ms"},
                                        Scale{1e-6, "us"}};
  const double a = std::abs(seconds);
  if (a == 0.0 || !std::isfinite(a)) {  // no scale fits: "0 s", "inf s"
    char buf[16];
    std::snprintf(buf, sizeof buf, "%g s", seconds);
    return buf;
  }
  for (const auto& sc : scales) {
    if (a >= sc.s || sc.s == 1e-6) {
      char buf[48];
      std::snprintf(buf, sizeof buf, "%.4g %s", seconds / sc.s, sc.unit);
      return buf;
    }
  }
  return "0 s";
}

}  // namespace gravel::units
