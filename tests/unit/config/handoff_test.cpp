// config: [handoff] — units, defaults, the n_core / n_out choice, and errors that name file:line and key.
#include <gtest/gtest.h>

#include <string>

#include "config_test_util.hpp"

namespace gravel::config {
namespace {

using testing_util::lines;

std::string handoff_error(const std::string& text) {
  try {
    (void)parse_handoff(text, "h.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError for:\n" << text;
  return "";
}

const std::string kMinimal = lines({"[handoff]", "input = \"sph.h5\"", "[handoff.aggregate]", "n_out = 5e4"});

TEST(HandoffConfig, DefaultsAndUnits) {
  const Handoff h =
      parse_handoff(kMinimal + lines({"[handoff.units]", "length = \"1 km\"", "mass = 1e3", "time = \"1 h\"",
                                      "[handoff.spray]", "density = \"2.7 g/cm^3\"", "thin = \"never\""}),
                    "h.toml");
  EXPECT_EQ(h.input, "sph.h5");
  EXPECT_EQ(h.format, "auto");
  ASSERT_TRUE(h.n_out);
  EXPECT_EQ(*h.n_out, 50000);
  EXPECT_FALSE(h.n_core);
  EXPECT_DOUBLE_EQ(h.length_unit, 1000.0);
  EXPECT_DOUBLE_EQ(h.mass_unit, 1000.0);
  EXPECT_DOUBLE_EQ(h.time_unit, 3600.0);
  ASSERT_TRUE(h.spray_density);
  EXPECT_DOUBLE_EQ(*h.spray_density, 2700.0);
  EXPECT_EQ(h.spray_thin, "never");
  EXPECT_EQ(h.min_fragment_sph, 10);
  EXPECT_EQ(h.aggregate_kind, "hcp");
  EXPECT_EQ(h.interpolation, "nearest");
  EXPECT_DOUBLE_EQ(h.linking_factor, 1.5);
  EXPECT_FALSE(h.columns);
}

TEST(HandoffConfig, ColumnsAndStageChoices) {
  const Handoff h = parse_handoff(lines({"[handoff]",
                                         "input = \"sph.txt\"",
                                         "format = \"text\"",
                                         "[handoff.columns]",
                                         "x = 1",
                                         "y = 2",
                                         "z = 3",
                                         "material = 12",
                                         "[handoff.split]",
                                         "scale = \"smoothing_length\"",
                                         "linking_factor = 1.0",
                                         "[handoff.aggregate]",
                                         "kind = \"random\"",
                                         "n_core = 1000",
                                         "packing_fraction = 0.55",
                                         "density_rule = \"grain_density\"",
                                         "grain_density = 3000",
                                         "[handoff.remap]",
                                         "interpolation = \"linear\"",
                                         "spins = \"curl\"",
                                         "neighbours = 24"}),
                                  "h.toml");
  ASSERT_TRUE(h.columns);
  EXPECT_EQ(h.columns->x, 1);
  EXPECT_EQ(h.columns->vx, 3);  // default
  ASSERT_TRUE(h.columns->material);
  EXPECT_EQ(*h.columns->material, 12);
  EXPECT_FALSE(h.columns->damage);
  EXPECT_EQ(h.split_scale, "smoothing_length");
  EXPECT_EQ(h.aggregate_kind, "random");
  EXPECT_EQ(*h.n_core, 1000);
  EXPECT_DOUBLE_EQ(h.grain_density, 3000.0);
  EXPECT_EQ(h.spins, "curl");
  EXPECT_EQ(h.neighbours, 24);
}

TEST(HandoffConfig, ErrorsNameTheLineAndKey) {
  EXPECT_EQ(handoff_error(kMinimal + lines({"[handoff.remap]", "interpolaton = \"linear\""}))
                .rfind("h.toml:6: ", 0),
            0u);
  EXPECT_NE(handoff_error(kMinimal + lines({"[handoff.remap]", "interpolaton = \"linear\""}))
                .find("did you mean handoff.remap.interpolation"),
            std::string::npos);
  EXPECT_NE(handoff_error(lines({"[handoff]", "input = \"a\""})).find("handoff.aggregate.n_out is required"),
            std::string::npos);
  EXPECT_NE(handoff_error(kMinimal + "n_core = 10\n").find("handoff.aggregate.n_out contradicts"),
            std::string::npos);
  EXPECT_NE(handoff_error(kMinimal + "packing_fraction = 0.6\n").find("is given but"), std::string::npos);
  EXPECT_NE(handoff_error(lines({"[handof]", "input = \"a\""})).find("handof"), std::string::npos);
  EXPECT_NE(
      handoff_error(kMinimal + lines({"[handoff.units]", "length = \"2 s\""})).find("handoff.units.length"),
      std::string::npos);
  EXPECT_NE(handoff_error(lines({"[run]", "dt = 1"})).find("handoff.input is required"), std::string::npos);
  EXPECT_NE(handoff_error(kMinimal + lines({"[handoff.split]", "min_fragment_sph = 3"}))
                .find("handoff.split.min_fragment_sph must be >= 4"),
            std::string::npos);
  EXPECT_NE(
      handoff_error(kMinimal + lines({"[handoff.spray]", "thin = \"sometimes\""})).find("handoff.spray.thin"),
      std::string::npos);
}

TEST(HandoffConfig, RunConfigWithAHandoffSectionValidatesIt) {
  const Config c = parse(testing_util::kBase + kMinimal, "test.toml");
  ASSERT_TRUE(c.handoff);
  EXPECT_EQ(*c.handoff->n_out, 50000);
  EXPECT_FALSE(parse(testing_util::kBase, "test.toml").handoff);
}

}  // namespace
}  // namespace gravel::config
