#include "gravel/config/load.hpp"

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string_view>
#include <vector>

#include "gravel/config/toml_text.hpp"
#include "gravel/core/error.hpp"
#include "readers.hpp"

namespace gravel::config {
namespace {

/// One sentence from toml11's multi-line syntax error: "file:line: <what>".
ConfigError syntax_error(const toml::exception& e, const std::string& file) {
  const std::string what = e.what();
  std::string first = what.substr(0, what.find('\n'));
  if (first.rfind("[error] ", 0) == 0) first = first.substr(8);
  // toml11 names its parser function ("toml::parse_key_value_pair: ..."): noise for a user.
  static const std::regex function_prefix(R"(^[A-Za-z_:]+: )");
  first = std::regex_replace(first, function_prefix, "");
  while (!first.empty() && (first.back() == '.' || first.back() == ' ')) first.pop_back();
  // The lines are in the excerpts (" 12 | text"); toml11's own location points at the end of the parse. With
  // several excerpts ("already exists here" ... "defined twice") the last one is where the mistake is.
  std::vector<std::string> lines;
  static const std::regex excerpt(R"(\n\s*(\d+) \|)");
  for (auto it = std::sregex_iterator(what.begin(), what.end(), excerpt); it != std::sregex_iterator(); ++it)
    lines.push_back((*it)[1].str());
  std::string location = file;
  if (!lines.empty()) {
    location += ":" + lines.back();
    if (lines.front() != lines.back()) first += " (see also line " + lines.front() + ")";
  }
  return ConfigError(one_line(location + ": TOML syntax error: " + first + "."));
}

/// The top-level tables a config may have: those of the key tables' paths without a dot.
void allow_sections(Section& top) {
  for (const Table& t : keys::all)
    if (t.path.find('.') == std::string_view::npos) top.allow(t.path);
}

toml::value parse_toml(const std::string& text, const std::string& name) {
  return parse_toml_text(text, name);
}

std::string trimmed(std::string_view text) {
  const auto begin = text.find_first_not_of(" \t");
  if (begin == std::string_view::npos) return {};
  const auto end = text.find_last_not_of(" \t");
  return std::string(text.substr(begin, end - begin + 1));
}

/// Applies "a.b.c=value" to the document. The value is TOML if it parses ("0.5", "true", "[1,2]", "\"x\""),
/// otherwise the raw text as a string (so --set run.dt="5 s" works without nested quotes). Everything it
/// adds carries the location `o.origin`, so errors about it name the override.
void apply_override(toml::value& root, const Override& o) {
  const std::string& assignment = o.assignment;
  const std::string& origin = o.origin;
  const auto fail = [&](const std::string& why) { throw ConfigError(one_line(origin + ": " + why + ".")); };
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || trimmed(assignment.substr(0, eq)).empty())
    fail("expected section.key=value");
  const std::string path = trimmed(assignment.substr(0, eq));
  const std::string raw = trimmed(assignment.substr(eq + 1));
  toml::value parsed;
  try {
    parsed = parse_toml("v = " + raw, origin).as_table().at("v");
  } catch (const ConfigError&) {
    parsed = parse_toml("v = " + toml_string(raw), origin).as_table().at("v");
  }
  const std::vector<std::string> keys = split_key(path);
  if (keys.empty()) fail("empty key in \"" + path + "\"");
  toml::value* node = &root;
  std::string dotted;
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    dotted += (i ? "." : "") + keys[i];
    auto& table = node->as_table();
    auto it = table.find(keys[i]);
    if (it == table.end()) it = table.emplace(keys[i], parse_toml("t = {}", origin).as_table().at("t")).first;
    if (!it->second.is_table()) fail(dotted + " is not a table, so it has no key " + keys[i + 1]);
    node = &it->second;
  }
  node->as_table()[keys.back()] = parsed;
}

void apply_overrides(toml::value& root, const std::vector<Override>& overrides) {
  for (const auto& o : overrides) apply_override(root, o);
}

}  // namespace

toml::value parse_toml_text(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  try {
    return toml::parse(in, name);
  } catch (const toml::exception& e) {
    throw syntax_error(e, name);
  }
}

std::vector<std::string> split_key(const std::string& path) {
  std::vector<std::string> keys;
  std::stringstream ss(path);
  for (std::string k; std::getline(ss, k, '.');) {
    k = trimmed(k);
    if (k.empty()) return {};
    keys.push_back(k);
  }
  if (path.empty() || path.back() == '.') return {};
  return keys;
}

std::vector<Override> command_line_overrides(const std::vector<std::string>& assignments) {
  std::vector<Override> out;
  for (const auto& a : assignments) out.push_back({a, "--set " + a});
  return out;
}

std::string with_overrides(const std::string& text, const std::string& file_name,
                           const std::vector<Override>& overrides) {
  toml::value root = parse_toml(text, file_name);
  apply_overrides(root, overrides);
  return write_toml(root, file_name);
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the file (does it exist and is it readable?).");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Config load_file(const std::string& path, const std::vector<std::string>& overrides) {
  return parse(read_text_file(path), path, overrides);
}

Config parse(const std::string& text, const std::string& file_name,
             const std::vector<std::string>& overrides) {
  return parse(text, file_name, command_line_overrides(overrides));
}

Config parse(const std::string& text, const std::string& file_name, const std::vector<Override>& overrides) {
  toml::value root = parse_toml(text, file_name);
  apply_overrides(root, overrides);

  Config c;
  c.file = file_name;
  c.text = text;
  for (const auto& o : overrides) c.overrides.push_back(o.assignment);
  Section top(&root, "", file_name, &c.resolved);
  // A misspelt section first: [initail] must be reported as a typo, not as "initial.kind is required".
  allow_sections(top);
  top.reject_unknown_keys();

  // Each section's unknown keys right after it is read, so errors come roughly in file order.
  Section run = top.sub(keys::run);
  if (!run.present()) run.fail("dt", "is required: the config needs a [run] section with dt and t_end");
  read_run(run, c.run);
  run.reject_unknown_keys();
  Section initial = top.sub(keys::initial);
  read_initial(initial, c.initial);
  initial.reject_unknown_keys();
  Section gravity = top.sub(keys::gravity);
  read_gravity(gravity, c.gravity);
  c.uniform_gravity = gravity.vector3(keys::gravity["uniform"]);
  if (!std::holds_alternative<GravityNone>(c.gravity)) {
    c.substeps.max = gravity.integer(keys::gravity["max_substeps"]);
    c.substeps.eta = gravity.number(keys::gravity["substep_eta"]);
  }
  gravity.reject_unknown_keys();
  Section contacts = top.sub(keys::contacts);
  read_contacts(contacts, c.run, c.contacts);
  contacts.reject_unknown_keys();
  if (c.substeps.max > 1 && std::holds_alternative<HardSphere>(c.contacts))
    gravity.fail(
        "max_substeps",
        "> 1 is not available with contacts.model = \"hard_sphere\" (its collisions inside the drift "
        "count energy at the single-rate leapfrog's velocities); use 1, or contacts.model = \"ssdem\"");
  if (c.run.escape_radius && c.uniform_gravity != std::array<double, 3>{0.0, 0.0, 0.0})
    run.fail("escape_radius",
             "cannot be used with gravity.uniform (in a uniform field nothing escapes, and the ledger of "
             "retired particles assumes they fly free)");
  Section output = top.sub(keys::output);
  read_output(output, c.run, c.output);
  output.reject_unknown_keys();
  Section checkpoint = top.sub(keys::checkpoint);
  read_checkpoint(checkpoint, c.checkpoint);
  checkpoint.reject_unknown_keys();
  Section diagnostics = top.sub(keys::diagnostics);
  read_diagnostics(diagnostics, c.diagnostics);
  diagnostics.reject_unknown_keys();
  Section domain = top.sub(keys::domain);
  read_domain(domain, c.domain);
  domain.reject_unknown_keys();
  if (c.domain.reproducible && std::holds_alternative<GravityDirect>(c.gravity))
    domain.fail("reproducible",
                "= true works with gravity.solver = \"tree\" or \"none\", not \"direct\" "
                "(its ring of ranks sums in an order that depends on the rank count)");
  Section analysis = top.sub(keys::analysis);
  read_analysis(analysis, c.analysis);
  analysis.reject_unknown_keys();
  if (c.run.stop_when_steady && c.analysis.every == 0)
    run.fail("stop_when", "= \"largest_remnant_steady\" needs [analysis] every > 0 (the samples it watches)");
  Section handoff = top.sub(keys::handoff);
  if (handoff.present()) {
    c.handoff.emplace();
    read_handoff(handoff, *c.handoff);
    handoff.reject_unknown_keys();
  }
  if (std::holds_alternative<FromHandoff>(c.initial) && !c.handoff)
    initial.fail("kind",
                 "= \"handoff\" needs a [handoff] section naming the SPH end state (see docs/handoff.md)");
  return c;
}

Handoff parse_handoff(const std::string& text, const std::string& file_name,
                      const std::vector<std::string>& overrides, std::vector<ResolvedKey>* resolved) {
  toml::value root = parse_toml(text, file_name);
  apply_overrides(root, command_line_overrides(overrides));
  Section top(&root, "", file_name, resolved);
  allow_sections(top);
  top.reject_unknown_keys();
  Section section = top.sub(keys::handoff);
  if (!section.present())
    section.fail("input", "is required: the config needs a [handoff] section naming the SPH file");
  Handoff h;
  read_handoff(section, h);
  section.reject_unknown_keys();
  return h;
}

std::string to_toml(const Config& config) {
  std::ostringstream out;
  out << "# Resolved configuration of " << one_line(config.file)
      << " (SI units; \"default\" marks keys not in the file)\n";
  for (const auto& o : config.overrides) out << "# --set " << one_line(o) << "\n";
  std::vector<std::string> order;
  std::map<std::string, std::vector<const ResolvedKey*>> by_section;
  for (const auto& k : config.resolved) {
    if (!by_section.count(k.section)) order.push_back(k.section);
    by_section[k.section].push_back(&k);
  }
  for (const auto& section : order) {
    out << "\n[" << section << "]\n";
    for (const ResolvedKey* k : by_section[section]) {
      std::string line = k->key + " = " + k->value;
      std::string comment = k->unit;
      if (k->from_default) comment += comment.empty() ? "default" : ", default";
      if (!comment.empty())
        line += std::string(line.size() < 36 ? 36 - line.size() : 1, ' ') + "# " + comment;
      out << line << "\n";
    }
  }
  return out.str();
}

}  // namespace gravel::config
