#include "section.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"

namespace gravel::config {
namespace {

std::string type_name(const toml::value& v) {
  switch (v.type()) {
    case toml::value_t::boolean:
      return "a boolean";
    case toml::value_t::integer:
      return "an integer";
    case toml::value_t::floating:
      return "a floating-point number";
    case toml::value_t::string:
      return "a string";
    case toml::value_t::array:
      return "an array";
    case toml::value_t::table:
      return "a table";
    default:
      return "a date/time";
  }
}

std::string example_for(units::Dimension d) {
  if (d == units::length) return "\"50 km\"";
  if (d == units::mass) return "\"1e15 kg\"";
  if (d == units::time) return "\"10 s\"";
  if (d == units::speed) return "\"5 km/s\"";
  if (d == units::density) return "\"2.5 g/cm^3\"";
  if (d == units::acceleration) return "\"9.81 m/s^2\"";
  if (d == units::frequency) return "\"1e-4 rad/s\"";
  if (d == units::stiffness) return "\"1e5 N/m\"";
  if (d == units::pressure) return "\"10 Pa\"";
  return "\"1 " + units::si_unit(d) + "\"";
}

/// toml11 3.7 saturates numbers that do not fit (99999999999999999999 reads as INT64_MAX, 1e999 as DBL_MAX)
/// where TOML requires an error. Values at those limits are read again from their literal text; returns
/// the literal if it is out of range.
std::optional<std::string> out_of_range(const toml::value& v) {
  const bool at_limit = (v.is_integer() && (v.as_integer() == std::numeric_limits<std::int64_t>::max() ||
                                            v.as_integer() == std::numeric_limits<std::int64_t>::min())) ||
                        (v.is_floating() && std::abs(v.as_floating()) == std::numeric_limits<double>::max());
  if (!at_limit) return std::nullopt;
  const auto loc = v.location();
  if (loc.column() < 1 || loc.column() - 1 + loc.region() > loc.line_str().size()) return std::nullopt;
  const std::string text = loc.line_str().substr(loc.column() - 1, loc.region());
  std::string literal = text;
  literal.erase(std::remove(literal.begin(), literal.end(), '_'), literal.end());
  if (!literal.empty() && literal[0] == '+') literal.erase(0, 1);
  std::errc ec{};
  if (v.is_floating()) {
    double parsed = 0.0;
    ec = std::from_chars(literal.data(), literal.data() + literal.size(), parsed).ec;
  } else {
    int base = 10;
    if (literal.size() > 2 && literal[0] == '0' &&
        (literal[1] == 'x' || literal[1] == 'o' || literal[1] == 'b')) {
      base = literal[1] == 'x' ? 16 : literal[1] == 'o' ? 8 : 2;
      literal.erase(0, 2);
    }
    std::int64_t parsed = 0;
    ec = std::from_chars(literal.data(), literal.data() + literal.size(), parsed, base).ec;
  }
  if (ec == std::errc::result_out_of_range) return text;
  return std::nullopt;
}

const char* type_word(Type t) {
  switch (t) {
    case Type::number:
      return "number";
    case Type::integer:
      return "integer";
    case Type::quantity:
      return "quantity";
    case Type::boolean:
      return "boolean";
    case Type::text:
      return "string";
    case Type::choice:
      return "choice";
    default:
      return "vector3";
  }
}

/// A bound of a range as the messages and the docs show it: whole numbers without ".0".
std::string bound(double v) {
  if (v == std::nearbyint(v) && std::abs(v) < 1e15) return std::to_string(static_cast<std::int64_t>(v));
  return format_double(v);
}

}  // namespace

std::vector<std::string> options_of(const KeySpec& key) {
  std::vector<std::string> out;
  std::string_view rest = key.options;
  while (!rest.empty()) {
    const std::size_t end = rest.find(' ');
    out.emplace_back(rest.substr(0, end));
    if (end == std::string_view::npos) break;
    rest.remove_prefix(end + 1);
  }
  return out;
}

std::string describe_range(const Range& r) {
  if (r.has_lo() && r.has_hi())
    return std::string("in ") + (r.lo_open ? "(" : "[") + bound(r.lo) + ", " + bound(r.hi) +
           (r.hi_open ? ")" : "]");
  if (r.has_lo()) return (r.lo_open ? "> " : ">= ") + bound(r.lo);
  if (r.has_hi()) return (r.hi_open ? "< " : "<= ") + bound(r.hi);
  return "any";
}

std::string with_unit(double value, units::Dimension dimension) {
  const std::string unit = units::si_unit(dimension);
  return format_double(value) + (unit.empty() ? "" : " " + unit);
}

std::string toml_string(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (u < 0x20 || u == 0x7f) {  // TOML forbids raw control characters in basic strings
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(u));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string one_line(std::string_view text) {
  std::string out;
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n')
      out += "\\n";
    else if (c == '\r')
      out += "\\r";
    else if (u < 0x20 && c != '\t')
      out += '?';
    else
      out += c;
  }
  return out;
}

void Section::expect(const KeySpec& key, Type type, std::initializer_list<Need> needs) const {
  if (key.type == type && std::find(needs.begin(), needs.end(), key.need) != needs.end()) return;
  throw std::logic_error("config: " + dotted(key.name) + " is declared as a " + type_word(key.type) +
                         " and read as a " + type_word(type) + " (or with another default)");
}

Section::Section(const toml::value* table, std::string path, std::string file,
                 std::vector<ResolvedKey>* resolved)
    : table_(table), path_(std::move(path)), file_(std::move(file)), resolved_(resolved) {}

const toml::value* Section::find(std::string_view key) const {
  if (!table_) return nullptr;
  const auto& t = table_->as_table();
  const auto it = t.find(std::string(key));
  return it == t.end() ? nullptr : &it->second;
}

bool Section::has(std::string_view key) const {
  return find(key) != nullptr;
}

std::string Section::dotted(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

std::string Section::where(std::string_view key) const {
  const toml::value* v = find(key);
  if (!v) v = table_;
  if (!v) return file_;
  const auto loc = v->location();
  const std::string& name = loc.file_name();
  if (name.empty() || name == "unknown file") return file_;
  if (name != file_) return name;  // an override (--set, a suite's axis): its origin is the best location
  return name + ":" + std::to_string(loc.line());
}

void Section::fail(std::string_view key, const std::string& what) const {
  if (!has(key)) reject_misspelling_of(key);
  throw ConfigError(one_line(where(key) + ": " + dotted(key) + " " + what + "."));
}

void Section::record(std::string_view key, std::string value, std::string unit, bool from_default) {
  known_.emplace_back(key);
  if (resolved_)
    resolved_->push_back({path_, std::string(key), std::move(value), std::move(unit), from_default});
}

void Section::allow(std::string_view key) {
  known_.emplace_back(key);
}

double Section::read_quantity(std::string_view key, units::Dimension dimension,
                              std::optional<double> fallback) {
  const toml::value* v = find(key);
  const std::string unit = units::si_unit(dimension);
  if (!v) {
    if (!fallback)
      fail(key, "is required (a " + units::describe(dimension) + ", e.g. " + example_for(dimension) + ")");
    record(key, format_double(*fallback), unit, true);
    return *fallback;
  }
  if (const auto literal = out_of_range(*v)) fail(key, "is out of range, got " + *literal);
  double value = 0.0;
  if (v->is_integer()) {
    value = static_cast<double>(v->as_integer());
  } else if (v->is_floating()) {
    value = v->as_floating();
  } else if (v->is_string()) {
    try {
      value = units::parse_as(v->as_string().str, dimension);
    } catch (const std::invalid_argument& e) {
      fail(key, std::string("is not a valid ") + units::describe(dimension) + ": " + e.what());
    }
  } else {
    fail(key, "must be a " + units::describe(dimension) + " (a number in " + (unit.empty() ? "SI" : unit) +
                  " or a string with a unit, e.g. " + example_for(dimension) + "), got " + type_name(*v));
  }
  if (!std::isfinite(value)) fail(key, "must be finite");
  record(key, format_double(value), unit, false);
  return value;
}

double Section::read_number(std::string_view key, std::optional<double> fallback) {
  const toml::value* v = find(key);
  if (!v) {
    if (!fallback) fail(key, "is required (a number)");
    record(key, format_double(*fallback), "", true);
    return *fallback;
  }
  if (const auto literal = out_of_range(*v)) fail(key, "is out of range, got " + *literal);
  double value = 0.0;
  if (v->is_integer())
    value = static_cast<double>(v->as_integer());
  else if (v->is_floating())
    value = v->as_floating();
  else
    fail(key, "must be a number, got " + type_name(*v));
  if (!std::isfinite(value)) fail(key, "must be finite");
  record(key, format_double(value), "", false);
  return value;
}

std::int64_t Section::read_integer(std::string_view key, std::optional<std::int64_t> fallback) {
  const toml::value* v = find(key);
  if (!v) {
    if (!fallback) fail(key, "is required (an integer)");
    record(key, std::to_string(*fallback), "", true);
    return *fallback;
  }
  if (const auto literal = out_of_range(*v)) fail(key, "is out of range, got " + *literal);
  if (!v->is_integer()) {
    // 1e5 is a natural way to write a particle count: accept floats that are whole numbers.
    if (v->is_floating() && std::nearbyint(v->as_floating()) == v->as_floating() &&
        std::abs(v->as_floating()) < 9e15) {
      const auto value = static_cast<std::int64_t>(v->as_floating());
      record(key, std::to_string(value), "", false);
      return value;
    }
    if (v->is_floating() && std::nearbyint(v->as_floating()) == v->as_floating())
      fail(key, "is too large for an integer, got " + format_double(v->as_floating()));
    fail(key, "must be an integer, got " + type_name(*v));
  }
  record(key, std::to_string(v->as_integer()), "", false);
  return v->as_integer();
}

std::string Section::read_text(std::string_view key, std::optional<std::string> fallback) {
  const toml::value* v = find(key);
  if (!v) {
    if (!fallback) fail(key, "is required (a string)");
    record(key, toml_string(*fallback), "", true);
    return *fallback;
  }
  if (!v->is_string()) fail(key, "must be a string, got " + type_name(*v));
  record(key, toml_string(v->as_string().str), "", false);
  return v->as_string().str;
}

void Section::check_range(const KeySpec& key, double value, const std::string& shown) const {
  if (key.range.contains(value)) return;
  fail(key.name, "must be " + describe_range(key.range) +
                     (key.hint.empty() ? "" : " (" + std::string(key.hint) + ")") + ", got " + shown);
}

double Section::number(const KeySpec& key) {
  expect(key, Type::number, {Need::value, Need::required});
  const double v = read_number(key.name, key.need == Need::value ? std::optional(key.number) : std::nullopt);
  check_range(key, v, format_double(v));
  return v;
}

std::optional<double> Section::optional_number(const KeySpec& key) {
  expect(key, Type::number, {Need::optional});
  if (!has(key.name)) {
    allow(key.name);
    return std::nullopt;
  }
  const double v = read_number(key.name, std::nullopt);
  check_range(key, v, format_double(v));
  return v;
}

double Section::quantity(const KeySpec& key) {
  expect(key, Type::quantity, {Need::value, Need::required});
  const double v = read_quantity(key.name, key.dimension,
                                 key.need == Need::value ? std::optional(key.number) : std::nullopt);
  check_range(key, v, with_unit(v, key.dimension));
  return v;
}

double Section::quantity(const KeySpec& key, double derived) {
  expect(key, Type::quantity, {Need::derived});
  const double v = read_quantity(key.name, key.dimension, derived);
  check_range(key, v, with_unit(v, key.dimension));
  return v;
}

std::optional<double> Section::optional_quantity(const KeySpec& key) {
  expect(key, Type::quantity, {Need::optional, Need::derived});
  if (!has(key.name)) {
    allow(key.name);
    return std::nullopt;
  }
  const double v = read_quantity(key.name, key.dimension, std::nullopt);
  check_range(key, v, with_unit(v, key.dimension));
  return v;
}

std::int64_t Section::integer(const KeySpec& key) {
  expect(key, Type::integer, {Need::value, Need::required});
  const std::int64_t v =
      read_integer(key.name, key.need == Need::value ? std::optional(key.integer) : std::nullopt);
  check_range(key, static_cast<double>(v), std::to_string(v));
  return v;
}

std::optional<std::int64_t> Section::optional_integer(const KeySpec& key) {
  expect(key, Type::integer, {Need::optional});
  if (!has(key.name)) {
    allow(key.name);
    return std::nullopt;
  }
  const std::int64_t v = read_integer(key.name, std::nullopt);
  check_range(key, static_cast<double>(v), std::to_string(v));
  return v;
}

bool Section::boolean(const KeySpec& key) {
  expect(key, Type::boolean, {Need::value, Need::required});
  const toml::value* v = find(key.name);
  if (!v) {
    if (key.need == Need::required) fail(key.name, "is required (true or false)");
    record(key.name, key.flag ? "true" : "false", "", true);
    return key.flag;
  }
  if (!v->is_boolean()) fail(key.name, "must be true or false, got " + type_name(*v));
  record(key.name, v->as_boolean() ? "true" : "false", "", false);
  return v->as_boolean();
}

std::string Section::text(const KeySpec& key) {
  expect(key, Type::text, {Need::value, Need::required});
  return read_text(key.name, key.need == Need::value ? std::optional(std::string(key.text)) : std::nullopt);
}

std::string Section::text(const KeySpec& key, const std::string& derived) {
  expect(key, Type::text, {Need::derived});
  return read_text(key.name, derived);
}

std::string Section::choice(const KeySpec& key) {
  expect(key, Type::choice, {Need::value, Need::required});
  const std::vector<std::string> options = options_of(key);
  const toml::value* v = find(key.name);
  if (v && !v->is_string()) {
    fail(key.name, "must be one of \"" + join(options, "\", \"") + "\", got " + type_name(*v));
  }
  if (!v && key.need == Need::required)
    fail(key.name, "is required: one of \"" + join(options, "\", \"") + "\"");
  const std::string value = read_text(key.name, std::string(key.text));
  if (std::find(options.begin(), options.end(), value) == options.end()) {
    std::string what = "must be one of \"" + join(options, "\", \"") + "\", got \"" + value + "\"";
    if (auto guess = closest_match(value, options)) what += " (did you mean \"" + *guess + "\"?)";
    fail(key.name, what);
  }
  return value;
}

void Section::word(const KeySpec& key) {
  if (key.word.empty() || peek_text(key) != key.word)
    throw std::logic_error("config: " + dotted(key.name) + " does not hold its word");
  read_text(key.name, std::nullopt);
}

bool Section::is_string(const KeySpec& key) const {
  const toml::value* v = find(key.name);
  return v && v->is_string();
}

std::string Section::peek_text(const KeySpec& key) const {
  const toml::value* v = find(key.name);
  return v && v->is_string() ? v->as_string().str : std::string();
}

std::vector<Section> Section::table_array(const Table& table) {
  const std::string_view key = table.name();
  known_.emplace_back(key);
  std::vector<Section> out;
  const toml::value* v = find(key);
  if (!v) return out;
  if (!v->is_array()) fail(key, "must be an array of tables ([[" + dotted(key) + "]]), got " + type_name(*v));
  const auto& array = v->as_array();
  for (std::size_t k = 0; k < array.size(); ++k) {
    if (!array[k].is_table()) fail(key, "must be an array of tables ([[" + dotted(key) + "]])");
    out.emplace_back(&array[k], dotted(key) + "[" + std::to_string(k) + "]", file_, resolved_);
  }
  return out;
}

std::array<double, 3> Section::vector3(const KeySpec& spec) {
  expect(spec, Type::vector3, {Need::value, Need::required});
  const std::string_view key = spec.name;
  const toml::value* v = find(key);
  const std::string unit = units::si_unit(spec.dimension);
  const auto show = [](const std::array<double, 3>& a) {
    return "[" + format_double(a[0]) + ", " + format_double(a[1]) + ", " + format_double(a[2]) + "]";
  };
  if (!v) {
    if (spec.need == Need::required) fail(key, "is required (three numbers, e.g. [0, 0, 1])");
    record(key, show(spec.vector), unit, true);
    return spec.vector;
  }
  if (!v->is_array() || v->as_array().size() != 3) fail(key, "must be three numbers, e.g. [0, 0, 1]");
  std::array<double, 3> out{};
  for (int k = 0; k < 3; ++k) {
    const auto& e = v->as_array()[k];
    if (e.is_integer())
      out[k] = static_cast<double>(e.as_integer());
    else if (e.is_floating())
      out[k] = e.as_floating();
    else if (e.is_string()) {
      try {
        out[k] = units::parse_as(e.as_string().str, spec.dimension);
      } catch (const std::invalid_argument& x) {
        fail(key, std::string("has an invalid component: ") + x.what());
      }
    } else
      fail(key, "must be three numbers, e.g. [0, 0, 1]");
    if (!std::isfinite(out[k])) fail(key, "must be finite");
  }
  record(key, show(out), unit, false);
  return out;
}

Section Section::sub(const Table& table) {
  const std::string_view key = table.name();
  known_.emplace_back(key);
  const toml::value* v = find(key);
  if (v && !v->is_table()) fail(key, "must be a table ([" + dotted(key) + "]), got " + type_name(*v));
  return Section(v, dotted(key), file_, resolved_);
}

void Section::reject_unknown_keys() const {
  if (!table_) return;
  // Report the first unknown key in file order, so the message points at the earliest mistake.
  const toml::value* first = nullptr;
  std::string first_key;
  for (const auto& [key, value] : table_->as_table()) {
    if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
    if (!first || value.location().line() < first->location().line()) {
      first = &value;
      first_key = key;
    }
  }
  if (first) unknown_key(first_key, std::nullopt);
}

void Section::reject_misspelling_of(std::string_view missing) const {
  if (!table_) return;
  std::vector<std::string> candidates = known_;
  candidates.emplace_back(missing);
  const toml::value* first = nullptr;
  std::string first_key, first_guess;
  for (const auto& [key, value] : table_->as_table()) {
    if (std::find(candidates.begin(), candidates.end(), key) != candidates.end()) continue;
    const auto guess = closest_match(key, candidates);
    if (!guess || has(*guess)) continue;  // close to a key that is there: a plain unknown key, reported later
    if (!first || value.location().line() < first->location().line()) {
      first = &value;
      first_key = key;
      first_guess = *guess;
    }
  }
  if (first) unknown_key(first_key, first_guess);
}

void Section::unknown_key(const std::string& key, std::optional<std::string> suggestion) const {
  const toml::value* value = find(key);
  const bool is_section = value && value->is_table();
  std::string what = is_section ? "is not a known section" : "is not a known key";
  std::vector<std::string> candidates = known_;
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  if (!suggestion) suggestion = closest_match(key, candidates);
  if (suggestion) {
    what += "; did you mean " + dotted(*suggestion) + "?";
  } else if (!candidates.empty()) {
    what += " (known here: " + join(candidates, ", ") + ").";
  } else {
    what += ".";
  }
  throw ConfigError(one_line(where(key) + ": " + dotted(key) + " " + what));
}

}  // namespace gravel::config
