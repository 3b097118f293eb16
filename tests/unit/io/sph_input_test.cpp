// SPH end-state readers: round trips through every layout the writers produce (miluphcuda, SWIFT, text and
// gzip text, by name and by column number), unit conversion against hand-computed values, format
// detection, and malformed inputs rejected with one sentence naming the file, the field and the particle.
#include "gravel/io/sph_input.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/ic/sph_impact.hpp"
#include "gravel/io/hdf5_table.hpp"
#include "gravel/io/sph_output.hpp"
#include "unit_temp_dir.hpp"

namespace gravel::io {
namespace {

using testing::TempDir;

const SphState& synthetic() {
  static const SphState state = [] {
    ic::SphImpact p;
    p.n = 3000;
    SphState s = ic::sph_impact(p, 3).state;
    s.time = 123.5;
    return s;
  }();
  return state;
}

bool close(double a, double b, double relative) {
  return std::abs(a - b) <= relative * std::abs(b);
}

/// Same values: bit for bit when `relative` is 0, else within `relative` (also for damage).
/// Text tables carry no time (read as 0).
void expect_same(const SphState& read, const SphState& written, double relative, bool with_damage = true,
                 bool with_time = true) {
  ASSERT_EQ(read.size(), written.size());
  EXPECT_TRUE(close(read.time, with_time ? written.time : 0.0, relative))
      << read.time << " vs " << written.time;
  EXPECT_EQ(read.material, written.material);
  EXPECT_EQ(read.has_damage(), with_damage && written.has_damage());
  for (std::size_t i = 0; i < read.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(close(read.position[i][k], written.position[i][k], relative)) << "position " << i;
      ASSERT_TRUE(close(read.velocity[i][k], written.velocity[i][k], relative)) << "velocity " << i;
    }
    ASSERT_TRUE(close(read.mass[i], written.mass[i], relative)) << "mass " << i;
    ASSERT_TRUE(close(read.density[i], written.density[i], relative)) << "density " << i;
    ASSERT_TRUE(close(read.smoothing_length[i], written.smoothing_length[i], relative)) << "sml " << i;
    if (read.has_damage() && with_damage) {
      ASSERT_NEAR(read.damage[i], written.damage[i], 1e-15) << "damage " << i;
    }
  }
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

/// The message of the IoError `read` throws, and that it printed nothing (HDF5 kept quiet).
template <class Read>
std::string error_of(Read&& read) {
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  std::string message = "(no error)";
  try {
    (void)read();
  } catch (const IoError& e) {
    message = e.what();
  }
  const std::string printed =
      ::testing::internal::GetCapturedStderr() + ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(printed, "") << "the reader printed something besides throwing";
  return message;
}

void expect_names(const std::string& message, std::initializer_list<std::string> parts) {
  for (const std::string& part : parts)
    EXPECT_NE(message.find(part), std::string::npos) << "\"" << part << "\" not in: " << message;
  EXPECT_EQ(message.back(), '.') << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

/// A miluphcuda-layout file written by gravel's generic table writer (not the SPH writer under test).
void write_miluphcuda_table(const std::string& path, std::vector<double> x, std::vector<double> v,
                            std::vector<double> m, std::vector<double> rho, std::vector<double> sml,
                            std::vector<std::int32_t> material, bool with_rho = true) {
  std::vector<NamedArray> arrays = {
      {"x", "m", 3, std::move(x)}, {"v", "m/s", 3, std::move(v)}, {"m", "kg", 1, std::move(m)}};
  if (with_rho) arrays.push_back({"rho", "kg/m^3", 1, std::move(rho)});
  arrays.push_back({"sml", "m", 1, std::move(sml)});
  arrays.push_back({"material_type", "", 1, std::move(material)});
  parallel::Communicator self(MPI_COMM_SELF);
  write_table(path, arrays, {}, self);
}

/// The little-endian double at `offset` bytes into `path`.
double raw_double(const std::string& path, std::uint64_t offset) {
  const auto bytes = testing::read_bytes(path);
  double value = 0.0;
  std::memcpy(&value, bytes.data() + offset, sizeof value);
  return value;
}

// ---- round trips ----------------------------------------------------------------------------------------

TEST(SphInput, MiluphcudaRoundTripIsExact) {
  TempDir dir;
  const std::string path = dir.file("impact.h5");
  write_miluphcuda(path, synthetic());
  EXPECT_EQ(detect_sph_format(path), SphFormat::miluphcuda);
  const SphState read = read_sph(path);
  EXPECT_EQ(read.source, path);
  expect_same(read, synthetic(), 0.0);  // damage goes through D^(1/3) and back: within an ulp
}

TEST(SphInput, SwiftRoundTripWithBothSpellings) {
  TempDir dir;
  for (SwiftNames names : {SwiftNames::snapshot, SwiftNames::initial_conditions}) {
    const std::string path = dir.file(names == SwiftNames::snapshot ? "snap.hdf5" : "ics.hdf5");
    write_swift(path, synthetic(), SwiftUnits{100.0, 1000.0, 1.0}, names);  // SI expressed in cgs
    EXPECT_EQ(detect_sph_format(path), SphFormat::swift);
    const auto datasets = list_datasets(path, "/PartType0");
    bool plural = false;
    for (const auto& d : datasets) plural = plural || d.name == "Densities";
    EXPECT_EQ(plural, names == SwiftNames::snapshot);
    expect_same(read_sph(path), synthetic(), 4e-16, /*with_damage=*/false);
  }
}

TEST(SphInput, SwiftUnitsConvertCgsToSi) {
  TempDir dir;
  const std::string path = dir.file("km.hdf5");
  // One file unit: 1 km = 1e5 cm, 1 t = 1e6 g, 10 s; so velocity unit 100 m/s, density unit 1e-6 kg/m^3.
  write_swift(path, synthetic(), SwiftUnits{1e5, 1e6, 10.0});
  const SphState& w = synthetic();
  const std::vector<std::pair<std::string, double>> expected = {
      {"Coordinates", w.position[0].x() / 1e3},
      {"Velocities", w.velocity[0].x() / 100.0},
      {"Masses", w.mass[0] / 1e3},
      {"Densities", w.density[0] / 1e-6},
      {"SmoothingLengths", w.smoothing_length[0] / 1e3}};
  const auto datasets = list_datasets(path, "/PartType0");
  for (const auto& [name, value] : expected) {
    const auto d =
        std::find_if(datasets.begin(), datasets.end(), [&](const auto& info) { return info.name == name; });
    ASSERT_NE(d, datasets.end()) << name;
    ASSERT_TRUE(d->file_offset.has_value()) << name;
    EXPECT_DOUBLE_EQ(raw_double(path, *d->file_offset), value) << name;
  }
  const SphState read = read_swift(path);
  expect_same(read, synthetic(), 1e-15, false);
  // Without a Units group (Gadget style) the caller's units apply; a SWIFT file's own group wins.
  const SphState ignored = read_swift(path, SphUnits{7.0, 7.0, 7.0});
  EXPECT_EQ(ignored.position[0], read.position[0]);
}

TEST(SphInput, TextRoundTripPlainAndGzipByName) {
  TempDir dir;
  for (const char* name : {"impact.txt", "impact.dat.gz"}) {
    const std::string path = dir.file(name);
    write_sph_text(path, synthetic());
    EXPECT_EQ(detect_sph_format(path), SphFormat::text);
    const auto bytes = testing::read_bytes(path);
    const bool gzip = bytes.size() > 2 && bytes[0] == std::byte{0x1f} && bytes[1] == std::byte{0x8b};
    EXPECT_EQ(gzip, std::string(name).ends_with(".gz")) << name;
    expect_same(read_sph(path), synthetic(), 0.0, true, false);  // shortest round-trip decimals: exact
  }
}

TEST(SphInput, TextByColumnNumber) {
  TempDir dir;
  const std::string path = dir.file("impact.txt.gz");
  write_sph_text(path, synthetic());
  SphReadOptions options;
  options.format = SphFormat::text;
  options.columns = SphColumnNumbers{};  // x y z vx vy vz m rho h at 0..8, as the writer puts them
  options.columns->material = 9;
  options.columns->damage = 10;
  expect_same(read_sph(path, options), synthetic(), 0.0, true, false);
  // Without material and damage columns: material 0, no damage.
  const SphState bare = read_sph_text(path, SphColumnNumbers{});
  EXPECT_FALSE(bare.has_damage());
  for (auto m : bare.material) ASSERT_EQ(m, 0);
  EXPECT_EQ(bare.position, synthetic().position);
}

TEST(SphInput, TextColumnsInAnyOrderWithKilometreUnits) {
  TempDir dir;
  const std::string path = dir.file("table.csv");
  // A header line without '#', commas, columns permuted, names in other spellings and cases, extra columns.
  write_text(path,
             "# produced by hand\n"
             "ID, Mass, X, Y, Z, VX, VY, VZ, Density, SML, u, Mat\n"
             "\n"
             "7, 2.5, 1, -2, 3.5, 0.25, 0, -1, 2.7e9, 0.5, 99, 2\n"
             "  # a comment between rows\n"
             "8, 1e3, 0, 0, 0, 1, 2, 3, 1e9, 1.5, 99, 1.0\r\n");
  // Units: km, tonnes (1e3 kg), s: velocities in km/s, densities in t/km^3 = 1e-6 kg/m^3.
  const SphState s = read_sph(path, SphReadOptions{SphFormat::automatic, SphUnits{1e3, 1e3, 1.0}, {}});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.position[0], Vec3(1e3, -2e3, 3.5e3));
  EXPECT_EQ(s.velocity[0], Vec3(250.0, 0.0, -1e3));
  EXPECT_DOUBLE_EQ(s.mass[0], 2.5e3);
  EXPECT_DOUBLE_EQ(s.density[0], 2700.0);
  EXPECT_DOUBLE_EQ(s.smoothing_length[0], 500.0);
  EXPECT_EQ(s.material[0], 2);
  EXPECT_EQ(s.material[1], 1);
  EXPECT_DOUBLE_EQ(s.mass[1], 1e6);
  EXPECT_EQ(s.velocity[1], Vec3(1e3, 2e3, 3e3));
  EXPECT_FALSE(s.has_damage());
  // The same numbers in km/h: time unit 3600 s.
  const SphState hours = read_sph(path, SphReadOptions{SphFormat::text, SphUnits{1e3, 1.0, 3600.0}, {}});
  EXPECT_DOUBLE_EQ(hours.velocity[1].z(), 3e3 / 3600.0);
}

TEST(SphInput, MiluphcudaUnitsAndDamageFromAnotherWriter) {
  TempDir dir;
  const std::string path = dir.file("cgs.h5");
  write_miluphcuda_table(path, {100, 200, 300, 0, 0, 0}, {10, 0, 0, 0, 0, -5}, {1000, 2000}, {2.7, 3.0},
                         {50, 60}, {0, 3});
  const SphState s = read_miluphcuda(path, SphUnits{0.01, 1e-3, 1.0});  // cm, g, s
  ASSERT_EQ(s.size(), 2u);
  EXPECT_DOUBLE_EQ(s.position[0].z(), 3.0);
  EXPECT_DOUBLE_EQ(s.velocity[1].z(), -0.05);
  EXPECT_DOUBLE_EQ(s.mass[1], 2.0);
  EXPECT_DOUBLE_EQ(s.density[0], 2700.0);  // 2.7 g/cm^3
  EXPECT_DOUBLE_EQ(s.smoothing_length[1], 0.6);
  EXPECT_EQ(s.material[1], 3);
  EXPECT_FALSE(s.has_damage());
  EXPECT_EQ(s.time, 0.0);
}

TEST(SphInput, CollectiveReadOnRoot) {
  TempDir dir;
  const std::string path = dir.file("impact.h5");
  write_miluphcuda(path, synthetic());
  parallel::Communicator world;
  const SphState s = read_sph(path, {}, world, 0);
  EXPECT_EQ(s.source, path);
  EXPECT_EQ(s.size(), world.rank() == 0 ? synthetic().size() : 0u);
}

// ---- format detection ------------------------------------------------------------------------------------

TEST(SphInput, DetectionByContentAndName) {
  TempDir dir;
  write_text(dir.file("out.0042"), "x y z vx vy vz m rho h\n0 0 0 0 0 0 1 1 1\n");  // miluphcuda ASCII naming
  EXPECT_EQ(detect_sph_format(dir.file("out.0042")), SphFormat::text);
  write_text(dir.file("fake.h5"), "x y z\n");
  expect_names(error_of([&] { return detect_sph_format(dir.file("fake.h5")); }),
               {dir.file("fake.h5"), "HDF5"});
  parallel::Communicator self(MPI_COMM_SELF);
  write_table(dir.file("other.h5"), {{"foo", "", 1, std::vector<double>{1.0}}}, {}, self);
  expect_names(error_of([&] { return read_sph(dir.file("other.h5")); }),
               {dir.file("other.h5"), "/PartType0", "/x"});
  expect_names(error_of([&] { return read_sph(dir.file("missing.txt")); }),
               {dir.file("missing.txt"), "no such"});
  EXPECT_EQ(sph_format_from_name("swift"), SphFormat::swift);
  EXPECT_EQ(sph_format_from_name("gadget"), SphFormat::swift);
  EXPECT_EQ(sph_format_from_name("miluphcuda"), SphFormat::miluphcuda);
  EXPECT_FALSE(sph_format_from_name("tipsy"));
}

// ---- malformed inputs ------------------------------------------------------------------------------------

TEST(SphInput, MissingDatasetNamesFileAndField) {
  TempDir dir;
  const std::string path = dir.file("no_rho.h5");
  write_miluphcuda_table(path, {0, 0, 0}, {0, 0, 0}, {1}, {}, {1}, {0}, /*with_rho=*/false);
  expect_names(error_of([&] { return read_sph(path); }), {path, "/rho", "missing"});
}

TEST(SphInput, MismatchedLengthsNameTheFirstParticleWithoutAValue) {
  TempDir dir;
  const std::string path = dir.file("short.h5");
  write_miluphcuda_table(path, {0, 0, 0, 1, 1, 1, 2, 2, 2}, {0, 0, 0, 0, 0, 0, 0, 0, 0}, {1, 1, 1}, {1, 1},
                         {1, 1, 1}, {0, 0, 0});
  expect_names(error_of([&] { return read_sph(path); }), {path, "/rho", "particle 2"});
  // And in the writers: a state with a short array is refused, and no file appears.
  SphState bad = synthetic();
  bad.density.pop_back();
  const std::string out = dir.file("bad.h5");
  expect_names(error_of([&] {
                 write_miluphcuda(out, bad);
                 return 0;
               }),
               {out, "density"});
  EXPECT_FALSE(std::ifstream(out).good());
}

TEST(SphInput, NanVelocityNamesFileFieldAndParticle) {
  TempDir dir;
  SphState bad = synthetic();
  bad.velocity[17].y() = std::numeric_limits<double>::quiet_NaN();
  const std::string milu = dir.file("nan.h5");
  write_miluphcuda(milu, bad);
  expect_names(error_of([&] { return read_sph(milu); }), {milu, "/v", "particle 17", "nan"});
  const std::string swift = dir.file("nan.hdf5");
  write_swift(swift, bad);
  expect_names(error_of([&] { return read_sph(swift); }), {swift, "/PartType0/Velocities", "particle 17"});
  const std::string text = dir.file("nan.txt.gz");
  write_sph_text(text, bad);
  // Line 3 holds particle 0 (two comment lines first).
  expect_names(error_of([&] { return read_sph(text); }), {text, "vx, vy, vz", "particle 17", "line 20"});
}

TEST(SphInput, ZeroDensityAndBadSmoothingLengthAreRejected) {
  TempDir dir;
  SphState bad = synthetic();
  bad.density[5] = 0.0;
  const std::string milu = dir.file("zero.h5");
  write_miluphcuda(milu, bad);
  expect_names(error_of([&] { return read_sph(milu); }), {milu, "/rho", "particle 5", "> 0"});
  const std::string swift = dir.file("zero.hdf5");
  write_swift(swift, bad, {}, SwiftNames::initial_conditions);
  expect_names(error_of([&] { return read_sph(swift); }), {swift, "/PartType0/Density", "particle 5"});

  write_text(dir.file("h.txt"), "# x y z vx vy vz m rho h\n0 0 0 0 0 0 1 1 1\n1 0 0 0 0 0 1 1 -0.5\n");
  expect_names(error_of([&] { return read_sph(dir.file("h.txt")); }),
               {dir.file("h.txt"), "column h", "particle 1", "line 3"});
  write_text(dir.file("m.txt"), "0 0 0 0 0 0 0 1 1\n");
  SphReadOptions by_number;
  by_number.columns = SphColumnNumbers{};
  expect_names(error_of([&] { return read_sph(dir.file("m.txt"), by_number); }),
               {dir.file("m.txt"), "column 6 (mass)", "particle 0", "line 1"});
}

TEST(SphInput, MalformedTextRowsAreRejected) {
  TempDir dir;
  write_text(dir.file("short.txt"), "# x y z vx vy vz m rho h\n0 0 0 0 0 0 1 1 1\n0 0 0 0 0 0 1 1\n");
  expect_names(error_of([&] { return read_sph(dir.file("short.txt")); }),
               {dir.file("short.txt"), "line 3", "particle 1", "column h"});
  write_text(dir.file("word.txt"), "# x y z vx vy vz m rho h\n0 0 0 0 0 0 1 abc 1\n");
  expect_names(error_of([&] { return read_sph(dir.file("word.txt")); }),
               {dir.file("word.txt"), "column rho", "particle 0", "abc"});
  write_text(dir.file("noheader.txt"), "# just a comment\n0 0 0 0 0 0 1 1 1\n");
  expect_names(error_of([&] { return read_sph(dir.file("noheader.txt")); }),
               {dir.file("noheader.txt"), "line 1", "no column x"});
  write_text(dir.file("mat.txt"), "# x y z vx vy vz m rho h mat\n0 0 0 0 0 0 1 1 1 1.5\n");
  expect_names(error_of([&] { return read_sph(dir.file("mat.txt")); }),
               {dir.file("mat.txt"), "column mat", "particle 0", "integer"});
  // A truncated gzip file is an error, not a short table.
  write_sph_text(dir.file("cut.txt.gz"), synthetic());
  auto bytes = testing::read_bytes(dir.file("cut.txt.gz"));
  bytes.resize(bytes.size() / 2);
  testing::write_bytes(dir.file("cut.txt.gz"), bytes);
  expect_names(error_of([&] { return read_sph(dir.file("cut.txt.gz")); }), {dir.file("cut.txt.gz"), "zlib"});
}

// Timing at the seed's size (4e5 particles); run with --gtest_also_run_disabled_tests.
TEST(SphInput, DISABLED_TimingAtFourHundredThousand) {
  TempDir dir;
  using clock = std::chrono::steady_clock;
  const auto seconds = [](clock::time_point a) {
    return std::chrono::duration<double>(clock::now() - a).count();
  };
  auto t = clock::now();
  const SphState state = ic::sph_impact(ic::SphImpact{}, 1).state;
  std::printf("generate %zu: %.3f s\n", state.size(), seconds(t));
  for (const char* name : {"big.h5", "big.hdf5", "big.txt", "big.txt.gz"}) {
    const std::string path = dir.file(name);
    t = clock::now();
    const std::string n(name);
    if (n == "big.h5")
      write_miluphcuda(path, state);
    else if (n == "big.hdf5")
      write_swift(path, state);
    else
      write_sph_text(path, state);
    const double write = seconds(t);
    t = clock::now();
    const SphState read = read_sph(path);
    const double read_time = seconds(t);
    std::printf("%-11s write %.3f s, read %.3f s, %zu bytes\n", name, write, read_time,
                testing::read_bytes(path).size());
    EXPECT_EQ(read.size(), state.size());
  }
}

}  // namespace
}  // namespace gravel::io
