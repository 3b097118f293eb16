// Tests of core/strings: edit distance, "did you mean", the number printer the config writer relies on,
// and the one for measured values in logs.
#include "gravel/core/strings.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

namespace gravel {
namespace {

TEST(EditDistance, EmptyStrings) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
  EXPECT_EQ(edit_distance("", "abcd"), 4u);
}

TEST(EditDistance, TextbookPairs) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);  // k->s, e->i, +g
  EXPECT_EQ(edit_distance("flaw", "lawn"), 2u);       // -f, +n
  EXPECT_EQ(edit_distance("saturday", "sunday"), 3u);
  EXPECT_EQ(edit_distance("same", "same"), 0u);
}

TEST(EditDistance, OneEditTypos) {
  EXPECT_EQ(edit_distance("dtt", "dt"), 1u);          // insertion
  EXPECT_EQ(edit_distance("gravty", "gravity"), 1u);  // deletion
  EXPECT_EQ(edit_distance("solvor", "solver"), 1u);   // substitution
  EXPECT_EQ(edit_distance("Km", "km"), 1u);           // case counts
}

TEST(EditDistance, TranspositionCostsTwo) {
  // Plain Levenshtein (not Damerau): a swap is two substitutions.
  EXPECT_EQ(edit_distance("ab", "ba"), 2u);
  EXPECT_EQ(edit_distance("tehta", "theta"), 2u);
}

TEST(EditDistance, IsSymmetric) {
  const std::vector<std::string> words = {"",        "a",      "dt",  "t_end", "n_steps",
                                          "gravity", "gravty", "kmm", "km"};
  for (const auto& a : words)
    for (const auto& b : words) EXPECT_EQ(edit_distance(a, b), edit_distance(b, a)) << a << " / " << b;
}

TEST(ClosestMatch, SuggestsTheKeyATypoCameFrom) {
  const std::vector<std::string> run_keys = {"name", "t_end", "n_steps", "dt", "seed"};
  EXPECT_EQ(closest_match("dtt", run_keys), "dt");
  EXPECT_EQ(closest_match("t_ned", run_keys), "t_end");
  EXPECT_EQ(closest_match("nsteps", run_keys), "n_steps");
  const std::vector<std::string> sections = {"run",    "initial",    "gravity",
                                             "output", "checkpoint", "diagnostics"};
  EXPECT_EQ(closest_match("gravty", sections), "gravity");
  EXPECT_EQ(closest_match("initail", sections), "initial");
  EXPECT_EQ(closest_match("checkpionts", sections), "checkpoint");
}

TEST(ClosestMatch, ExactMatchIsItself) {
  EXPECT_EQ(closest_match("dt", {"name", "dt"}), "dt");
}

TEST(ClosestMatch, NothingCloseMeansNoSuggestion) {
  EXPECT_EQ(closest_match("xyz", {"name", "t_end", "n_steps", "dt", "seed"}), std::nullopt);
  EXPECT_EQ(closest_match("resolution", {"run", "initial", "gravity"}), std::nullopt);
  EXPECT_EQ(closest_match("anything", {}), std::nullopt);
}

TEST(ClosestMatch, NoSuggestionWhenEveryCharacterDiffers) {
  // "x" -> "G" is one edit, but replacing the whole word is not a typo.
  EXPECT_EQ(closest_match("x", {"G"}), std::nullopt);
  EXPECT_EQ(closest_match("ab", {"xy"}), std::nullopt);
}

TEST(ClosestMatch, TieGoesToTheCandidateSharingTheStart) {
  // "kmm" is one edit from both "mm" and "km"; someone typing a unit starts it right and slips at the end.
  const std::vector<std::string> units = {"m", "mm", "cm", "km", "au", "kg", "g", "s", "ms", "h"};
  EXPECT_EQ(closest_match("kmm", units), "km");
  // "of" is one edit from "on" and from "off".
  EXPECT_EQ(closest_match("of", {"auto", "on", "off"}), "off");
}

TEST(ClosestMatch, TieGoesToTheCaseInsensitiveMatch) {
  // "Km" is one edit from "m", "mm", "cm" and "km"; only "km" differs by case alone.
  EXPECT_EQ(closest_match("Km", {"m", "mm", "cm", "km"}), "km");
  // "Hr" is one edit from "Hz" and from "hr".
  EXPECT_EQ(closest_match("Hr", {"Hz", "hr"}), "hr");
}

TEST(ClosestMatch, LongWordsAllowMoreEdits) {
  // A third of the word's length (at least 2) may differ.
  EXPECT_EQ(closest_match("initial_snapshots", {"initial_snapshot", "final_snapshot"}), "initial_snapshot");
  EXPECT_EQ(closest_match("partcle_radus", {"particle_radius", "radius"}), "particle_radius");
  EXPECT_EQ(closest_match("snapshot_every_step", {"snapshot_every"}), "snapshot_every");  // 5 edits <= 19/3
  EXPECT_EQ(closest_match("output_directory", {"dir"}), std::nullopt);
}

TEST(Join, Basics) {
  EXPECT_EQ(join({}, ", "), "");
  EXPECT_EQ(join({"a"}, ", "), "a");
  EXPECT_EQ(join({"a", "b", "c"}, ", "), "a, b, c");
  EXPECT_EQ(join({"x", "", "y"}, "/"), "x//y");
}

TEST(FormatDouble, ShortestTextWithAFloatMarker) {
  EXPECT_EQ(format_double(1.0), "1.0");
  EXPECT_EQ(format_double(0.0), "0.0");
  EXPECT_EQ(format_double(-3.0), "-3.0");
  EXPECT_EQ(format_double(1000.0), "1000.0");
  EXPECT_EQ(format_double(100000.0), "1e+05");  // shorter than "100000.0", and still a TOML float
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(2.5), "2.5");
  EXPECT_EQ(format_double(6.674e-11), "6.674e-11");
}

TEST(FormatDouble, LargeAndSmallUseAnExponent) {
  const std::string big = format_double(1e300);
  EXPECT_NE(big.find('e'), std::string::npos) << big;
  EXPECT_EQ(std::strtod(big.c_str(), nullptr), 1e300);
  const std::string tiny = format_double(5e-324);  // smallest subnormal
  EXPECT_EQ(std::strtod(tiny.c_str(), nullptr), 5e-324) << tiny;
}

TEST(FormatDouble, ReadsBackExactly) {
  // Values whose decimal expansions are long: the printer must keep every bit.
  const std::vector<double> values = {1.0 / 3.0,
                                      2.0 / 3.0,
                                      0.1 + 0.2,
                                      std::sqrt(2.0),
                                      1.495978707e11,
                                      1.98847e30,
                                      6.674e-11,
                                      -1e-300,
                                      123456789.123456789,
                                      9007199254740993.0,
                                      std::numeric_limits<double>::max(),
                                      std::numeric_limits<double>::min(),
                                      std::nextafter(1.0, 2.0)};
  for (double v : values) {
    const std::string s = format_double(v);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), v) << s;
    EXPECT_NE(s.find_first_of(".eE"), std::string::npos) << s << " would read back as a TOML integer";
    EXPECT_LE(s.size(), 25u) << s;
  }
}

TEST(FormatDouble, NonFiniteUsesTomlSpelling) {
  EXPECT_EQ(format_double(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(format_double(-std::numeric_limits<double>::infinity()), "-inf");
  const std::string nan = format_double(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(nan == "nan" || nan == "-nan") << nan;
}

TEST(FormatSig, TheLogLinesThatPrintedRoundOff) {
  // What the log printed with format_double: a contact duration over dt, a KS distance, a spray share.
  EXPECT_EQ(format_sig(29.999999999999996), "30");
  EXPECT_EQ(format_sig(0.15177479347754552), "0.152");
  EXPECT_EQ(format_sig(33.78808549340609), "33.8");
}

TEST(FormatSig, PlainForNormalMagnitudes) {
  EXPECT_EQ(format_sig(1.0), "1");
  EXPECT_EQ(format_sig(0.5), "0.5");
  EXPECT_EQ(format_sig(100.0), "100");
  EXPECT_EQ(format_sig(-2.5), "-2.5");
  EXPECT_EQ(format_sig(12345.0), "12300");  // three digits, the rest zeros
  EXPECT_EQ(format_sig(997654.0), "998000");
  EXPECT_EQ(format_sig(0.0001234), "0.000123");
  EXPECT_EQ(format_sig(0.0), "0");
  EXPECT_EQ(format_sig(-0.0), "0");
}

TEST(FormatSig, RoundingCarriesIntoTheNextDecade) {
  EXPECT_EQ(format_sig(999.6), "1000");
  EXPECT_EQ(format_sig(0.099996), "0.1");
  EXPECT_EQ(format_sig(999999.0), "1e+06");  // rounds to 1.00e6: exponent form from 1e6 on
  EXPECT_EQ(format_sig(0.000099996), "0.0001");
}

TEST(FormatSig, ExponentFormForVerySmallAndLarge) {
  EXPECT_EQ(format_sig(3.9e13), "3.9e+13");
  EXPECT_EQ(format_sig(1.2345e-7), "1.23e-07");
  EXPECT_EQ(format_sig(-6.674e-11), "-6.67e-11");
  EXPECT_EQ(format_sig(1.0e-5), "1e-05");
  EXPECT_EQ(format_sig(2.0e300), "2e+300");
}

TEST(FormatSig, DigitsAskedFor) {
  EXPECT_EQ(format_sig(0.15177479347754552, 2), "0.15");
  EXPECT_EQ(format_sig(0.15177479347754552, 5), "0.15177");
  EXPECT_EQ(format_sig(3.14159, 1), "3");
  EXPECT_EQ(format_sig(3.14159, 0), "3");                       // clamped to 1
  EXPECT_EQ(format_sig(1.0 / 3.0, 40), "0.33333333333333331");  // clamped to 17: every digit of the double
}

TEST(FormatSig, AgreesWithTheValueToItsDigits) {
  // Whatever the magnitude, the text reads back within half a unit of its last digit.
  for (double v = 1.234567e-12; v < 1e15; v *= 7.3) {
    for (int digits : {1, 3, 6}) {
      const std::string s = format_sig(v, digits);
      const double back = std::strtod(s.c_str(), nullptr);
      EXPECT_LE(std::abs(back - v),
                0.5 * std::pow(10.0, std::floor(std::log10(v)) - digits + 1) * (1 + 1e-12))
          << v << " -> " << s;
    }
  }
}

TEST(FormatSig, NonFinite) {
  EXPECT_EQ(format_sig(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(format_sig(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(format_sig(std::numeric_limits<double>::quiet_NaN()), "nan");
}

}  // namespace
}  // namespace gravel
