// config: a toml::value written back as a TOML document — the keys in the order of the file they came from,
// floats in their shortest exact form, tables as [headers] and arrays inline.
#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "gravel/config/toml_text.hpp"
#include "gravel/core/strings.hpp"

namespace gravel::config {
namespace {

using Item = std::pair<const std::string*, const toml::value*>;

bool is_table_array(const toml::value& v) {
  return v.is_array() && !v.as_array().empty() &&
         std::all_of(v.as_array().begin(), v.as_array().end(),
                     [](const toml::value& x) { return x.is_table(); });
}

/// A table's entries in the order of their source: the file's first, in its order, then the values that
/// came from elsewhere (overrides), in theirs.
std::vector<Item> in_file_order(const toml::value& table, const std::string& file) {
  std::vector<Item> items;
  for (const auto& [k, v] : table.as_table()) items.emplace_back(&k, &v);
  const auto rank = [&](const Item& i) {
    const auto loc = i.second->location();
    return std::tuple(loc.file_name() != file, loc.file_name(), loc.line(), loc.column(), *i.first);
  };
  std::sort(items.begin(), items.end(), [&](const Item& a, const Item& b) { return rank(a) < rank(b); });
  return items;
}

std::string inline_value(const toml::value& v) {
  if (v.is_floating() && std::isfinite(v.as_floating())) return format_double(v.as_floating());
  if (v.is_array()) {
    std::vector<std::string> items;
    for (const toml::value& x : v.as_array()) items.push_back(inline_value(x));
    return "[" + join(items, ", ") + "]";
  }
  if (v.is_table()) {
    std::vector<std::string> items;
    for (const auto& [k, x] : v.as_table()) items.push_back(toml::format_key(k) + " = " + inline_value(x));
    return "{" + join(items, ", ") + "}";
  }
  return toml::format(v);
}

void write_table(const toml::value& table, const std::string& path, const std::string& file,
                 std::string& out) {
  const auto items = in_file_order(table, file);
  for (const auto& [k, v] : items)
    if (!v->is_table() && !is_table_array(*v)) out += toml::format_key(*k) + " = " + inline_value(*v) + "\n";
  for (const auto& [k, v] : items) {
    const std::string sub = (path.empty() ? "" : path + ".") + toml::format_key(*k);
    if (v->is_table()) {
      out += "\n[" + sub + "]\n";
      write_table(*v, sub, file, out);
    } else if (is_table_array(*v)) {
      for (const toml::value& element : v->as_array()) {
        out += "\n[[" + sub + "]]\n";
        write_table(element, sub, file, out);
      }
    }
  }
}

}  // namespace

std::string write_toml(const toml::value& root, const std::string& file) {
  std::string out;
  write_table(root, "", file, out);
  return out;
}

}  // namespace gravel::config
