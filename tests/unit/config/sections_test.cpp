// Tests of each section's validation. Every error must be one line "test.toml:<line of the key>: <dotted key>
// ...".
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <variant>

#include "config_test_util.hpp"

namespace gravel::config {
namespace {

using namespace testing_util;

// ---- [run]
// --------------------------------------------------------------------------------------------------

/// [run] with the given lines after its header (the first on line 2), then a valid [initial].
std::string run_with(std::initializer_list<std::string_view> keys) {
  return "[run]\n" + lines(keys) + kPlummer;
}

TEST(ConfigRun, UnknownKeySuggestsTheClosest) {
  const std::string e = config_error(run_with({"dt = \"10 s\"", "t_end = \"1 h\"", "dtt = 5"}));
  EXPECT_TRUE(located(e, "test.toml:4:", "run.dtt"));
  EXPECT_TRUE(contains(e, "is not a known key")) << e;
  EXPECT_TRUE(contains(e, "did you mean run.dt?")) << e;
}

TEST(ConfigRun, MisspeltRequiredKeyIsReportedAsATypo) {
  // dt is missing because it is spelt dtt: the message must point at dtt, not just say dt is required.
  const std::string e = config_error(run_with({"dtt = \"10 s\"", "t_end = \"1 h\""}));
  EXPECT_TRUE(located(e, "test.toml:2:", "run.dtt"));
  EXPECT_TRUE(contains(e, "did you mean run.dt?")) << e;
}

TEST(ConfigRun, DtIsRequired) {
  const std::string e = config_error(run_with({"t_end = \"1 h\""}));
  EXPECT_TRUE(located(e, "test.toml:1:", "run.dt"));  // the line of [run]
  EXPECT_TRUE(contains(e, "is required")) << e;
  EXPECT_TRUE(contains(e, "time")) << e;
}

TEST(ConfigRun, DtOfWrongType) {
  const std::string e = config_error(run_with({"t_end = \"1 h\"", "dt = true"}));
  EXPECT_TRUE(located(e, "test.toml:3:", "run.dt"));
  EXPECT_TRUE(contains(e, "must be a time")) << e;
  EXPECT_TRUE(contains(e, "got a boolean")) << e;
  const std::string f = config_error(run_with({"t_end = \"1 h\"", "dt = [1, 2]"}));
  EXPECT_TRUE(located(f, "test.toml:3:", "run.dt"));
  EXPECT_TRUE(contains(f, "got an array")) << f;
}

TEST(ConfigRun, DtMustBePositive) {
  for (const char* dt : {"dt = 0", "dt = -1", "dt = \"-5 s\"", "dt = 0.0"}) {
    const std::string e = config_error(run_with({"t_end = \"1 h\"", dt}));
    EXPECT_TRUE(located(e, "test.toml:3:", "run.dt")) << dt;
    EXPECT_TRUE(contains(e, "must be > 0")) << e;
  }
  EXPECT_TRUE(contains(config_error(run_with({"t_end = \"1 h\"", "dt = \"-5 s\""})), "-5.0 s"));
}

TEST(ConfigRun, DtMustBeFinite) {
  const std::string e = config_error(run_with({"t_end = \"1 h\"", "dt = inf"}));
  EXPECT_TRUE(located(e, "test.toml:3:", "run.dt"));
  EXPECT_TRUE(contains(e, "finite")) << e;
  EXPECT_TRUE(located(config_error(run_with({"t_end = \"1 h\"", "dt = nan"})), "test.toml:3:", "run.dt"));
}

TEST(ConfigRun, DtWithALengthUnit) {
  const std::string e = config_error(run_with({"t_end = \"1 h\"", "dt = \"5 km\""}));
  EXPECT_TRUE(located(e, "test.toml:3:", "run.dt"));
  EXPECT_TRUE(contains(e, "length")) << e;
  EXPECT_TRUE(contains(e, "expected a time")) << e;
}

TEST(ConfigRun, DtWithAMisspeltUnit) {
  const std::string e = config_error(run_with({"t_end = \"1 h\"", "dt = \"5 sec\""}));
  EXPECT_TRUE(located(e, "test.toml:3:", "run.dt"));
  EXPECT_TRUE(contains(e, "\"sec\"")) << e;
  EXPECT_TRUE(contains(e, "did you mean \"s\"")) << e;
}

TEST(ConfigRun, NegativeEndTime) {
  const std::string e = config_error(run_with({"dt = 1", "t_end = \"-1 h\""}));
  EXPECT_TRUE(located(e, "test.toml:3:", "run.t_end"));
  EXPECT_TRUE(contains(e, ">= 0")) << e;
  EXPECT_TRUE(contains(e, "-3600.0 s")) << e;
}

TEST(ConfigRun, ZeroEndTimeIsAllowed) {
  EXPECT_EQ(*parse_text(run_with({"dt = 1", "t_end = 0"})).run.t_end, 0.0);
}

TEST(ConfigRun, EndTimeAndStepCountContradict) {
  const std::string e = config_error(run_with({"dt = 1", "t_end = 10", "n_steps = 10"}));
  EXPECT_TRUE(located(e, "test.toml:4:", "run.n_steps"));
  EXPECT_TRUE(contains(e, "run.t_end")) << e;
  EXPECT_TRUE(contains(e, "not both")) << e;
}

TEST(ConfigRun, NeitherEndTimeNorStepCount) {
  const std::string e = config_error(run_with({"dt = 1"}));
  EXPECT_TRUE(located(e, "test.toml:1:", "run.t_end"));
  EXPECT_TRUE(contains(e, "run.n_steps")) << e;
}

TEST(ConfigRun, StepCountInsteadOfEndTime) {
  const Config c = parse_text(run_with({"dt = 1", "n_steps = 100"}));
  EXPECT_FALSE(c.run.t_end.has_value());
  EXPECT_EQ(c.run.n_steps, 100);
  // 1e3 is a natural way to write a count.
  EXPECT_EQ(parse_text(run_with({"dt = 1", "n_steps = 1e3"})).run.n_steps, 1000);
}

TEST(ConfigRun, StepCountMustBeAWholeNonNegativeNumber) {
  const std::string e = config_error(run_with({"dt = 1", "n_steps = 2.5"}));
  EXPECT_TRUE(located(e, "test.toml:3:", "run.n_steps"));
  EXPECT_TRUE(contains(e, "integer")) << e;
  const std::string f = config_error(run_with({"dt = 1", "n_steps = -1"}));
  EXPECT_TRUE(located(f, "test.toml:3:", "run.n_steps"));
  EXPECT_TRUE(contains(f, ">= 0")) << f;
  const std::string h = config_error(run_with({"dt = 1", "n_steps = 1e20"}));
  EXPECT_TRUE(located(h, "test.toml:3:", "run.n_steps"));
  EXPECT_TRUE(contains(h, "too large")) << h;
  const std::string g = config_error(run_with({"dt = 1", "n_steps = \"100\""}));
  EXPECT_TRUE(located(g, "test.toml:3:", "run.n_steps"));
  EXPECT_TRUE(contains(g, "got a string")) << g;
}

TEST(ConfigRun, FarTooManySteps) {
  // 1 yr / 1 us = 3.16e13 steps.
  const std::string e = config_error(run_with({"t_end = \"1 yr\"", "dt = \"1 us\""}));
  EXPECT_TRUE(located(e, "test.toml:3:", "run.dt"));
  EXPECT_TRUE(contains(e, "1e13")) << e;
}

TEST(ConfigRun, Seed) {
  EXPECT_EQ(parse_text(run_with({"dt = 1", "t_end = 1", "seed = 42"})).run.seed, 42u);
  const std::string e = config_error(run_with({"dt = 1", "t_end = 1", "seed = -1"}));
  EXPECT_TRUE(located(e, "test.toml:4:", "run.seed"));
  EXPECT_TRUE(contains(e, ">= 0")) << e;
}

TEST(ConfigRun, NumbersTooLargeForTomlAreRefused) {
  // toml11 3.7 would saturate these to INT64_MAX / DBL_MAX; they must be refused, not silently changed.
  const std::string e = config_error(run_with({"dt = 1", "t_end = 1", "seed = 99999999999999999999"}));
  EXPECT_TRUE(located(e, "test.toml:4:", "run.seed"));
  EXPECT_TRUE(contains(e, "out of range, got 99999999999999999999")) << e;
  EXPECT_TRUE(located(config_error(run_with({"dt = 1", "n_steps = -9_223_372_036_854_775_809"})),
                      "test.toml:3:", "run.n_steps"));
  EXPECT_TRUE(located(config_error(run_with({"dt = 1", "t_end = 1e999"})), "test.toml:3:", "run.t_end"));
  EXPECT_TRUE(located(config_error(run_with({"dt = 1", "t_end = 1", "seed = 0x1_0000_0000_0000_0000"})),
                      "test.toml:4:", "run.seed"));
  const std::string f = config_error(kBase, {"run.seed=99999999999999999999"});
  EXPECT_TRUE(located(f, "--set run.seed=99999999999999999999:", "run.seed"));
  // The limits themselves are fine.
  EXPECT_EQ(parse_text(run_with({"dt = 1", "t_end = 1", "seed = 9223372036854775807"})).run.seed,
            9223372036854775807u);
  EXPECT_EQ(parse_text(run_with({"dt = 1", "t_end = 1", "seed = 0x7fff_ffff_ffff_ffff"})).run.seed,
            9223372036854775807u);
  EXPECT_EQ(*parse_text(run_with({"dt = 1e300", "t_end = 1.7976931348623157e308"})).run.t_end,
            1.7976931348623157e308);
}

TEST(ConfigRun, Name) {
  EXPECT_EQ(parse_text(run_with({"name = \"impact_5kms\"", "dt = 1", "t_end = 1"})).run.name, "impact_5kms");
  const std::string e = config_error(run_with({"name = \"a/b\"", "dt = 1", "t_end = 1"}));
  EXPECT_TRUE(located(e, "test.toml:2:", "run.name"));
  EXPECT_TRUE(contains(e, "'/'")) << e;
  EXPECT_TRUE(
      located(config_error(run_with({"name = \"\"", "dt = 1", "t_end = 1"})), "test.toml:2:", "run.name"));
  // It becomes a directory name: no line breaks or other control characters.
  const std::string c = config_error(run_with({"name = \"a\\nb\"", "dt = 1", "t_end = 1"}));
  EXPECT_TRUE(located(c, "test.toml:2:", "run.name"));
  EXPECT_TRUE(contains(c, "control characters")) << c;
  const std::string f = config_error(run_with({"name = 5", "dt = 1", "t_end = 1"}));
  EXPECT_TRUE(located(f, "test.toml:2:", "run.name"));
  EXPECT_TRUE(contains(f, "must be a string")) << f;
}

// ---- [initial]
// ----------------------------------------------------------------------------------------------

/// kRun, then [initial] on line 4 with the given lines from line 5.
std::string initial_with(std::initializer_list<std::string_view> keys) {
  return kRun + "[initial]\n" + lines(keys);
}

TEST(ConfigInitial, KindIsRequiredAndTheMessageListsTheKinds) {
  const std::string e = config_error(initial_with({"n = 10", "total_mass = 1", "radius = 1"}));
  EXPECT_TRUE(located(e, "test.toml:4:", "initial.kind"));
  EXPECT_TRUE(contains(e, "is required")) << e;
  for (const char* kind : {"uniform_sphere", "plummer", "kepler", "snapshot", "ss"})
    EXPECT_TRUE(contains(e, std::string("\"") + kind + "\"")) << e;
}

TEST(ConfigInitial, UnknownKindSuggestsTheClosest) {
  const std::string e = config_error(initial_with({"kind = \"plumer\"", "n = 10"}));
  EXPECT_TRUE(located(e, "test.toml:5:", "initial.kind"));
  EXPECT_TRUE(contains(e, "got \"plumer\"")) << e;
  EXPECT_TRUE(contains(e, "did you mean \"plummer\"?")) << e;
}

TEST(ConfigInitial, KindOfWrongType) {
  const std::string e = config_error(initial_with({"kind = 3"}));
  EXPECT_TRUE(located(e, "test.toml:5:", "initial.kind"));
  EXPECT_TRUE(contains(e, "got an integer")) << e;
}

TEST(ConfigInitial, UniformSphere) {
  const Config c = parse_text(initial_with(
      {"kind = \"uniform_sphere\"", "n = 1000", "total_mass = \"1e12 kg\"", "radius = \"1 km\""}));
  ASSERT_TRUE(std::holds_alternative<UniformSphere>(c.initial));
  const auto& s = std::get<UniformSphere>(c.initial);
  EXPECT_EQ(s.n, 1000);
  EXPECT_EQ(s.total_mass, 1e12);
  EXPECT_EQ(s.radius, 1000.0);
  // Default particle radius: the n particles fill 1 % of the sphere's volume.
  EXPECT_NEAR(1000.0 * std::pow(s.particle_radius, 3), 0.01 * std::pow(1000.0, 3), 1e-6);
  EXPECT_FALSE(s.spin_period.has_value());
}

TEST(ConfigInitial, UniformSphereWithSpinAndExplicitParticleRadius) {
  const Config c =
      parse_text(initial_with({"kind = \"uniform_sphere\"", "n = 8", "total_mass = 1", "radius = \"1 km\"",
                               "particle_radius = \"20 m\"", "spin_period = \"6 h\""}));
  const auto& s = std::get<UniformSphere>(c.initial);
  EXPECT_EQ(s.particle_radius, 20.0);
  EXPECT_EQ(s.spin_period, 21600.0);
  const std::string e = config_error(initial_with(
      {"kind = \"uniform_sphere\"", "n = 8", "total_mass = 1", "radius = 1", "spin_period = 0"}));
  EXPECT_TRUE(located(e, "test.toml:9:", "initial.spin_period"));
}

TEST(ConfigInitial, KeyOfAnotherKindIsRefusedNamingItsKind) {
  const std::string e = config_error(initial_with(
      {"kind = \"uniform_sphere\"", "n = 8", "total_mass = 1", "radius = 1", "scale_radius = 1"}));
  EXPECT_TRUE(located(e, "test.toml:9:", "initial.scale_radius"));
  EXPECT_TRUE(contains(e, "\"plummer\"")) << e;
  EXPECT_TRUE(contains(e, "\"uniform_sphere\"")) << e;
  const std::string f = config_error(kRun + kPlummer + "eccentricity = 0.5\n");
  EXPECT_TRUE(located(f, "test.toml:9:", "initial.eccentricity"));
  EXPECT_TRUE(contains(f, "\"kepler\"")) << f;
  const std::string g = config_error(kRun + kPlummer + "file = \"ic.h5\"\n");
  EXPECT_TRUE(located(g, "test.toml:9:", "initial.file"));
  EXPECT_TRUE(contains(g, "\"snapshot\"")) << g;
}

TEST(ConfigInitial, ParticleCountMustBePositive) {
  for (const char* n : {"n = 0", "n = -5"}) {
    const std::string e =
        config_error(initial_with({"kind = \"plummer\"", n, "total_mass = 1", "scale_radius = 1"}));
    EXPECT_TRUE(located(e, "test.toml:6:", "initial.n")) << n;
    EXPECT_TRUE(contains(e, ">= 1")) << e;
  }
  const std::string e = config_error(
      initial_with({"kind = \"plummer\"", "n = \"many\"", "total_mass = 1", "scale_radius = 1"}));
  EXPECT_TRUE(located(e, "test.toml:6:", "initial.n"));
  EXPECT_TRUE(contains(e, "must be an integer")) << e;
}

TEST(ConfigInitial, MassMustBeAPositiveMass) {
  const std::string e = config_error(
      initial_with({"kind = \"plummer\"", "n = 10", "total_mass = \"-1 kg\"", "scale_radius = 1"}));
  EXPECT_TRUE(located(e, "test.toml:7:", "initial.total_mass"));
  EXPECT_TRUE(contains(e, "must be > 0")) << e;
  const std::string f = config_error(
      initial_with({"kind = \"plummer\"", "n = 10", "total_mass = \"1 km\"", "scale_radius = 1"}));
  EXPECT_TRUE(located(f, "test.toml:7:", "initial.total_mass"));
  EXPECT_TRUE(contains(f, "expected a mass")) << f;
}

TEST(ConfigInitial, MissingRequiredQuantityGivesAnExample) {
  const std::string e = config_error(initial_with({"kind = \"plummer\"", "n = 10", "total_mass = 1"}));
  EXPECT_TRUE(located(e, "test.toml:4:", "initial.scale_radius"));
  EXPECT_TRUE(contains(e, "is required (a length, e.g. \"50 km\")")) << e;
}

TEST(ConfigInitial, PlummerCutoff) {
  EXPECT_EQ(std::get<Plummer>(parse_text(kRun + kPlummer + "cutoff = 5\n").initial).cutoff, 5.0);
  const std::string e = config_error(kRun + kPlummer + "cutoff = 1\n");
  EXPECT_TRUE(located(e, "test.toml:9:", "initial.cutoff"));
  EXPECT_TRUE(contains(e, "must be > 1")) << e;
}

std::string kepler_with(std::initializer_list<std::string_view> extra) {
  // [initial] on line 4; the extra keys from line 9.
  return initial_with({"kind = \"kepler\"", "primary_mass = \"1e20 kg\"", "secondary_mass = \"1e18 kg\"",
                       "semi_major_axis = \"100 km\""}) +
         lines(extra);
}

TEST(ConfigInitial, Kepler) {
  const Config c =
      parse_text(kepler_with({"eccentricity = 0.5", "start = \"apocentre\"", "particle_radius = \"1 km\""}));
  ASSERT_TRUE(std::holds_alternative<Kepler>(c.initial));
  const auto& k = std::get<Kepler>(c.initial);
  EXPECT_EQ(k.primary_mass, 1e20);
  EXPECT_EQ(k.secondary_mass, 1e18);
  EXPECT_EQ(k.semi_major_axis, 1e5);
  EXPECT_EQ(k.eccentricity, 0.5);
  EXPECT_TRUE(k.start_at_apocentre);
  EXPECT_EQ(k.particle_radius, 1000.0);

  const Config defaults = parse_text(kepler_with({}));
  const auto& d = std::get<Kepler>(defaults.initial);
  EXPECT_EQ(d.eccentricity, 0.0);
  EXPECT_FALSE(d.start_at_apocentre);
  EXPECT_EQ(d.particle_radius, 0.0);  // point masses
}

TEST(ConfigInitial, KeplerEccentricityMustBeBound) {
  for (const char* e :
       {"eccentricity = 1", "eccentricity = 1.0", "eccentricity = 1.5", "eccentricity = -0.1"}) {
    const std::string m = config_error(kepler_with({e}));
    EXPECT_TRUE(located(m, "test.toml:9:", "initial.eccentricity")) << e;
    EXPECT_TRUE(contains(m, "[0, 1)")) << m;
  }
  EXPECT_EQ(std::get<Kepler>(parse_text(kepler_with({"eccentricity = 0.99"})).initial).eccentricity, 0.99);
  const std::string m = config_error(kepler_with({"eccentricity = \"0.5\""}));
  EXPECT_TRUE(located(m, "test.toml:9:", "initial.eccentricity"));
  EXPECT_TRUE(contains(m, "must be a number")) << m;
}

TEST(ConfigInitial, KeplerBodiesMustNotTouch) {
  // a (1 - e) = 100 km * 0.1 = 10 km = 2 R.
  const std::string m = config_error(kepler_with({"eccentricity = 0.9", "particle_radius = \"5 km\""}));
  EXPECT_TRUE(located(m, "test.toml:10:", "initial.particle_radius"));
  EXPECT_TRUE(contains(m, "touch")) << m;
  EXPECT_EQ(std::get<Kepler>(
                parse_text(kepler_with({"eccentricity = 0.9", "particle_radius = \"4.9 km\""})).initial)
                .particle_radius,
            4900.0);
}

TEST(ConfigInitial, KeplerNegativeParticleRadius) {
  const std::string m = config_error(kepler_with({"particle_radius = -1"}));
  EXPECT_TRUE(located(m, "test.toml:9:", "initial.particle_radius"));
  EXPECT_TRUE(contains(m, "got -1.0 m")) << m;
}

TEST(ConfigInitial, KeplerStartChoice) {
  const std::string m = config_error(kepler_with({"start = \"apocenter\""}));
  EXPECT_TRUE(located(m, "test.toml:9:", "initial.start"));
  EXPECT_TRUE(contains(m, "did you mean \"apocentre\"?")) << m;
}

TEST(ConfigInitial, FileKinds) {
  const Config s = parse_text(initial_with({"kind = \"snapshot\"", "file = \"out/run/snap_000100.h5\""}));
  ASSERT_TRUE(std::holds_alternative<SnapshotFile>(s.initial));
  EXPECT_EQ(std::get<SnapshotFile>(s.initial).path, "out/run/snap_000100.h5");
  const Config t = parse_text(initial_with({"kind = \"ss\"", "file = \"rubble.ss\""}));
  ASSERT_TRUE(std::holds_alternative<SsFile>(t.initial));
  EXPECT_EQ(std::get<SsFile>(t.initial).path, "rubble.ss");
  const std::string e = config_error(initial_with({"kind = \"snapshot\""}));
  EXPECT_TRUE(located(e, "test.toml:4:", "initial.file"));
  EXPECT_TRUE(contains(e, "is required")) << e;
}

// ---- [gravity]: on line 9, after kBase
// -------------------------------------------------------------------------

std::string gravity_with(std::initializer_list<std::string_view> keys) {
  return kBase + "[gravity]\n" + lines(keys);
}

TEST(ConfigGravity, DefaultIsTreeWithSplineSoftening) {
  const Config c = parse_text(gravity_with({}));
  ASSERT_TRUE(std::holds_alternative<GravityTree>(c.gravity));
  const auto& g = std::get<GravityTree>(c.gravity);
  EXPECT_EQ(g.G, 6.674e-11);
  EXPECT_EQ(g.softening.kernel, Softening::Kernel::spline);
  EXPECT_EQ(g.theta, 0.7);
  EXPECT_EQ(g.order, 4);
  EXPECT_EQ(g.bucket_size, 16);
}

TEST(ConfigGravity, TreeParameters) {
  const auto& g = std::get<GravityTree>(
      parse_text(gravity_with({"theta = 0.5", "order = 2", "bucket_size = 8"})).gravity);
  EXPECT_EQ(g.theta, 0.5);
  EXPECT_EQ(g.order, 2);
  EXPECT_EQ(g.bucket_size, 8);
  EXPECT_TRUE(located(config_error(gravity_with({"theta = 0"})), "test.toml:10:", "gravity.theta"));
  EXPECT_TRUE(located(config_error(gravity_with({"theta = 1.5"})), "test.toml:10:", "gravity.theta"));
  EXPECT_TRUE(located(config_error(gravity_with({"order = 5"})), "test.toml:10:", "gravity.order"));
  EXPECT_TRUE(
      located(config_error(gravity_with({"bucket_size = 0"})), "test.toml:10:", "gravity.bucket_size"));
  // Tree keys make no sense for the exact solver.
  const std::string e = config_error(gravity_with({"solver = \"direct\"", "theta = 0.5"}));
  EXPECT_TRUE(located(e, "test.toml:11:", "gravity.theta")) << e;
}

TEST(ConfigGravity, None) {
  EXPECT_TRUE(std::holds_alternative<GravityNone>(parse_text(gravity_with({"solver = \"none\""})).gravity));
}

TEST(ConfigGravity, NoneWithSofteningGiven) {
  const std::string e = config_error(gravity_with({"solver = \"none\"", "softening = \"spline\""}));
  EXPECT_TRUE(located(e, "test.toml:11:", "gravity.softening"));
  EXPECT_TRUE(contains(e, "\"none\"")) << e;
  const std::string f = config_error(gravity_with({"G = 1", "solver = \"none\""}));
  EXPECT_TRUE(located(f, "test.toml:10:", "gravity.G"));
  const std::string g = config_error(gravity_with({"solver = \"none\"", "plummer_length = 1"}));
  EXPECT_TRUE(located(g, "test.toml:11:", "gravity.plummer_length"));
}

TEST(ConfigGravity, PlummerSoftening) {
  const Config c = parse_text(
      gravity_with({"solver = \"direct\"", "softening = \"plummer\"", "plummer_length = \"10 m\""}));
  const auto& g = std::get<GravityDirect>(c.gravity);
  EXPECT_EQ(g.softening.kernel, Softening::Kernel::plummer);
  EXPECT_EQ(g.softening.plummer_length, 10.0);
  const std::string e = config_error(gravity_with({"solver = \"direct\"", "softening = \"plummer\""}));
  EXPECT_TRUE(located(e, "test.toml:9:", "gravity.plummer_length"));
  EXPECT_TRUE(contains(e, "is required")) << e;
  const std::string f =
      config_error(gravity_with({"solver = \"direct\"", "softening = \"plummer\"", "plummer_length = 0"}));
  EXPECT_TRUE(located(f, "test.toml:12:", "gravity.plummer_length"));
  EXPECT_TRUE(contains(f, "must be > 0")) << f;
  // The tree is exactly Newtonian beyond overlap: Plummer softening is refused there, saying so.
  const std::string tree_error =
      config_error(gravity_with({"softening = \"plummer\"", "plummer_length = 1"}));
  EXPECT_TRUE(located(tree_error, "test.toml:10:", "gravity.softening")) << tree_error;
  EXPECT_TRUE(contains(tree_error, "only available with gravity.solver = \"direct\"")) << tree_error;
}

TEST(ConfigGravity, PlummerLengthWithSplineSoftening) {
  const std::string e = config_error(gravity_with({"softening = \"spline\"", "plummer_length = \"10 m\""}));
  EXPECT_TRUE(located(e, "test.toml:11:", "gravity.plummer_length"));
  EXPECT_TRUE(contains(e, "\"spline\"")) << e;
  // spline is also the default
  const std::string f = config_error(gravity_with({"plummer_length = \"10 m\""}));
  EXPECT_TRUE(located(f, "test.toml:10:", "gravity.plummer_length"));
}

TEST(ConfigGravity, UnknownSolverListsTheChoices) {
  const std::string e = config_error(gravity_with({"solver = \"fmm\""}));
  EXPECT_TRUE(located(e, "test.toml:10:", "gravity.solver"));
  EXPECT_TRUE(contains(e, "\"tree\", \"direct\", \"none\"")) << e;
  const std::string f = config_error(gravity_with({"solver = \"dirct\""}));
  EXPECT_TRUE(contains(f, "did you mean \"direct\"?")) << f;
}

TEST(ConfigGravity, GravitationalConstant) {
  const Config c = parse_text(gravity_with({"G = \"6.674e-8 cm^3 g^-1 s^-2\""}));
  EXPECT_DOUBLE_EQ(std::get<GravityTree>(c.gravity).G, 6.674e-11);
  EXPECT_EQ(std::get<GravityTree>(parse_text(gravity_with({"G = 1"})).gravity).G, 1.0);
  const std::string e = config_error(gravity_with({"G = \"1 m\""}));
  EXPECT_TRUE(located(e, "test.toml:10:", "gravity.G"));
  const std::string f = config_error(gravity_with({"G = 0"}));
  EXPECT_TRUE(located(f, "test.toml:10:", "gravity.G"));
  EXPECT_TRUE(contains(f, "must be > 0, got 0.0")) << f;
}

TEST(ConfigGravity, UnknownKeys) {
  const std::string e = config_error(gravity_with({"solvr = \"none\""}));
  EXPECT_TRUE(located(e, "test.toml:10:", "gravity.solvr"));
  EXPECT_TRUE(contains(e, "did you mean gravity.solver?")) << e;
  const std::string f = config_error(gravity_with({"thetta = 0.5"}));
  EXPECT_TRUE(located(f, "test.toml:10:", "gravity.thetta"));
  EXPECT_TRUE(contains(f, "did you mean gravity.theta?")) << f;
}

// ---- [output], [checkpoint], [diagnostics]: on line 9
// ------------------------------------------------------

std::string section_with(std::string_view section, std::initializer_list<std::string_view> keys) {
  return kBase + "[" + std::string(section) + "]\n" + lines(keys);
}

TEST(ConfigOutput, Values) {
  const Config c = parse_text(section_with("output", {"snapshot_every = 100", "snapshot_interval = \"1 h\"",
                                                      "initial_snapshot = false", "ss_copy = true"}));
  EXPECT_EQ(c.output.snapshot_every, 100);
  EXPECT_EQ(c.output.snapshot_interval, 3600.0);
  EXPECT_FALSE(c.output.initial_snapshot);
  EXPECT_TRUE(c.output.final_snapshot);
  EXPECT_TRUE(c.output.ss_copy);
  EXPECT_EQ(parse_text(section_with("output", {"dir = \"/scratch/me\""})).output.dir, "/scratch/me");
}

TEST(ConfigOutput, DirectoryDefaultsToTheRunName) {
  const Config c = parse_text(lines({"[run]", "name = \"impact\"", "dt = 1", "t_end = 1"}) + kPlummer);
  EXPECT_EQ(c.output.dir, "out/impact");
}

TEST(ConfigOutput, Errors) {
  const std::string e = config_error(section_with("output", {"snapshot_every = -1"}));
  EXPECT_TRUE(located(e, "test.toml:10:", "output.snapshot_every"));
  EXPECT_TRUE(contains(e, "got -1")) << e;
  const std::string f = config_error(section_with("output", {"dir = \"out\"", "snapshot_interval = 0"}));
  EXPECT_TRUE(located(f, "test.toml:11:", "output.snapshot_interval"));
  EXPECT_TRUE(contains(f, "must be > 0")) << f;
  const std::string g = config_error(section_with("output", {"snapshot_interval = \"1 km\""}));
  EXPECT_TRUE(located(g, "test.toml:10:", "output.snapshot_interval"));
  const std::string h = config_error(section_with("output", {"initial_snapshot = \"yes\""}));
  EXPECT_TRUE(located(h, "test.toml:10:", "output.initial_snapshot"));
  EXPECT_TRUE(contains(h, "must be true or false, got a string")) << h;
  const std::string i = config_error(section_with("output", {"dir = \"\""}));
  EXPECT_TRUE(located(i, "test.toml:10:", "output.dir"));
  const std::string j = config_error(section_with("output", {"snapshot_evry = 5"}));
  EXPECT_TRUE(located(j, "test.toml:10:", "output.snapshot_evry"));
  EXPECT_TRUE(contains(j, "did you mean output.snapshot_every?")) << j;
}

TEST(ConfigCheckpoint, Values) {
  const Config c = parse_text(section_with(
      "checkpoint", {"every = 1000", "wall_interval = \"30 min\"", "keep = 5", "at_end = false"}));
  EXPECT_EQ(c.checkpoint.every, 1000);
  EXPECT_EQ(c.checkpoint.wall_interval, 1800.0);
  EXPECT_EQ(c.checkpoint.keep, 5);
  EXPECT_FALSE(c.checkpoint.at_end);
  EXPECT_EQ(parse_text(section_with("checkpoint", {"wall_interval = 0"})).checkpoint.wall_interval, 0.0);
}

TEST(ConfigCheckpoint, KeepMustBeAtLeastOne) {
  const std::string e = config_error(section_with("checkpoint", {"every = 10", "keep = 0"}));
  EXPECT_TRUE(located(e, "test.toml:11:", "checkpoint.keep"));
  EXPECT_TRUE(contains(e, "[1, 1000]")) << e;
  EXPECT_TRUE(contains(e, "got 0")) << e;
  EXPECT_TRUE(
      located(config_error(section_with("checkpoint", {"keep = 1001"})), "test.toml:10:", "checkpoint.keep"));
}

TEST(ConfigCheckpoint, Errors) {
  EXPECT_TRUE(
      located(config_error(section_with("checkpoint", {"every = -1"})), "test.toml:10:", "checkpoint.every"));
  const std::string w = config_error(section_with("checkpoint", {"wall_interval = \"-1 h\""}));
  EXPECT_TRUE(located(w, "test.toml:10:", "checkpoint.wall_interval"));
  EXPECT_TRUE(contains(w, "got -3600.0 s")) << w;
  const std::string e = config_error(section_with("checkpoint", {"at_end = 1"}));
  EXPECT_TRUE(located(e, "test.toml:10:", "checkpoint.at_end"));
  EXPECT_TRUE(contains(e, "got an integer")) << e;
}

TEST(ConfigDiagnostics, Values) {
  const Config c = parse_text(section_with("diagnostics", {"every = 1", "progress = \"off\""}));
  EXPECT_EQ(c.diagnostics.every, 1);
  EXPECT_EQ(c.diagnostics.progress, Diagnostics::Progress::off);
  EXPECT_EQ(parse_text(section_with("diagnostics", {"progress = \"on\""})).diagnostics.progress,
            Diagnostics::Progress::on);
  EXPECT_EQ(parse_text(section_with("diagnostics", {"progress = \"auto\""})).diagnostics.progress,
            Diagnostics::Progress::automatic);
}

TEST(ConfigDiagnostics, Errors) {
  const std::string e = config_error(section_with("diagnostics", {"every = 0"}));
  EXPECT_TRUE(located(e, "test.toml:10:", "diagnostics.every"));
  EXPECT_TRUE(contains(e, ">= 1")) << e;
  const std::string f = config_error(section_with("diagnostics", {"progress = \"of\""}));
  EXPECT_TRUE(located(f, "test.toml:10:", "diagnostics.progress"));
  EXPECT_TRUE(contains(f, "did you mean \"off\"?")) << f;
  const std::string g = config_error(section_with("diagnostics", {"progress = false"}));
  EXPECT_TRUE(located(g, "test.toml:10:", "diagnostics.progress"));
  EXPECT_TRUE(contains(g, "got a boolean")) << g;
}

// ---- [domain]
// -----------------------------------------------------------------------------------------------

TEST(ConfigDomain, DefaultsAndValidation) {
  const Config c = parse_text(kBase);
  EXPECT_EQ(c.domain.rebalance_threshold, 0.1);
  EXPECT_EQ(c.domain.rebalance_every, 0);
  const Config d = parse_text(kBase + "[domain]\nrebalance_threshold = 0.25\nrebalance_every = 50\n");
  EXPECT_EQ(d.domain.rebalance_threshold, 0.25);
  EXPECT_EQ(d.domain.rebalance_every, 50);
  EXPECT_TRUE(located(config_error(kBase + "[domain]\nrebalance_threshold = -1\n"),
                      "test.toml:10:", "domain.rebalance_threshold"));
  EXPECT_TRUE(located(config_error(kBase + "[domain]\nrebalance_every = -3\n"),
                      "test.toml:10:", "domain.rebalance_every"));
}

TEST(ConfigDomain, ReproducibleNeedsAnOrderFreeGravity) {
  EXPECT_FALSE(parse_text(kBase).domain.reproducible);
  EXPECT_TRUE(parse_text(kBase + "[domain]\nreproducible = true\n").domain.reproducible);
  EXPECT_TRUE(parse_text(kBase + "[gravity]\nsolver = \"none\"\n[domain]\nreproducible = true\n")
                  .domain.reproducible);
  const std::string e =
      config_error(kBase + "[gravity]\nsolver = \"direct\"\n[domain]\nreproducible = true\n");
  EXPECT_TRUE(located(e, "test.toml:12:", "domain.reproducible")) << e;
  EXPECT_TRUE(contains(e, "\"direct\"")) << e;
}

// Multi-rate stepping: off by default, read with its bounds, refused with hard spheres (their collisions
// count energy at the single-rate leapfrog's velocities) and without gravity.
TEST(ConfigGravity, Substeps) {
  EXPECT_EQ(parse_text(kBase).substeps.max, 1);
  const Config c = parse_text(kBase + "[gravity]\nmax_substeps = 20\nsubstep_eta = 0.1\n");
  EXPECT_EQ(c.substeps.max, 20);
  EXPECT_DOUBLE_EQ(c.substeps.eta, 0.1);
  EXPECT_TRUE(located(config_error(kBase + "[gravity]\nmax_substeps = 0\n"),
                      "test.toml:10:", "gravity.max_substeps"));
  const std::string hard =
      config_error(kBase + "[gravity]\nmax_substeps = 5\n[contacts]\nmodel = \"hard_sphere\"\n");
  EXPECT_TRUE(located(hard, "test.toml:10:", "gravity.max_substeps")) << hard;
  EXPECT_TRUE(contains(hard, "hard_sphere")) << hard;
  const std::string none = config_error(kBase + "[gravity]\nsolver = \"none\"\nmax_substeps = 5\n");
  EXPECT_TRUE(located(none, "test.toml:11:", "gravity.max_substeps")) << none;
}

// Escapers: off unless run.escape_radius is given; more than one initial radius; refused in a uniform field
// (nothing escapes it, and the ledger assumes the retired fly free).
TEST(ConfigRun, EscapeRadius) {
  EXPECT_FALSE(parse_text(kBase).run.escape_radius);
  EXPECT_EQ(parse_text(kBase, {"run.escape_radius=3"}).run.escape_radius, 3.0);
  const std::string small = config_error(kBase, {"run.escape_radius=0.5"});
  EXPECT_TRUE(contains(small, "run.escape_radius")) << small;
  const std::string field =
      config_error(kBase + "[gravity]\nuniform = [0, 0, -9.81]\n", {"run.escape_radius=3"});
  EXPECT_TRUE(contains(field, "run.escape_radius")) << field;
  EXPECT_TRUE(contains(field, "gravity.uniform")) << field;
}

}  // namespace
}  // namespace gravel::config
