// io: which SPH reader a file needs, and the serial and collective entry points that dispatch to it.
#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "gravel/core/error.hpp"
#include "gravel/io/sph_input.hpp"
#include "gravel/parallel/agree.hpp"
#include "h5_columns.hpp"
#include "h5_file.hpp"
#include "h5_handle.hpp"

namespace gravel::io {

namespace {

/// HDF5's format signature is at offset 0, or after a user block at 512, 1024, 2048, ... bytes.
bool has_hdf5_signature(const std::string& path) {
  static constexpr std::array<char, 8> kSignature = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  for (std::uint64_t offset = 0; offset + kSignature.size() <= size;
       offset = offset == 0 ? 512 : 2 * offset) {
    std::array<char, 8> bytes{};
    in.seekg(static_cast<std::streamoff>(offset));
    if (!in.read(bytes.data(), bytes.size())) return false;
    if (bytes == kSignature) return true;
  }
  return false;
}

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::optional<SphFormat> sph_format_from_name(std::string_view name) noexcept {
  if (name == "auto" || name == "automatic") return SphFormat::automatic;
  if (name == "miluphcuda") return SphFormat::miluphcuda;
  if (name == "swift" || name == "gadget") return SphFormat::swift;
  if (name == "text") return SphFormat::text;
  return std::nullopt;
}

std::string_view sph_format_name(SphFormat format) noexcept {
  switch (format) {
    case SphFormat::automatic:
      return "auto";
    case SphFormat::miluphcuda:
      return "miluphcuda";
    case SphFormat::swift:
      return "swift";
    case SphFormat::text:
      return "text";
  }
  return "?";
}

SphFormat detect_sph_format(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw IoError(path + ": no such SPH file.");
  if (!has_hdf5_signature(path)) {
    for (std::string_view suffix : {".h5", ".hdf5", ".hdf"})
      if (ends_with(path, suffix))
        throw IoError(path +
                      ": the name says HDF5 but the file is not HDF5 (no HDF5 signature); it may be "
                      "truncated.");
    return SphFormat::text;
  }
  h5::QuietErrors quiet;
  h5::Handle file = h5::open_serial(path);
  if (H5Lexists(file, "PartType0", H5P_DEFAULT) > 0) return SphFormat::swift;
  if (h5::has_dataset(file, "x")) return SphFormat::miluphcuda;
  throw IoError(path +
                ": an HDF5 file with neither /PartType0 (SWIFT, Gadget) nor /x (miluphcuda), so not an "
                "SPH state gravel can read.");
}

SphState read_sph(const std::string& path, const SphReadOptions& options) {
  const SphFormat format = options.format == SphFormat::automatic ? detect_sph_format(path) : options.format;
  if (format != SphFormat::text) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw IoError(path + ": no such SPH file.");
  }
  switch (format) {
    case SphFormat::miluphcuda:
      return read_miluphcuda(path, options.units);
    case SphFormat::swift:
      return read_swift(path, options.units);
    case SphFormat::text:
    case SphFormat::automatic:
      break;
  }
  return read_sph_text(path, options.columns, options.units);
}

SphState read_sph(const std::string& path, const SphReadOptions& options, const parallel::Communicator& comm,
                  int root) {
  SphState state;
  state.source = path;
  parallel::agree(comm, [&] {
    if (comm.rank() == root) state = read_sph(path, options);
  });
  return state;
}

}  // namespace gravel::io
