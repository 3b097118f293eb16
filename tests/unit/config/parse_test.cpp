// Tests of config::parse / load_file as a whole: defaults, units, file and TOML syntax errors, sections.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <variant>

#include "config_test_util.hpp"
#include "gravel/config/load.hpp"
#include "gravel/core/error.hpp"

namespace gravel::config {
namespace {

using namespace testing_util;

TEST(ConfigParse, MinimalConfigResolvesWithAllDefaults) {
  const Config c = parse_text(kBase);
  EXPECT_EQ(c.file, "test.toml");
  EXPECT_EQ(c.text, kBase);
  EXPECT_TRUE(c.overrides.empty());

  EXPECT_EQ(c.run.name, "run");
  ASSERT_TRUE(c.run.t_end.has_value());
  EXPECT_EQ(*c.run.t_end, 3600.0);  // "1 h"
  EXPECT_FALSE(c.run.n_steps.has_value());
  EXPECT_EQ(c.run.dt, 10.0);
  EXPECT_EQ(c.run.seed, 1u);

  ASSERT_TRUE(std::holds_alternative<Plummer>(c.initial));
  const auto& p = std::get<Plummer>(c.initial);
  EXPECT_EQ(p.n, 1000);
  EXPECT_EQ(p.total_mass, 1e15);
  EXPECT_EQ(p.scale_radius, 1000.0);
  EXPECT_DOUBLE_EQ(p.particle_radius, 1.0);  // default: 1e-3 scale radii
  EXPECT_EQ(p.cutoff, 10.0);

  ASSERT_TRUE(std::holds_alternative<GravityTree>(c.gravity));  // the tree is the default solver
  const auto& g = std::get<GravityTree>(c.gravity);
  EXPECT_EQ(g.G, 6.674e-11);
  EXPECT_EQ(g.softening.kernel, Softening::Kernel::spline);
  EXPECT_EQ(g.theta, 0.7);
  EXPECT_EQ(g.order, 4);
  EXPECT_EQ(g.bucket_size, 16);

  EXPECT_EQ(c.output.dir, "out/run");
  EXPECT_EQ(c.output.snapshot_every, 0);
  EXPECT_FALSE(c.output.snapshot_interval.has_value());
  EXPECT_TRUE(c.output.initial_snapshot);
  EXPECT_TRUE(c.output.final_snapshot);
  EXPECT_FALSE(c.output.ss_copy);

  EXPECT_EQ(c.checkpoint.every, 0);
  EXPECT_EQ(c.checkpoint.wall_interval, 3600.0);
  EXPECT_EQ(c.checkpoint.keep, 3);
  EXPECT_TRUE(c.checkpoint.at_end);

  EXPECT_EQ(c.diagnostics.every, 10);
  EXPECT_EQ(c.diagnostics.progress, Diagnostics::Progress::automatic);
}

TEST(ConfigParse, EveryKeyIsResolvedOnceAndDefaultsAreMarked) {
  const Config c = parse_text(kBase);
  std::multiset<std::string> keys;
  for (const auto& k : c.resolved) keys.insert(k.section + "." + k.key);
  const std::multiset<std::string> expected = {"run.name",
                                               "run.t_end",
                                               "run.dt",
                                               "run.seed",
                                               "initial.kind",
                                               "initial.n",
                                               "initial.total_mass",
                                               "initial.scale_radius",
                                               "initial.particle_radius",
                                               "initial.cutoff",
                                               "gravity.solver",
                                               "gravity.G",
                                               "gravity.theta",
                                               "gravity.order",
                                               "gravity.bucket_size",
                                               "gravity.softening",
                                               "gravity.uniform",
                                               "gravity.max_substeps",
                                               "gravity.substep_eta",
                                               "contacts.model",
                                               "output.dir",
                                               "output.snapshot_every",
                                               "output.initial_snapshot",
                                               "output.final_snapshot",
                                               "output.ss_copy",
                                               "checkpoint.every",
                                               "checkpoint.wall_interval",
                                               "checkpoint.keep",
                                               "checkpoint.at_end",
                                               "diagnostics.every",
                                               "diagnostics.progress",
                                               "domain.rebalance_threshold",
                                               "domain.rebalance_every",
                                               "domain.reproducible",
                                               "run.stop_when",
                                               "analysis.every",
                                               "analysis.gap",
                                               "analysis.join"};
  EXPECT_EQ(keys, expected);

  const std::set<std::string> in_file = {"run.dt",    "run.t_end",          "initial.kind",
                                         "initial.n", "initial.total_mass", "initial.scale_radius"};
  for (const auto& k : c.resolved) {
    const std::string dotted = k.section + "." + k.key;
    EXPECT_EQ(k.from_default, in_file.count(dotted) == 0) << dotted;
  }
}

TEST(ConfigParse, ResolvedValuesAreSiWithTheirUnit) {
  const Config c = parse_text(kBase);
  const auto find = [&](std::string_view section, std::string_view key) -> const ResolvedKey& {
    const auto it = std::find_if(c.resolved.begin(), c.resolved.end(),
                                 [&](const ResolvedKey& k) { return k.section == section && k.key == key; });
    if (it == c.resolved.end()) throw std::runtime_error("not resolved: " + std::string(key));
    return *it;
  };
  EXPECT_EQ(find("run", "t_end").value, "3600.0");
  EXPECT_EQ(find("run", "t_end").unit, "s");
  EXPECT_EQ(find("initial", "scale_radius").value, "1000.0");
  EXPECT_EQ(find("initial", "scale_radius").unit, "m");
  EXPECT_EQ(find("initial", "total_mass").unit, "kg");
  EXPECT_EQ(find("initial", "kind").value, "\"plummer\"");
  EXPECT_EQ(find("initial", "n").value, "1000");
  EXPECT_EQ(find("initial", "n").unit, "");
  EXPECT_EQ(find("gravity", "G").value, "6.674e-11");
  EXPECT_EQ(find("gravity", "G").unit, "kg^-1 m^3 s^-2");
  EXPECT_EQ(find("output", "ss_copy").value, "false");
  EXPECT_EQ(find("output", "dir").value, "\"out/run\"");
}

TEST(ConfigParse, BareNumbersAreSi) {
  const Config c = parse_text(
      lines({"[run]", "dt = 0.5", "t_end = 100"}) +
      lines({"[initial]", "kind = \"plummer\"", "n = 10", "total_mass = 2e3", "scale_radius = 7"}));
  EXPECT_EQ(c.run.dt, 0.5);
  EXPECT_EQ(*c.run.t_end, 100.0);
  const auto& p = std::get<Plummer>(c.initial);
  EXPECT_EQ(p.total_mass, 2000.0);
  EXPECT_EQ(p.scale_radius, 7.0);
}

TEST(ConfigParse, UnitStringsAreConverted) {
  const Config c = parse_text(lines({"[run]", "dt = \"1e-8 yr\"", "t_end = \"3 h\""}) +
                              lines({"[initial]", "kind = \"plummer\"", "n = 10",
                                     "total_mass = \"1 M_earth\"", "scale_radius = \"50 km\""}));
  EXPECT_DOUBLE_EQ(c.run.dt, 1e-8 * 365.25 * 86400.0);
  EXPECT_EQ(*c.run.t_end, 10800.0);
  const auto& p = std::get<Plummer>(c.initial);
  EXPECT_EQ(p.total_mass, 5.9722e24);
  EXPECT_EQ(p.scale_radius, 50000.0);
}

TEST(ConfigParse, CommentsBlankLinesAndDottedKeys) {
  const Config c =
      parse_text(lines({"# a study", "", "run.dt = 2  # top-level dotted key", "run.t_end = 20", "",
                        "[initial]", "kind = \"plummer\"", "n = 10", "total_mass = 1", "scale_radius = 1"}));
  EXPECT_EQ(c.run.dt, 2.0);
  EXPECT_EQ(*c.run.t_end, 20.0);
}

// ---- files
// ----------------------------------------------------------------------------------------------------

TEST(ConfigFile, MissingFileIsAnIoErrorNamingThePath) {
  const std::string path = "/nonexistent/gravel/study.toml";
  try {
    (void)load_file(path);
    FAIL() << "no error";
  } catch (const IoError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(path + ":", 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_TRUE(contains(m, "cannot open")) << m;
  }
  EXPECT_THROW((void)read_text_file(path), IoError);
}

TEST(ConfigFile, LoadsAFileAndNamesItInErrors) {
  const std::string path = ::testing::TempDir() + "gravel_config_test_study.toml";
  {
    std::ofstream out(path);
    out << kBase;
  }
  EXPECT_EQ(read_text_file(path), kBase);
  const Config c = load_file(path, {"run.seed=9"});
  EXPECT_EQ(c.file, path);
  EXPECT_EQ(c.text, kBase);
  EXPECT_EQ(c.run.seed, 9u);
  {
    std::ofstream out(path);
    out << lines({"[run]", "dt = true", "t_end = 1"}) << kPlummer;
  }
  try {
    (void)load_file(path);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(located(e.what(), path + ":2:", "run.dt"));
  }
  std::remove(path.c_str());
}

// ---- TOML syntax
// --------------------------------------------------------------------------------------------

TEST(ConfigSyntax, MissingEqualsSign) {
  const std::string e = config_error(lines({"[run]", "dt 10", "t_end = 1"}) + kPlummer);
  EXPECT_TRUE(located(e, "test.toml:2:", "TOML syntax error"));
  EXPECT_TRUE(contains(e, "missing key-value separator")) << e;
  EXPECT_FALSE(contains(e, "toml::")) << e;
  EXPECT_FALSE(contains(e, "..")) << e;
}

TEST(ConfigSyntax, UnterminatedString) {
  const std::string e = config_error(lines({"[run]", "dt = 1", "t_end = \"1 h"}) + kPlummer);
  EXPECT_TRUE(located(e, "test.toml:3:", "TOML syntax error"));
}

TEST(ConfigSyntax, DuplicateKeyPointsAtTheSecondDefinition) {
  const std::string e = config_error(lines({"[run]", "dt = 1", "t_end = 5", "dt = 2"}) + kPlummer);
  EXPECT_TRUE(located(e, "test.toml:4:", "dt"));
  EXPECT_TRUE(contains(e, "line 2")) << e;  // and says where the first one is
  EXPECT_FALSE(contains(e, "..")) << e;
}

TEST(ConfigSyntax, DuplicateTablePointsAtTheSecondHeader) {
  const std::string e = config_error(kRun + lines({"[run]", "seed = 3"}) + kPlummer);
  EXPECT_TRUE(located(e, "test.toml:4:", "run"));
}

TEST(ConfigSyntax, InvalidUtf8) {
  const std::string e = config_error(kBase + "x = \"\xff\xfe\"\n");
  EXPECT_TRUE(located(e, "test.toml:9:", "TOML syntax error"));
  EXPECT_TRUE(contains(e, "utf8")) << e;
  EXPECT_FALSE(contains(e, "parse_")) << e;  // no toml11 function names
}

TEST(ConfigSyntax, ErrorOnTheFirstLine) {
  const std::string e = config_error("[run\n");
  EXPECT_TRUE(located(e, "test.toml:1:", "TOML syntax error"));
}

// ---- sections
// -------------------------------------------------------------------------------------------------

TEST(ConfigSections, RunIsRequired) {
  const std::string e = config_error(kPlummer);
  EXPECT_TRUE(located(e, "test.toml", "run.dt"));
  EXPECT_TRUE(contains(e, "[run]")) << e;
}

TEST(ConfigSections, InitialIsRequired) {
  const std::string e = config_error(kRun);
  EXPECT_TRUE(located(e, "test.toml", "initial.kind"));
  EXPECT_TRUE(contains(e, "plummer")) << e;  // says what it may be
}

TEST(ConfigSections, MisspeltSectionSuggestsTheRightOne) {
  const std::string e = config_error(kBase + lines({"[gravty]", "solver = \"none\""}));
  EXPECT_TRUE(located(e, "test.toml:9:", "gravty"));
  EXPECT_TRUE(contains(e, "did you mean gravity?")) << e;
}

TEST(ConfigSections, MisspeltRequiredSectionIsReportedAsATypo) {
  // Not "initial.kind is required": the user wrote [initail].
  const std::string e = config_error(
      kRun + lines({"[initail]", "kind = \"plummer\"", "n = 10", "total_mass = 1", "scale_radius = 1"}));
  EXPECT_TRUE(located(e, "test.toml:4:", "initail"));
  EXPECT_TRUE(contains(e, "did you mean initial?")) << e;
}

TEST(ConfigSections, UnknownSectionListsTheKnownOnes) {
  const std::string e = config_error(kBase + lines({"[materials]", "k_n = 1"}));
  EXPECT_TRUE(located(e, "test.toml:9:", "materials"));
  EXPECT_TRUE(contains(e, "is not a known section")) << e;
  EXPECT_TRUE(contains(e, "gravity")) << e;
  EXPECT_TRUE(contains(e, "checkpoint")) << e;
}

TEST(ConfigSections, UnknownTopLevelKey) {
  const std::string e = config_error(lines({"verbose = true"}) + kBase);
  EXPECT_TRUE(located(e, "test.toml:1:", "verbose"));
  EXPECT_TRUE(contains(e, "is not a known key")) << e;
}

TEST(ConfigSections, SectionMustBeATable) {
  const std::string e = config_error(lines({"gravity = \"direct\""}) + kBase);
  EXPECT_TRUE(located(e, "test.toml:1:", "gravity"));
  EXPECT_TRUE(contains(e, "must be a table")) << e;
}

TEST(ConfigSections, UnknownSubTable) {
  const std::string e = config_error(kBase + lines({"[run.extra]", "x = 1"}));
  EXPECT_TRUE(located(e, "test.toml:9:", "run.extra"));
  EXPECT_TRUE(contains(e, "is not a known section")) << e;
}

TEST(ConfigSections, FirstUnknownKeyInFileOrderIsReported) {
  const std::string e =
      config_error(lines({"[run]", "dt = 1", "t_end = 1", "colour = 1", "flavour = 2"}) + kPlummer);
  EXPECT_TRUE(located(e, "test.toml:4:", "run.colour"));
}

TEST(ConfigSections, UnknownKeyInAnEarlierSectionComesFirst) {
  const std::string e = config_error(lines({"[run]", "dt = 1", "t_end = 1", "dtt = 1"}) +
                                     lines({"[initial]", "kind = \"plummer\"", "n = 0"}));
  EXPECT_TRUE(located(e, "test.toml:4:", "run.dtt"));
}

TEST(ConfigSections, MessageWithANewlineInAValueStaysOneLine) {
  const std::string e = config_error(kRun + lines({"[initial]", "kind = \"plum\\nmer\""}));
  EXPECT_TRUE(located(e, "test.toml:5:", "initial.kind"));
  const std::string f = config_error(kBase + lines({"[run.\"a\\nb\"]"}));
  EXPECT_TRUE(located(f, "test.toml:9:", "is not a known section"));
  const std::string g = config_error(kBase, {"run.name=a\nb"});
  EXPECT_TRUE(located(g, "--set run.name=a\\nb:", "run.name"));
}

}  // namespace
}  // namespace gravel::config
