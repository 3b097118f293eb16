#include "sph_h5.hpp"

#include <vector>

#include "gravel/core/error.hpp"
#include "h5_columns.hpp"

namespace gravel::io::sph {

void require_dataset(hid_t group, const std::string& name, const std::string& file, const std::string& label,
                     const std::string& meaning) {
  if (!h5::has_dataset(group, name))
    throw IoError(file + ": dataset " + label + " (" + meaning + ") is missing.");
}

std::size_t dataset_rows(hid_t group, const std::string& name, std::size_t components,
                         const std::string& file, const std::string& label) {
  const H5T_class_t kind = h5::dataset_class(group, name, file);
  if (kind != H5T_INTEGER && kind != H5T_FLOAT)
    throw IoError(file + ": dataset " + label + " is " + h5::dataset_type_name(group, name, file) +
                  ", not numbers.");
  const auto shape = h5::dataset_shape(group, name, file);
  const bool ok = (shape.size() == 1 && components == 1) || (shape.size() == 2 && shape[1] == components);
  if (!ok) {
    std::string dims;
    for (std::size_t k = 0; k < shape.size(); ++k) dims += (k ? " x " : "") + std::to_string(shape[k]);
    const std::string wanted = components == 1 ? "[N]" : "[N, " + std::to_string(components) + "]";
    throw IoError(file + ": dataset " + label + " has shape [" + dims + "], expected " + wanted +
                  (components == 3 && shape.size() == 2 ? " (only 3-D states can be read)" : "") + ".");
  }
  return static_cast<std::size_t>(shape[0]);
}

void expect_rows(std::size_t rows, std::size_t n, const std::string& file, const std::string& label,
                 const std::string& reference) {
  if (rows < n)
    throw IoError(file + ": dataset " + label + " holds " + std::to_string(rows) + " rows but " + reference +
                  " holds " + std::to_string(n) + ", so particle " + std::to_string(rows) + " has no " +
                  label + ".");
  if (rows > n)
    throw IoError(file + ": dataset " + label + " holds " + std::to_string(rows) + " rows but " + reference +
                  " holds " + std::to_string(n) + ", so row " + std::to_string(n) + " of " + label +
                  " belongs to no particle.");
}

void read_whole(hid_t group, const std::string& name, hid_t memory_type, void* data, const std::string& file,
                const std::string& label) {
  const std::string what = "read dataset " + label;
  h5::Handle dataset = h5::own(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose, file, what);
  h5::check(H5Dread(dataset, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file, what);
}

void write_whole(hid_t group, const std::string& name, hid_t file_type, hid_t memory_type, std::size_t rows,
                 std::size_t components, const void* data, const std::string& file) {
  const std::string what = "write dataset " + name;
  const hsize_t dims[2] = {rows, components};
  h5::Handle space = h5::own(H5Screate_simple(components == 1 ? 1 : 2, dims, nullptr), H5Sclose, file, what);
  h5::Handle dataset =
      h5::own(H5Dcreate2(group, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
              H5Dclose, file, what);
  if (rows == 0) return;  // no storage to write to
  h5::check(H5Dwrite(dataset, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file, what);
}

h5::Handle create_serial(const std::string& path, const std::string& name) {
  h5::Handle fcpl =
      h5::own(H5Pcreate(H5P_FILE_CREATE), H5Pclose, name, "create a file creation property list");
  h5::check(H5Pset_link_creation_order(fcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), name,
            "track creation order");
  return h5::own(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT), H5Fclose, name,
                 "create the file");
}

}  // namespace gravel::io::sph
