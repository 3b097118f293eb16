// parallel: turn an error on some ranks into the same error on every rank, so no rank hangs.
#pragma once

#include <exception>
#include <functional>

#include "gravel/core/error.hpp"
#include "gravel/parallel/communicator.hpp"

namespace gravel::parallel {

/// Runs `phase` on every rank. If it throws on any rank, every rank throws the error of the lowest failing
/// rank (same gravel error type, same message; other std::exceptions become gravel::Error); otherwise
/// returns normally on all. Use around
/// phases whose failure may differ between ranks (reading files, validating input); `phase` itself must
/// not wait in a collective that a failing rank would skip.
void agree(const Communicator& comm, const std::function<void()>& phase);

/// Throws `error` on every rank if `failed` is true on any rank (message taken from the lowest such rank).
void agree_on_failure(const Communicator& comm, bool failed, const std::string& message,
                      const std::function<void(const std::string&)>& thrower);

}  // namespace gravel::parallel
