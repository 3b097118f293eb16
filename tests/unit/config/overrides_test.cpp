// Tests of `--set section.key=value` overrides, applied on top of the file before validation.
#include <gtest/gtest.h>

#include <string>
#include <variant>
#include <vector>

#include "config_test_util.hpp"

namespace gravel::config {
namespace {

using namespace testing_util;

TEST(ConfigOverride, Number) {
  const Config c = parse_text(kBase, {"run.dt=2"});
  EXPECT_EQ(c.run.dt, 2.0);
  EXPECT_EQ(parse_text(kBase, {"run.dt=0.25"}).run.dt, 0.25);
  EXPECT_EQ(parse_text(kBase, {"initial.n=1e4"}).initial.index(), 1u);
  EXPECT_EQ(std::get<Plummer>(parse_text(kBase, {"initial.n=1e4"}).initial).n, 10000);
}

TEST(ConfigOverride, UnitStringWithoutQuotes) {
  EXPECT_EQ(parse_text(kBase, {"run.dt=5 s"}).run.dt, 5.0);
  EXPECT_EQ(*parse_text(kBase, {"run.t_end=2 h"}).run.t_end, 7200.0);
  EXPECT_EQ(std::get<Plummer>(parse_text(kBase, {"initial.scale_radius=50 km"}).initial).scale_radius,
            50000.0);
  // with quotes works too
  EXPECT_EQ(parse_text(kBase, {"run.dt=\"5 s\""}).run.dt, 5.0);
}

TEST(ConfigOverride, Strings) {
  EXPECT_EQ(parse_text(kBase, {"run.name=impact"}).run.name, "impact");
  EXPECT_EQ(parse_text(kBase, {"run.name=\"two words\""}).run.name, "two words");
  EXPECT_EQ(parse_text(kBase, {"run.name=two words"}).run.name, "two words");
  EXPECT_EQ(parse_text(kBase, {"run.name=say \"hi\""}).run.name, "say \"hi\"");
}

TEST(ConfigOverride, Booleans) {
  EXPECT_TRUE(parse_text(kBase, {"output.ss_copy=true"}).output.ss_copy);
  EXPECT_FALSE(parse_text(kBase, {"output.final_snapshot=false"}).output.final_snapshot);
}

TEST(ConfigOverride, NewKeyInAnExistingSection) {
  const Config c = parse_text(kBase, {"run.seed=7"});
  EXPECT_EQ(c.run.seed, 7u);
  EXPECT_EQ(c.run.dt, 10.0);  // the rest of [run] is kept
  EXPECT_EQ(*c.run.t_end, 3600.0);
}

TEST(ConfigOverride, KeyInAMissingSection) {
  EXPECT_EQ(parse_text(kBase, {"checkpoint.keep=5"}).checkpoint.keep, 5);
  EXPECT_TRUE(std::holds_alternative<GravityNone>(parse_text(kBase, {"gravity.solver=none"}).gravity));
}

TEST(ConfigOverride, WholeSectionFromOverrides) {
  const Config c = parse_text(kRun, {"initial.kind=uniform_sphere", "initial.n=100",
                                     "initial.total_mass=1e9 kg", "initial.radius=2 km"});
  ASSERT_TRUE(std::holds_alternative<UniformSphere>(c.initial));
  EXPECT_EQ(std::get<UniformSphere>(c.initial).radius, 2000.0);
}

TEST(ConfigOverride, LaterWins) {
  const Config c = parse_text(kBase, {"run.dt=2", "run.dt=3"});
  EXPECT_EQ(c.run.dt, 3.0);
  EXPECT_EQ(c.overrides, (std::vector<std::string>{"run.dt=2", "run.dt=3"}));
  EXPECT_EQ(c.text, kBase);  // the file's text, unchanged
}

TEST(ConfigOverride, SpacesAroundTheKeyAndValue) {
  const Config c = parse_text(kBase, {"run.dt = 5 s", " run.seed= 3"});
  EXPECT_EQ(c.run.dt, 5.0);
  EXPECT_EQ(c.run.seed, 3u);
}

TEST(ConfigOverride, UnknownKeyNamesTheOverride) {
  const std::string e = config_error(kBase, {"run.dtt=5"});
  EXPECT_TRUE(located(e, "--set run.dtt=5:", "run.dtt"));
  EXPECT_TRUE(contains(e, "did you mean run.dt?")) << e;
}

TEST(ConfigOverride, UnknownSectionNamesTheOverride) {
  const std::string e = config_error(kBase, {"gravty.solver=none"});
  EXPECT_TRUE(located(e, "--set gravty.solver=none:", "gravty"));
  EXPECT_TRUE(contains(e, "did you mean gravity?")) << e;
}

TEST(ConfigOverride, InvalidValueNamesTheOverride) {
  const std::string e = config_error(kBase, {"run.dt=true"});
  EXPECT_TRUE(located(e, "--set run.dt=true:", "run.dt"));
  EXPECT_TRUE(contains(e, "got a boolean")) << e;
  const std::string f = config_error(kBase, {"run.dt=5 kmm"});
  EXPECT_TRUE(located(f, "--set run.dt=5 kmm:", "run.dt"));
  EXPECT_TRUE(contains(f, "did you mean \"km\"")) << f;
  const std::string g = config_error(kBase, {"run.dt="});
  EXPECT_TRUE(located(g, "--set run.dt=:", "run.dt"));
  EXPECT_TRUE(contains(g, "empty")) << g;
}

TEST(ConfigOverride, ContradictionWithTheFile) {
  const std::string e = config_error(kBase, {"run.n_steps=10"});
  EXPECT_TRUE(located(e, "--set run.n_steps=10:", "run.n_steps"));
  EXPECT_TRUE(contains(e, "run.t_end")) << e;
}

TEST(ConfigOverride, MissingKeyInASectionMadeByOverrides) {
  const std::string e = config_error(kRun, {"initial.kind=plummer"});
  EXPECT_TRUE(located(e, "--set initial.kind=plummer:", "initial.n"));
  EXPECT_TRUE(contains(e, "is required")) << e;
}

TEST(ConfigOverride, Malformed) {
  const std::string e = config_error(kBase, {"foo"});
  EXPECT_TRUE(located(e, "--set foo:", "section.key=value"));
  EXPECT_TRUE(located(config_error(kBase, {"=5"}), "--set =5:", "section.key=value"));
  EXPECT_TRUE(located(config_error(kBase, {"run..dt=5"}), "--set run..dt=5:", "empty key"));
  EXPECT_TRUE(located(config_error(kBase, {".dt=5"}), "--set .dt=5:", "empty key"));
  const std::string f = config_error(kBase, {"run.dt.x=5"});
  EXPECT_TRUE(located(f, "--set run.dt.x=5:", "run.dt"));
  EXPECT_TRUE(contains(f, "not a table")) << f;
}

TEST(ConfigOverride, SectionReplacedByAScalar) {
  const std::string e = config_error(kBase, {"run=5"});
  EXPECT_TRUE(located(e, "--set run=5:", "run"));
  EXPECT_TRUE(contains(e, "must be a table")) << e;
}

TEST(ConfigOverride, UnknownTopLevelKey) {
  const std::string e = config_error(kBase, {"foo=1"});
  EXPECT_TRUE(located(e, "--set foo=1:", "foo"));
  EXPECT_TRUE(contains(e, "is not a known")) << e;
}

// gravel suite's overrides name their own origin, which the errors about their values give as the location.
TEST(ConfigOverride, NamedOriginInErrors) {
  const std::vector<Override> angle{{"initial.n=-3", "suite.toml:7: axis initial.n=-3"}};
  try {
    (void)parse(kBase, "test.toml", angle);
    FAIL() << "a negative n was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("suite.toml:7: axis initial.n=-3: initial.n ", 0), 0u) << e.what();
  }
  try {
    (void)parse(kBase, "test.toml",
                std::vector<Override>{{"initial.nn=3", "suite.toml:9: axis initial.nn=3"}});
    FAIL() << "an unknown key was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("suite.toml:9: axis initial.nn=3: initial.nn ", 0), 0u) << e.what();
  }
}

// with_overrides writes a config that reads as the base with the overrides does.
TEST(ConfigOverride, WithOverridesWritesTheSameConfig) {
  const std::vector<std::string> sets{"run.dt=2.5 s", "initial.n=123", "output.dir=\"out/x y\"",
                                      "run.seed=4"};
  const Config direct = parse_text(kBase, sets);
  const Config written =
      parse(with_overrides(kBase, "test.toml", command_line_overrides(sets)), "written.toml");
  EXPECT_EQ(written.run.dt, 2.5);
  EXPECT_EQ(written.run.seed, 4u);
  EXPECT_EQ(written.output.dir, "out/x y");
  EXPECT_EQ(std::get<Plummer>(written.initial).n, 123);
  // The resolved configurations agree but for their heading comments (the file's name, the --set lines).
  const auto body = [](const std::string& text) { return text.substr(text.find("\n[")); };
  EXPECT_EQ(body(to_toml(written)), body(to_toml(direct)));
}

}  // namespace
}  // namespace gravel::config
