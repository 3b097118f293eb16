// core: the typed errors every module throws. main() catches them and prints one sentence.
#pragma once

#include <stdexcept>
#include <string>

namespace gravel {

/// Base of every error gravel reports to the user. The message is one complete sentence that names the
/// file, key or particle at fault; main() prints it as is and exits non-zero.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Invalid configuration: unknown key, wrong type, out-of-range value, contradiction. Carries file:line.
class ConfigError : public Error {
 public:
  using Error::Error;
};

/// A file that cannot be read or written, or whose content is malformed.
class IoError : public Error {
 public:
  using Error::Error;
};

/// The physics went wrong at run time: NaN, overlap beyond the guard rail, tunnelling, unstable step.
class PhysicsError : public Error {
 public:
  using Error::Error;
};

/// Wrong command-line use.
class UsageError : public Error {
 public:
  using Error::Error;
};

}  // namespace gravel
