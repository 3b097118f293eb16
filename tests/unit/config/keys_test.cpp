// The key tables (keys.hpp) drive the reader: every key with an allowed range is refused outside it with
// the message the table gives, and every key the reader resolves is declared in a table.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "config_test_util.hpp"
#include "gravel/config/keys.hpp"
#include "gravel/core/strings.hpp"
#include "section.hpp"

using namespace gravel;
using namespace gravel::config;
using namespace gravel::config::testing_util;

namespace {

/// A config that reaches a table's keys: `prefix` ends with the table's header; `required` holds the lines
/// of the keys it needs (all but the key under test are written).
struct Case {
  const Table* table;
  std::string prefix;
  std::map<std::string, std::string> required;
};

// An impact's bodies as inline tables (the keys under test follow the [initial] header).
const std::string kPile = "{kind = \"hcp\", n = 10, radius = 1, bulk_density = 1}";
const std::string kImpactBodies = "target = " + kPile + "\nimpactor = " + kPile + "\n";
const std::string kImpact = "[initial]\nkind = \"impact\"\nspeed = 1\nangle = 10\n";
const std::string kHandoff = "[handoff]\ninput = \"x.h5\"\n[handoff.aggregate]\nn_out = 10\n";

std::vector<Case> cases() {
  const std::string ssdem = kBase + "[contacts]\nmodel = \"ssdem\"\n[contacts.ssdem]\n";
  std::vector<Case> c = {
      {&keys::run, "[run]\n", {{"dt", "dt = 1"}, {"t_end", "t_end = 1"}}},
      {&keys::uniform_sphere,
       kRun + "[initial]\nkind = \"uniform_sphere\"\n",
       {{"n", "n = 10"}, {"total_mass", "total_mass = 1"}, {"radius", "radius = 1"}}},
      {&keys::plummer,
       kRun + "[initial]\nkind = \"plummer\"\n",
       {{"n", "n = 10"}, {"total_mass", "total_mass = 1"}, {"scale_radius", "scale_radius = 1"}}},
      {&keys::kepler,
       kRun + "[initial]\nkind = \"kepler\"\n",
       {{"primary_mass", "primary_mass = 1"},
        {"secondary_mass", "secondary_mass = 1"},
        {"semi_major_axis", "semi_major_axis = 100"}}},
      {&keys::sphere_cloud,
       kRun + "[initial]\nkind = \"sphere_cloud\"\n",
       {{"n", "n = 10"}, {"radius", "radius = 1"}, {"density", "density = 1"}}},
      {&keys::impact,
       kRun + "[initial]\nkind = \"impact\"\n" + kImpactBodies,
       {{"speed", "speed = 1"}, {"angle", "angle = 10"}}},
      {&keys::impact_target,
       kRun + kImpact + "impactor = " + kPile + "\n[initial.target]\nkind = \"random\"\n",
       {{"n", "n = 10"}, {"radius", "radius = 1"}, {"bulk_density", "bulk_density = 1"}}},
      {&keys::impact_impactor,
       kRun + kImpact + "target = " + kPile + "\n[initial.impactor]\nkind = \"random\"\n",
       {{"n", "n = 10"}, {"radius", "radius = 1"}, {"bulk_density", "bulk_density = 1"}}},
      {&keys::gravity, kBase + "[gravity]\n", {}},
      {&keys::ssdem, ssdem, {{"k_n", "k_n = 1e5"}}},
      {&keys::fixed,
       ssdem + "k_n = 1e5\n[[contacts.ssdem.fixed]]\n",
       {{"position", "position = [0, 0, 0]"}, {"radius", "radius = 1"}}},
      {&keys::output, kBase + "[output]\n", {}},
      {&keys::checkpoint, kBase + "[checkpoint]\n", {}},
      {&keys::diagnostics, kBase + "[diagnostics]\n", {}},
      {&keys::domain, kBase + "[domain]\n", {}},
      {&keys::analysis, kBase + "[analysis]\n", {}},
      {&keys::handoff, kBase + kHandoff + "[handoff]\n", {{"input", "input = \"x.h5\""}}},
      {&keys::handoff_units, kBase + kHandoff + "[handoff.units]\n", {}},
      {&keys::handoff_columns, kBase + kHandoff + "[handoff.columns]\n", {}},
      {&keys::handoff_split, kBase + kHandoff + "[handoff.split]\n", {}},
      {&keys::handoff_shape, kBase + kHandoff + "[handoff.shape]\n", {}},
      {&keys::handoff_aggregate,
       kBase + "[handoff]\ninput = \"x.h5\"\n[handoff.aggregate]\n",
       {{"n_out", "n_out = 10"}}},
      {&keys::handoff_remap, kBase + kHandoff + "[handoff.remap]\n", {}},
      {&keys::handoff_spray, kBase + kHandoff + "[handoff.spray]\n", {}},
      {&keys::hard_sphere, kBase + "[contacts]\nmodel = \"hard_sphere\"\n[contacts.hard_sphere]\n", {}},
  };
  // [handoff] twice would be a TOML error: its case puts its keys first.
  for (Case& k : c)
    if (k.table == &keys::handoff) k.prefix = kBase + "[handoff.aggregate]\nn_out = 10\n[handoff]\n";
  return c;
}

/// Lines a key needs beside its table's (the choice it belongs to).
const std::map<std::string, std::string>& extra() {
  static const std::map<std::string, std::string> lines = {
      {"gravity.plummer_length", "solver = \"direct\"\nsoftening = \"plummer\"\n"},
      {"run.steady_tolerance", "stop_when = \"largest_remnant_steady\"\nsteady_window = 10\n"},
      {"run.steady_window", "stop_when = \"largest_remnant_steady\"\n"},
      {"handoff.aggregate.packing_fraction", "kind = \"random\"\n"},
      {"handoff.aggregate.mu_s", "kind = \"settled\"\n"},
      {"handoff.aggregate.mu_r", "kind = \"settled\"\n"},
      {"handoff.aggregate.eps_n", "kind = \"settled\"\n"},
      {"handoff.aggregate.settle_max_n", "kind = \"settled\"\n"},
      {"handoff.aggregate.settle_max_steps", "kind = \"settled\"\n"},
      {"handoff.aggregate.grain_density", "density_rule = \"grain_density\"\n"},
  };
  return lines;
}

/// A value just outside the range, as TOML.
std::string outside(const KeySpec& k) {
  const Range& r = k.range;
  const double v = r.has_lo() ? (r.lo_open ? r.lo : r.lo - 1.0) : (r.hi_open ? r.hi : r.hi + 1.0);
  return k.type == Type::integer ? std::to_string(static_cast<std::int64_t>(v)) : format_double(v);
}

}  // namespace

TEST(ConfigKeys, EveryRangeIsCheckedWithTheTablesMessage) {
  std::size_t checked = 0;
  for (const Case& c : cases()) {
    const std::string path = std::string(c.table->path) + (c.table->array ? "[0]" : "");
    for (const KeySpec& k : c.table->keys) {
      if (!k.range.bounded()) continue;
      const std::string dotted = path + "." + std::string(k.name);
      std::string text = c.prefix;
      if (const auto it = extra().find(std::string(c.table->path) + "." + std::string(k.name));
          it != extra().end())
        text += it->second;
      for (const auto& [name, line] : c.required)
        if (name != k.name) text += line + "\n";
      text += std::string(k.name) + " = " + outside(k) + "\n";
      const std::string e = config_error(text);
      const std::string expected = dotted + " must be " + describe_range(k.range);
      EXPECT_TRUE(contains(e, expected)) << "expected \"" << expected << "\" for\n" << text << "got: " << e;
      EXPECT_TRUE(contains(e, ", got ")) << e;
      if (!k.hint.empty()) {
        std::string hint = "(";  // (not "(" + std::string(...): GCC 12's false -Wstringop-overflow)
        hint.append(k.hint).append(")");
        EXPECT_TRUE(contains(e, hint)) << e;
      }
      ++checked;
    }
  }
  // Every ranged key of every table has a case (a new table needs one above).
  std::size_t ranged = 0;
  for (const Table& t : keys::all)
    for (const KeySpec& k : t.keys) ranged += k.range.bounded();
  EXPECT_EQ(checked, ranged);
}

TEST(ConfigKeys, RangeErrorsReadAsBefore) {
  const std::string e = config_error(kBase + "[gravity]\ntheta = 1.5\n");
  EXPECT_TRUE(located(e, "test.toml:10:", "gravity.theta"));
  EXPECT_TRUE(contains(e, "gravity.theta must be in (0, 1] (opening angle; 0.5-0.8 is usual), got 1.5."))
      << e;
  const std::string q = config_error(kBase + "[checkpoint]\nwall_interval = \"-1 h\"\n");
  EXPECT_TRUE(contains(q, "checkpoint.wall_interval must be >= 0 (0: off), got -3600.0 s.")) << q;
  const std::string i = config_error(kBase + "[gravity]\norder = 5\n");
  EXPECT_TRUE(contains(i, "gravity.order must be in [1, 4] (monopole to hexadecapole), got 5.")) << i;
}

TEST(ConfigKeys, EveryResolvedKeyIsDeclared) {
  std::vector<std::string> files = {std::string(GRAVEL_SOURCE_DIR) + "/configs/demo.toml",
                                    std::string(GRAVEL_SOURCE_DIR) + "/configs/examples/kepler.toml",
                                    std::string(GRAVEL_TEST_DATA) + "/config/all_sections.toml"};
  for (const std::string& file : files) {
    const Config c = load_file(file);
    EXPECT_GT(c.resolved.size(), 20u) << file;
    for (const ResolvedKey& k : c.resolved) {
      std::string section = k.section;
      if (const auto bracket = section.find('['); bracket != std::string::npos) section.erase(bracket);
      bool declared = false;
      for (const Table& t : keys::all) declared |= t.path == section && t.find(k.key) != nullptr;
      EXPECT_TRUE(declared) << file << ": " << k.section << "." << k.key;
    }
  }
}

TEST(ConfigKeys, StructDefaultsAreTheTables) {
  // One written default per key: the structs read the tables (spot checks of each kind of field).
  EXPECT_EQ(GravityTree{}.theta, 0.7);
  EXPECT_EQ(GravityTree{}.order, 4);
  EXPECT_EQ(GravityTree{}.bucket_size, 16);
  EXPECT_EQ(Ssdem{}.steps_per_contact, keys::ssdem["steps_per_contact"].number);
  EXPECT_FALSE(Ssdem{}.cundall_strack);
  EXPECT_EQ(Diagnostics{}.progress, Diagnostics::Progress::automatic);
  EXPECT_EQ(Handoff{}.format, "auto");
  EXPECT_EQ(Checkpoint{}.wall_interval, 3600.0);
  // A config without the optional sections resolves to the same defaults.
  const Config c = parse_text(kBase);
  EXPECT_EQ(std::get<GravityTree>(c.gravity).theta, GravityTree{}.theta);
  EXPECT_EQ(c.checkpoint.keep, Checkpoint{}.keep);
}

TEST(ConfigKeys, ReferenceListsEverySectionAndKey) {
  const std::string md = reference_markdown();
  for (const Table& t : keys::all) {
    EXPECT_TRUE(contains(md, std::string(t.path))) << t.path;
    for (const KeySpec& k : t.keys) EXPECT_TRUE(contains(md, "| `" + std::string(k.name) + "` |")) << k.name;
  }
  EXPECT_TRUE(contains(md, "| `theta` | number |  | `0.7` | (0, 1] |")) << md;
}
