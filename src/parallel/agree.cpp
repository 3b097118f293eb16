#include "gravel/parallel/agree.hpp"

#include <string>

namespace gravel::parallel {
namespace {

enum class Kind : int { none = 0, config, io, physics, usage, other };

[[noreturn]] void rethrow(Kind kind, const std::string& message) {
  switch (kind) {
    case Kind::config:
      throw ConfigError(message);
    case Kind::io:
      throw IoError(message);
    case Kind::physics:
      throw PhysicsError(message);
    case Kind::usage:
      throw UsageError(message);
    default:
      throw Error(message);
  }
}

}  // namespace

void agree(const Communicator& comm, const std::function<void()>& phase) {
  Kind kind = Kind::none;
  std::string message;
  try {
    phase();
  } catch (const ConfigError& e) {
    kind = Kind::config, message = e.what();
  } catch (const IoError& e) {
    kind = Kind::io, message = e.what();
  } catch (const PhysicsError& e) {
    kind = Kind::physics, message = e.what();
  } catch (const UsageError& e) {
    kind = Kind::usage, message = e.what();
  } catch (const Error& e) {
    kind = Kind::other, message = e.what();
  } catch (const std::exception& e) {
    // Not ours (bad_alloc, filesystem_error, ...), but it must still not leave the other ranks waiting.
    kind = Kind::other, message = e.what();
  }
  const int failing = comm.min(kind == Kind::none ? comm.size() : comm.rank());
  if (failing == comm.size()) return;
  int kind_code = static_cast<int>(kind);
  comm.broadcast(kind_code, failing);
  comm.broadcast(message, failing);
  rethrow(static_cast<Kind>(kind_code), message);
}

void agree_on_failure(const Communicator& comm, bool failed, const std::string& message,
                      const std::function<void(const std::string&)>& thrower) {
  const int failing = comm.min(failed ? comm.rank() : comm.size());
  if (failing == comm.size()) return;
  std::string text = message;
  comm.broadcast(text, failing);
  thrower(text);
}

}  // namespace gravel::parallel
