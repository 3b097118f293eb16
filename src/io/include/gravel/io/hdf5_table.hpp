// io: plain HDF5 tables of named arrays — the layout under snapshots and checkpoints — and read-only
// inspection of any HDF5 file (datasets, shapes, types, attributes) for tools and tests. No particle
// semantics.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "gravel/io/named_array.hpp"
#include "gravel/parallel/communicator.hpp"

namespace gravel::io {

using AttributeValue =
    std::variant<std::int64_t, std::uint64_t, double, std::string, std::vector<std::int64_t>,
                 std::vector<std::uint64_t>, std::vector<double>>;
using Attributes = std::vector<std::pair<std::string, AttributeValue>>;

/// Collective and atomic: writes `arrays` as root-level datasets (in the given order, each with a `units`
/// attribute, rows of all ranks in rank order) and `attributes` (taken from rank 0) on the root group.
/// Every rank must pass the same array names, types and components.
void write_table(const std::string& path, const std::vector<NamedArray>& arrays, const Attributes& attributes,
                 const parallel::Communicator& comm);

struct DatasetInfo {
  std::string name;                          // without the leading '/'
  std::vector<std::uint64_t> shape;          // e.g. {N} or {N, 3}
  std::string type;                          // "float64", "uint64", "int32", ...
  std::optional<std::uint64_t> file_offset;  // byte offset of the raw data in the file (contiguous layout)
};

struct AttributeInfo {
  std::string name;
  std::string type;  // "int64", "float64", "string (variable-length, UTF-8)", ...
  AttributeValue value;
};

/// Serial (any rank alone): the datasets directly in `group`, in creation order when the file tracks it
/// (gravel files do), else in name order. Throws IoError naming the file if it cannot be read.
[[nodiscard]] std::vector<DatasetInfo> list_datasets(const std::string& path, const std::string& group = "/");

/// Serial: the attributes of `object` ("/" or "/velocity"), in name order. Integer attributes come back as
/// int64 (uint64 if unsigned), floats as double, strings as string; arrays as vectors.
[[nodiscard]] std::vector<AttributeInfo> list_attributes(const std::string& path,
                                                         const std::string& object = "/");

}  // namespace gravel::io
