// io (internal): ownership of HDF5 identifiers, and HDF5 failures turned into one-sentence IoErrors.
// <hdf5.h> is included only by src/io's internal headers, never by a public one (src/io/include/gravel/io).
#pragma once

#include <hdf5.h>

#include <string>
#include <string_view>
#include <utility>

namespace gravel::io::h5 {

/// Owns one HDF5 identifier and releases it with the matching H5?close when it goes out of scope.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) noexcept : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)), close_(other.close_) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      close_ = other.close_;
    }
    return *this;
  }
  operator hid_t() const noexcept { return id_; }  // NOLINT: handles stand in for hid_t in HDF5 calls
  void reset() noexcept {
    if (id_ >= 0 && close_) close_(id_);
    id_ = H5I_INVALID_HID;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

/// Stops HDF5 from printing its error stack to stderr while alive (gravel reports errors itself), and
/// restores the previous setting afterwards. Every public io entry point that calls HDF5 holds one.
class QuietErrors {
 public:
  QuietErrors();
  ~QuietErrors();
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t saved_function_ = nullptr;
  void* saved_data_ = nullptr;
};

/// The most specific message on HDF5's current error stack ("" if empty), for the "(HDF5: ...)" suffix.
[[nodiscard]] std::string last_error();

/// Throws IoError "<path>: cannot <what> (HDF5: <detail>)." for a failed HDF5 call.
[[noreturn]] void fail(const std::string& path, std::string_view what);

/// Returns `status` if it signals success (>= 0), else fails as above.
template <class Status>
Status check(Status status, const std::string& path, std::string_view what) {
  if (status < 0) fail(path, what);
  return status;
}

/// Wraps a newly created identifier, failing as above if its creation failed.
[[nodiscard]] inline Handle own(hid_t id, Handle::Closer close, const std::string& path,
                                std::string_view what) {
  if (id < 0) fail(path, what);
  return Handle(id, close);
}

}  // namespace gravel::io::h5
