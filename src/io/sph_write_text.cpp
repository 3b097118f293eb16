// io: SPH states written as text tables (what read_sph_text reads by name), gzip-compressed for ".gz".
#include <zlib.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>
#include <system_error>

#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/io/atomic_file.hpp"
#include "gravel/io/sph_output.hpp"
#include "sph_check.hpp"

namespace gravel::io {

namespace {

/// Appends the shortest decimal that reads back to `value` exactly, then `end`.
void append(std::string& out, double value, char end) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
  out.push_back(end);
}

void append(std::string& out, std::int32_t value, char end) {
  char buffer[16];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
  out.push_back(end);
}

/// A gzip stream (level 1: 5x faster than the default 6 on SPH tables, 7 % larger), or with `plain` an
/// uncompressed file through the same calls (zlib's "T" mode).
class Output {
 public:
  Output(const std::string& temp, const std::string& path, bool plain) : path_(path) {
    file_ = gzopen(temp.c_str(), plain ? "wbT" : "wb1");
    if (!file_) throw IoError(path + ": cannot create the file (" + std::strerror(errno) + ").");
  }
  ~Output() {
    if (file_) gzclose(file_);
  }
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;
  void write(const std::string& text) {
    if (text.empty()) return;
    if (gzwrite(file_, text.data(), static_cast<unsigned>(text.size())) != static_cast<int>(text.size()))
      fail();
  }
  void close() {
    const int status = gzclose(file_);
    file_ = nullptr;
    if (status != Z_OK) throw IoError(path_ + ": cannot finish writing the file (disk full?).");
  }

 private:
  [[noreturn]] void fail() {
    int status = Z_OK;
    const std::string message = gzerror(file_, &status);
    throw IoError(path_ + ": cannot write (" + (status == Z_ERRNO ? std::strerror(errno) : message) + ").");
  }
  std::string path_;
  gzFile file_ = nullptr;
};

}  // namespace

void write_sph_text(const std::string& path, const SphState& state, const SphUnits& units) {
  sph::check_lengths(state, path);
  for (double u : {units.length, units.mass, units.time})
    if (!(u > 0.0 && std::isfinite(u)))
      throw IoError(path + ": text units must be finite and > 0, got " + format_double(u) + ".");
  const bool gzip = path.size() >= 3 && path.compare(path.size() - 3, 3, ".gz") == 0;
  const double speed = units.length / units.time;
  const double density = units.mass / (units.length * units.length * units.length);
  const bool si = units.length == 1.0 && units.mass == 1.0 && units.time == 1.0;

  write_atomically(path, [&](const std::string& temp) {
    Output out(temp, path, !gzip);
    std::string text = "# SPH state" + (state.source.empty() ? std::string() : " from " + state.source) +
                       ", time " + format_double(state.time / units.time) +
                       "; one unit of length, mass, time = " + format_double(units.length) + " m, " +
                       format_double(units.mass) + " kg, " + format_double(units.time) + " s\n";
    text += state.has_damage() ? "# x y z vx vy vz m rho h material damage\n"
                               : "# x y z vx vy vz m rho h material\n";
    text.reserve(1 << 20);
    for (std::size_t i = 0; i < state.size(); ++i) {
      const Vec3 x = si ? state.position[i] : Vec3(state.position[i] / units.length);
      const Vec3 v = si ? state.velocity[i] : Vec3(state.velocity[i] / speed);
      for (int k = 0; k < 3; ++k) append(text, x[k], ' ');
      for (int k = 0; k < 3; ++k) append(text, v[k], ' ');
      append(text, si ? state.mass[i] : state.mass[i] / units.mass, ' ');
      append(text, si ? state.density[i] : state.density[i] / density, ' ');
      append(text, si ? state.smoothing_length[i] : state.smoothing_length[i] / units.length, ' ');
      if (state.has_damage()) {
        append(text, state.material[i], ' ');
        append(text, state.damage[i], '\n');
      } else {
        append(text, state.material[i], '\n');
      }
      if (text.size() > (1u << 20) - 512) {
        out.write(text);
        text.clear();
      }
    }
    out.write(text);
    out.close();
  });
}

}  // namespace gravel::io
