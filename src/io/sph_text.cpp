// io: the SPH text-table reader: plain or gzip-compressed (zlib reads both), columns by name or number.
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/io/sph_input.hpp"
#include "sph_check.hpp"

namespace gravel::io {

namespace {

/// Lines of a plain or gzip-compressed file, without their line ends.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), buffer_(1 << 16) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw IoError(path + ": no such SPH file.");
    errno = 0;
    file_ = gzopen(path.c_str(), "rb");
    if (!file_)
      throw IoError(path + ": cannot open the SPH table (" +
                    std::string(errno ? std::strerror(errno) : "zlib") + ").");
    gzbuffer(file_, 1 << 18);
  }
  ~LineReader() { gzclose(file_); }
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  /// The next line in `line` (valid until the next call); false at the end of the file.
  bool next(std::string_view& line) {
    long_line_.clear();
    bool any = false;
    for (;;) {
      const char* got = gzgets(file_, buffer_.data(), static_cast<int>(buffer_.size()));
      if (!got) {
        int status = Z_OK;
        const char* message = gzerror(file_, &status);
        if (status != Z_OK && status != Z_STREAM_END)
          throw IoError(path_ + ": cannot read line " + std::to_string(number_ + 1) + " (zlib: " + message +
                        ").");
        break;
      }
      any = true;
      const std::size_t length = std::strlen(got);
      const bool complete = length > 0 && got[length - 1] == '\n';
      if (complete && long_line_.empty()) {  // the usual case: the whole line fits, no copy
        line = trim_end(std::string_view(got, length));
        ++number_;
        return true;
      }
      long_line_.append(got, length);
      if (complete) break;
    }
    if (!any) return false;
    line = trim_end(long_line_);
    ++number_;
    return true;
  }
  [[nodiscard]] std::size_t number() const { return number_; }

 private:
  static std::string_view trim_end(std::string_view s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.remove_suffix(1);
    return s;
  }
  std::string path_;
  gzFile file_ = nullptr;
  std::vector<char> buffer_;
  std::string long_line_;
  std::size_t number_ = 0;
};

bool separator(char c) {
  return c == ' ' || c == '\t' || c == ',' || c == '\r' || c == '\v' || c == '\f';
}

void split(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && separator(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !separator(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
}

std::string_view strip_leading_blanks(std::string_view line) {
  while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
  return line;
}

std::optional<double> parse_number(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

enum Slot : std::size_t { kX, kY, kZ, kVx, kVy, kVz, kMass, kDensity, kSml, kMaterial, kDamage, kSlots };

/// Accepted header names per slot, lower case; the first is the one used in messages.
const std::array<std::vector<std::string_view>, kSlots>& aliases() {
  static const std::array<std::vector<std::string_view>, kSlots> table = {{
      {"x"},
      {"y"},
      {"z"},
      {"vx"},
      {"vy"},
      {"vz"},
      {"m", "mass"},
      {"rho", "density"},
      {"h", "sml", "hsml", "smoothing_length"},
      {"material", "mat", "material_type", "material_id", "materialids"},
      {"damage"},
  }};
  return table;
}

constexpr std::array<bool, kSlots> kRequired = {true, true, true, true,  true, true,
                                                true, true, true, false, false};

struct Layout {
  std::array<std::optional<std::size_t>, kSlots> index;
  std::array<std::string, kSlots> label;  // "column rho" or "column 7"
};

Layout layout_from_numbers(const SphColumnNumbers& c) {
  Layout layout;
  layout.index = {c.x,        c.y,     c.z, c.vx, c.vy, c.vz, c.mass, c.density, c.smoothing_length,
                  c.material, c.damage};
  for (std::size_t s = 0; s < kSlots; ++s)
    if (layout.index[s]) layout.label[s] = "column " + std::to_string(*layout.index[s]);
  return layout;
}

Layout layout_from_names(const std::vector<std::string_view>& names, const std::string& path,
                         std::size_t header_line) {
  Layout layout;
  for (std::size_t s = 0; s < kSlots; ++s) {
    for (std::size_t k = 0; k < names.size() && !layout.index[s]; ++k) {
      const std::string name = lower(names[k]);
      for (std::string_view alias : aliases()[s])
        if (name == alias) {
          layout.index[s] = k;
          layout.label[s] = "column " + std::string(names[k]);
        }
    }
    if (!layout.index[s] && kRequired[s]) {
      std::vector<std::string> accepted(aliases()[s].begin(), aliases()[s].end());
      throw IoError(path + ": " +
                    (header_line
                         ? "the header on line " + std::to_string(header_line) + " names no column " +
                               join(accepted, " or ")
                         : "no header line names the columns (looked for " + join(accepted, " or ") + ")") +
                    "; name it or give the column numbers.");
    }
  }
  return layout;
}

}  // namespace

SphState read_sph_text(const std::string& path, const std::optional<SphColumnNumbers>& columns,
                       const SphUnits& units) {
  LineReader reader(path);
  std::optional<Layout> layout;
  if (columns) layout = layout_from_numbers(*columns);

  SphState state;
  state.source = path;
  std::vector<std::size_t> line_of;  // line number of each particle, for messages
  std::vector<std::string_view> tokens;
  std::string last_comment;  // the candidate header when columns go by name
  std::size_t last_comment_line = 0;
  bool with_damage = false;
  std::size_t needed = 0;  // columns a data row must have

  std::string_view line;
  while (reader.next(line)) {
    const std::string_view content = strip_leading_blanks(line);
    if (content.empty()) continue;
    if (content.front() == '#') {
      if (!layout) {
        last_comment.assign(content.substr(1));
        last_comment_line = reader.number();
      }
      continue;
    }
    split(content, tokens);
    if (tokens.empty()) continue;
    if (!layout) {
      if (!parse_number(tokens[0])) {  // a header line of names
        layout = layout_from_names(tokens, path, reader.number());
        continue;
      }
      std::vector<std::string_view> names;
      split(last_comment, names);
      layout = layout_from_names(names, path, last_comment_line);
    }
    if (needed == 0) {
      for (const auto& index : layout->index)
        if (index) needed = std::max(needed, *index + 1);
      with_damage = layout->index[kDamage].has_value();
    }
    const std::size_t i = state.mass.size();
    if (tokens.size() < needed) {
      std::size_t missing = 0;
      for (std::size_t s = 0; s < kSlots; ++s)
        if (layout->index[s] && *layout->index[s] >= tokens.size()) {
          missing = s;
          break;
        }
      throw IoError(path + ": line " + std::to_string(reader.number()) + " (particle " + std::to_string(i) +
                    ") has " + std::to_string(tokens.size()) + " values, too few for " +
                    layout->label[missing] + " (column " + std::to_string(*layout->index[missing]) +
                    ", counting from 0).");
    }
    std::array<double, kSlots> value{};
    for (std::size_t s = 0; s < kSlots; ++s) {
      if (!layout->index[s]) continue;
      const std::string_view token = tokens[*layout->index[s]];
      const auto number = parse_number(token);
      if (!number)
        throw IoError(path + ": " + layout->label[s] + " of particle " + std::to_string(i) + " (line " +
                      std::to_string(reader.number()) + ") is \"" + std::string(token) + "\", not a number.");
      value[s] = *number;
    }
    if (layout->index[kMaterial]) {
      const double m = value[kMaterial];
      if (!(m == std::floor(m) && std::abs(m) <= std::numeric_limits<std::int32_t>::max()))
        throw IoError(path + ": " + layout->label[kMaterial] + " of particle " + std::to_string(i) +
                      " (line " + std::to_string(reader.number()) + ") is " + format_double(m) +
                      "; material ids must be integers.");
    }
    state.position.emplace_back(value[kX], value[kY], value[kZ]);
    state.velocity.emplace_back(value[kVx], value[kVy], value[kVz]);
    state.mass.push_back(value[kMass]);
    state.density.push_back(value[kDensity]);
    state.smoothing_length.push_back(value[kSml]);
    state.material.push_back(static_cast<std::int32_t>(value[kMaterial]));
    if (with_damage) state.damage.push_back(value[kDamage]);
    line_of.push_back(reader.number());
  }
  if (state.size() == 0) throw IoError(path + ": the SPH table holds no particles.");

  // Field names for messages: "column rho", "columns vx, vy, vz"; by number "column 7 (density)".
  const auto column = [&](Slot s) { return layout->label[s].substr(std::strlen("column ")); };
  const auto triple = [&](Slot a, const char* what) {
    return "columns " + column(a) + ", " + column(Slot(a + 1)) + ", " + column(Slot(a + 2)) +
           (columns ? std::string(" (") + what + ")" : "");
  };
  const auto single = [&](Slot s, const char* what) {
    return layout->label[s] + (columns ? std::string(" (") + what + ")" : "");
  };
  const sph::FieldNames names{triple(kX, "position"),
                              triple(kVx, "velocity"),
                              single(kMass, "mass"),
                              single(kDensity, "density"),
                              single(kSml, "smoothing length"),
                              with_damage ? single(kDamage, "damage") : ""};
  sph::check_values(state, path, names, [&](std::size_t i) {
    return "particle " + std::to_string(i) + " (line " + std::to_string(line_of[i]) + ")";
  });
  sph::apply_units(state, units, path);
  return state;
}

}  // namespace gravel::io
