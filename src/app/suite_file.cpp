// app: reading a suite file — [suite], the [grid] axes and the [[list]] rows — into its runs, validated.
#include <glob.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>

#include "gravel/config/load.hpp"
#include "gravel/config/toml_text.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/io/atomic_file.hpp"
#include "suite.hpp"

namespace gravel::app {
namespace {

namespace fs = std::filesystem;

/// One axis: a dotted config key and its values (TOML text) with their labels for the run names.
struct Axis {
  std::string key;
  std::size_t line = 0;
  std::vector<std::string> values;
  std::vector<std::string> labels;
};

/// One setting of a [[list]] row, or one [grid] entry before it becomes an axis.
struct Entry {
  std::string key;
  const toml::value* value = nullptr;
};

class SuiteReader {
 public:
  explicit SuiteReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(std::size_t line, const std::string& what) const {
    const std::string where = line ? file_ + ":" + std::to_string(line) : file_;
    throw ConfigError(config::one_line(where + ": " + what + "."));
  }
  [[noreturn]] void fail(const toml::value& at, const std::string& what) const { fail(line_of(at), what); }
  [[nodiscard]] static std::size_t line_of(const toml::value& v) { return v.location().line(); }
  [[nodiscard]] const std::string& file() const { return file_; }

  /// The dotted key of `prefix` + `key`, each part trimmed ("initial . angle" and "initial.angle" alike).
  [[nodiscard]] std::string normal_key(const std::string& prefix, const std::string& key,
                                       const toml::value& at) const {
    const std::string full = prefix.empty() ? key : prefix + "." + key;
    const auto parts = config::split_key(full);
    if (parts.empty()) fail(at, "\"" + full + "\" is not a config key (an empty part between dots)");
    return join(parts, ".");
  }

  /// The leaves of a table: `leaf` says whether a value is one (else, a table, it is walked into).
  template <class IsLeaf>
  void flatten(const toml::value& table, const std::string& prefix, IsLeaf leaf,
               std::vector<Entry>& out) const {
    std::vector<std::pair<std::string, const toml::value*>> items;
    for (const auto& [k, v] : table.as_table()) items.emplace_back(k, &v);
    // File order (toml11's tables are unordered): the axes' order makes the run order and names.
    std::sort(items.begin(), items.end(), [](const auto& a, const auto& b) {
      const auto la = a.second->location(), lb = b.second->location();
      return std::pair(la.line(), la.column()) < std::pair(lb.line(), lb.column());
    });
    for (const auto& [k, v] : items) {
      const std::string key = normal_key(prefix, k, *v);
      if (v->is_table() && !leaf(*v))
        flatten(*v, key, leaf, out);
      else
        out.push_back({key, v});
    }
  }

 private:
  std::string file_;
};

/// A TOML value as the text an override takes: numbers exact but short ("0.2", not 0.2000000000000000111).
std::string value_text(const toml::value& v) {
  if (v.is_floating() && std::isfinite(v.as_floating())) return format_double(v.as_floating());
  return toml::format(v);
}

/// A value as a short label for a folder name: letters, digits, '.', '+', '-'; anything else one '_'.
std::string label_text(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == ' ' || c == '"') continue;
    const bool keep = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-';
    if (keep)
      out += c;
    else if (out.empty() || out.back() != '_')
      out += '_';
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  while (!out.empty() && (out.front() == '_' || out.front() == '.')) out.erase(out.begin());
  return out.empty() ? "x" : out;
}

std::string label_of(const toml::value& v) {
  return label_text(v.is_string() ? v.as_string().str : value_text(v));
}

/// The files a glob matches, sorted (glob(3) sorts); relative patterns from the working directory.
std::vector<std::string> glob_files(const std::string& pattern) {
  glob_t g{};
  std::vector<std::string> out;
  if (::glob(pattern.c_str(), 0, nullptr, &g) == 0)
    for (std::size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
  globfree(&g);
  return out;
}

bool is_glob(const toml::value& v) {
  return v.is_table() && v.as_table().size() == 1 && v.as_table().count("glob");
}

Axis read_axis(const SuiteReader& r, const Entry& e) {
  Axis axis{e.key, SuiteReader::line_of(*e.value), {}, {}};
  const toml::value& v = *e.value;
  if (is_glob(v)) {
    const toml::value& pattern = v.as_table().at("glob");
    if (!pattern.is_string()) r.fail(pattern, "axis " + e.key + ": glob must be a string pattern");
    const std::string text = pattern.as_string().str;
    for (const std::string& path : glob_files(text)) {
      axis.values.push_back(config::toml_string(path));
      axis.labels.push_back(label_text(fs::path(path).stem().string()));
    }
    if (axis.values.empty())
      r.fail(v, "axis " + e.key + ": the glob \"" + text + "\" matches no file (relative to " +
                    fs::current_path().string() + ")");
    return axis;
  }
  if (!v.is_array())
    r.fail(v, "axis " + e.key + " must be a list of values, e.g. [1, 2], or { glob = \"dir/*.h5\" }");
  for (const toml::value& item : v.as_array()) {
    axis.values.push_back(value_text(item));
    axis.labels.push_back(label_of(item));
  }
  if (axis.values.empty()) r.fail(v, "axis " + e.key + " is empty (give it at least one value)");
  return axis;
}

/// For each key, the shortest tail of its dotted parts that no other key ends with: "speed", or
/// "impactor.speed" where "target.speed" is an axis too.
std::vector<std::string> short_names(const std::vector<std::string>& keys) {
  std::vector<std::string> out;
  for (const std::string& key : keys) {
    const auto parts = config::split_key(key);
    std::string name;
    for (std::size_t n = 1; n <= parts.size(); ++n) {
      name = join(std::vector<std::string>(parts.end() - static_cast<std::ptrdiff_t>(n), parts.end()), ".");
      const bool unique = std::none_of(keys.begin(), keys.end(), [&](const std::string& other) {
        return other != key && (other == name || other.ends_with("." + name));
      });
      if (unique) break;
    }
    out.push_back(name);
  }
  return out;
}

std::string text_of(const SuiteReader& r, const toml::value& v, const char* key) {
  if (!v.is_string()) r.fail(v, std::string("[suite] ") + key + " must be a string");
  return v.as_string().str;
}

std::int64_t count_of(const SuiteReader& r, const toml::value& v, const char* key) {
  if (!v.is_integer() || v.as_integer() < 1)
    r.fail(v, std::string("[suite] ") + key + " must be a whole number >= 1, got " + toml::format(v));
  return v.as_integer();
}

void read_suite_table(const SuiteReader& r, const toml::value& table, Suite& s) {
  if (!table.is_table()) r.fail(table, "suite must be a table ([suite] base = \"config.toml\")");
  const auto& t = table.as_table();
  for (const auto& [key, v] : t) {
    if (key == "base")
      s.base = text_of(r, v, "base");
    else if (key == "dir")
      s.dir = text_of(r, v, "dir");
    else if (key == "name")
      s.name = text_of(r, v, "name");
    else if (key == "ranks")
      s.ranks = count_of(r, v, "ranks");
    else if (key == "jobs")
      s.jobs = count_of(r, v, "jobs");
    else if (key == "sbatch") {
      if (!v.is_array()) r.fail(v, "[suite] sbatch must be a list of strings, e.g. [\"--time=1-00:00:00\"]");
      for (const auto& item : v.as_array()) s.sbatch.push_back(text_of(r, item, "sbatch"));
    } else {
      const auto guess =
          closest_match(key, std::vector<std::string>{"base", "dir", "name", "ranks", "jobs", "sbatch"});
      r.fail(v, "[suite] has no key \"" + key + "\"" + (guess ? " (did you mean " + *guess + "?)" : "") +
                    "; its keys are base, dir, name, ranks, jobs, sbatch");
    }
  }
  if (s.base.empty()) r.fail(SuiteReader::line_of(table), "[suite] base (the base config) is required");
}

/// The [[list]] rows as one compound axis: every row names the same keys.
void read_list(const SuiteReader& r, const toml::value& list, std::vector<std::string>& keys,
               std::vector<std::vector<std::string>>& rows, std::vector<std::vector<std::string>>& labels,
               std::map<std::string, std::size_t>& lines) {
  if (!list.is_array()) r.fail(list, "list must be an array of tables ([[list]] rows)");
  if (list.as_array().empty()) r.fail(list, "[[list]] has no rows");
  for (const toml::value& row : list.as_array()) {
    if (!row.is_table()) r.fail(row, "each [[list]] row must be a table of config keys");
    std::vector<Entry> entries;
    r.flatten(
        row, "", [](const toml::value&) { return false; }, entries);
    if (entries.empty()) r.fail(row, "a [[list]] row sets no key");
    std::map<std::string, const toml::value*> by_key;
    for (const Entry& e : entries) {
      if (by_key.count(e.key)) r.fail(*e.value, "the [[list]] row sets " + e.key + " twice");
      by_key[e.key] = e.value;
    }
    if (keys.empty())
      for (const Entry& e : entries) {
        keys.push_back(e.key);
        lines[e.key] = SuiteReader::line_of(*e.value);
      }
    std::vector<std::string> values, names;
    for (const std::string& key : keys) {
      const auto it = by_key.find(key);
      if (it == by_key.end())
        r.fail(row, "this [[list]] row does not set " + key + " (every row names the same keys)");
      values.push_back(value_text(*it->second));
      names.push_back(label_of(*it->second));
      by_key.erase(it);
    }
    if (!by_key.empty())
      r.fail(*by_key.begin()->second, "this [[list]] row sets " + by_key.begin()->first +
                                          ", which the first row does not (every row names the same keys)");
    rows.push_back(values);
    labels.push_back(names);
  }
}

}  // namespace

Suite load_suite(const std::string& file) {
  const SuiteReader r(file);
  if (!fs::is_regular_file(file)) throw IoError(file + ": the suite file does not exist.");
  const toml::value root = config::parse_toml_text(config::read_text_file(file), file);
  Suite s;
  s.file = file;
  s.workdir = fs::current_path().string();
  for (const auto& [key, v] : root.as_table())
    if (key != "suite" && key != "grid" && key != "list")
      r.fail(v,
             "\"" + key + "\" is not a part of a suite file (its tables are [suite], [grid] and [[list]])");
  if (!root.contains("suite")) r.fail(0, "the [suite] table (with base = \"the base config\") is missing");
  read_suite_table(r, root.at("suite"), s);
  const std::size_t suite_line = SuiteReader::line_of(root.at("suite"));
  if (s.name.empty()) s.name = fs::path(file).stem().string();
  if (s.dir.empty()) s.dir = "out/suites/" + fs::path(file).stem().string();
  const fs::path base = fs::path(file).parent_path() / s.base;
  if (!fs::is_regular_file(base))
    r.fail(suite_line, "the base config \"" + s.base + "\" (" + base.string() + ") does not exist");
  s.base = base.lexically_normal().string();
  const std::string base_text = config::read_text_file(s.base);

  // The axes: the grid's, then the list's keys; one key once, whatever its spelling.
  std::vector<Axis> grid;
  if (root.contains("grid")) {
    const toml::value& g = root.at("grid");
    if (!g.is_table()) r.fail(g, "grid must be a table of axes ([grid] \"run.seed\" = [1, 2])");
    std::vector<Entry> entries;
    r.flatten(g, "", is_glob, entries);
    for (const Entry& e : entries) grid.push_back(read_axis(r, e));
  }
  std::vector<std::string> list_keys;
  std::vector<std::vector<std::string>> rows, row_labels;
  std::map<std::string, std::size_t> list_lines;
  if (root.contains("list")) read_list(r, root.at("list"), list_keys, rows, row_labels, list_lines);
  std::map<std::string, std::size_t> first_line;
  const auto claim = [&](const std::string& key, std::size_t line) {
    if (key == "output.dir")
      r.fail(line, "axis output.dir: the suite sets each run's output.dir to its folder under [suite] dir");
    const auto [it, fresh] = first_line.emplace(key, line);
    if (!fresh)
      r.fail(line, "axis " + key + " is set twice (also at line " + std::to_string(it->second) +
                       "): give each config key one axis");
    s.axes.push_back(key);
  };
  for (const Axis& a : grid) claim(a.key, a.line);
  for (const std::string& key : list_keys) claim(key, list_lines[key]);
  if (s.axes.empty()) r.fail(suite_line, "the suite has no axes: give it a [grid] or [[list]] rows");

  // The runs: the grid's product (first axis slowest), crossed with the list's rows.
  const std::vector<std::string> short_keys = short_names(s.axes);
  std::vector<std::size_t> index(grid.size(), 0);
  std::set<std::string> names;
  for (bool more = true; more;) {
    for (std::size_t row = 0; row < std::max<std::size_t>(rows.size(), 1); ++row) {
      SuiteRun run;
      std::vector<std::string> labels;
      std::vector<std::size_t> lines;
      for (std::size_t a = 0; a < grid.size(); ++a) {
        run.values.push_back(grid[a].values[index[a]]);
        labels.push_back(grid[a].labels[index[a]]);
        lines.push_back(grid[a].line);
      }
      if (!rows.empty())
        for (std::size_t k = 0; k < list_keys.size(); ++k) {
          run.values.push_back(rows[row][k]);
          labels.push_back(row_labels[row][k]);
          lines.push_back(list_lines[list_keys[k]]);
        }
      for (std::size_t a = 0; a < s.axes.size(); ++a) {
        run.name += (a ? "_" : "") + label_text(short_keys[a]) + "-" + labels[a];
        const std::string assignment = s.axes[a] + "=" + run.values[a];
        run.overrides.push_back({assignment, file + ":" + std::to_string(lines[a]) + ": axis " + assignment});
      }
      const std::string stem = run.name;
      for (int k = 2; !names.insert(run.name).second; ++k) run.name = stem + "-" + std::to_string(k);
      run.folder = (fs::path(s.dir) / run.name).string();
      run.overrides.push_back(
          {"output.dir=" + config::toml_string(run.folder), file + ": the folder of run " + run.name});
      s.runs.push_back(std::move(run));
    }
    // The next index of the grid's product (odometer, last axis fastest).
    more = false;
    for (std::size_t a = grid.size(); a-- > 0;) {
      if (++index[a] < grid[a].values.size()) {
        more = true;
        break;
      }
      index[a] = 0;
    }
  }

  // Every run's config must be one that gravel run accepts.
  for (SuiteRun& run : s.runs) {
    try {
      run.config = config::parse(base_text, s.base, run.overrides);
      run.config_text = config::with_overrides(base_text, s.base, run.overrides);
    } catch (const Error& e) {
      const std::string what = e.what();
      if (what.rfind(file, 0) == 0) throw ConfigError(what);  // names an axis of the suite file already
      throw ConfigError(config::one_line(file + ": run " + run.name + ": " + what));
    }
  }
  return s;
}

void write_suite_folders(const Suite& suite) {
  io::create_directories(suite.dir);
  std::string csv = "name,folder";
  const auto field = [](const std::string& text) {
    if (text.find_first_of(",\"\n") == std::string::npos) return text;
    std::string quoted = "\"";
    for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
  };
  // A string value as its text (0 m/s), any other as TOML (0.2, [0, 0, 1]).
  const auto plain = [](const std::string& text) {
    if (text.empty() || text.front() != '"') return text;
    return config::parse_toml_text("v = " + text, "runs.csv").as_table().at("v").as_string().str;
  };
  for (const std::string& axis : suite.axes) csv += "," + field(axis);
  csv += "\n";
  const auto text_of_run = [&](const SuiteRun& run) {
    return "# gravel suite " + suite.file + ": run " + run.name + ", from " + suite.workdir +
           " (relative paths are from there): gravel run " + run.folder + "/config.toml\n" + run.config_text;
  };
  // All checks before the first file is written.
  for (const SuiteRun& run : suite.runs) {
    const fs::path config = fs::path(run.folder) / "config.toml";
    if (fs::exists(config) && has_output(run.folder) &&
        config::read_text_file(config.string()) != text_of_run(run))
      throw ConfigError(config::one_line(
          suite.file + ": run " + run.name + " has output in " + run.folder +
          " made with another config.toml than the suite gives it now (was the suite or its base edited?): "
          "remove that folder, or set [suite] dir to another folder"));
  }
  for (const SuiteRun& run : suite.runs) {
    const std::string text = text_of_run(run);
    const fs::path config = fs::path(run.folder) / "config.toml";
    io::create_directories(run.folder);
    io::write_text_atomically(config.string(), text);
    io::write_text_atomically((fs::path(run.folder) / "resolved.toml").string(), config::to_toml(run.config));
    csv += field(run.name) + "," + field(run.folder);
    for (const std::string& v : run.values) csv += "," + field(plain(v));
    csv += "\n";
  }
  io::write_text_atomically((fs::path(suite.dir) / "runs.csv").string(), csv);
}

}  // namespace gravel::app
