// io (internal): whole-dataset serial HDF5 reads and writes for the SPH readers and writers, with errors
// naming the file and the dataset.
#pragma once

#include <hdf5.h>

#include <cstddef>
#include <string>

#include "h5_handle.hpp"

namespace gravel::io::sph {

/// Throws IoError "<file>: dataset <label> (<meaning>) is missing." unless `group` has dataset `name`.
void require_dataset(hid_t group, const std::string& name, const std::string& file, const std::string& label,
                     const std::string& meaning);

/// Number of rows of a numeric dataset of shape [rows, components] (components 1: [rows] or [rows, 1]).
/// Throws IoError naming the file and `label` for another shape or a non-numeric type.
[[nodiscard]] std::size_t dataset_rows(hid_t group, const std::string& name, std::size_t components,
                                       const std::string& file, const std::string& label);

/// Throws IoError unless `rows` == `n`, the rows of `reference`, naming the first particle without a value.
void expect_rows(std::size_t rows, std::size_t n, const std::string& file, const std::string& label,
                 const std::string& reference);

/// Reads the whole dataset into `data` (rows * components elements), converted by HDF5 to `memory_type`.
void read_whole(hid_t group, const std::string& name, hid_t memory_type, void* data, const std::string& file,
                const std::string& label);

/// Creates dataset `name` in `group`, [rows] (components 1) or [rows, components], contiguous, stored as
/// `file_type`, and writes `data` (rows * components elements of `memory_type`).
void write_whole(hid_t group, const std::string& name, hid_t file_type, hid_t memory_type, std::size_t rows,
                 std::size_t components, const void* data, const std::string& file);

/// Creates `path` (truncating) for serial writing; `name` is used in messages (the final file name).
[[nodiscard]] h5::Handle create_serial(const std::string& path, const std::string& name);

}  // namespace gravel::io::sph
