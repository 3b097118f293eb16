// cli: a config file read on rank 0 and parsed on every rank, so that every rank of a command holds the same
// config and a bad file fails on all of them alike. Shared by the subcommands of app/ and bench/.
#pragma once

#include <string>
#include <vector>

#include "gravel/config/config.hpp"
#include "gravel/parallel/communicator.hpp"

namespace gravel::cli {

/// The file's text, read on rank 0 and sent to all (an unreadable file fails on every rank alike).
[[nodiscard]] std::string shared_text(const std::string& path, const parallel::Communicator& comm);
/// Reads CONFIG on rank 0, shares the text, parses and validates it on every rank (same result everywhere).
[[nodiscard]] config::Config load_config(const std::string& path, const std::vector<std::string>& overrides,
                                         const parallel::Communicator& comm);
/// The same for CONFIG's [handoff] section alone (gravel handoff, gravel accuracy handoff).
[[nodiscard]] config::Handoff load_handoff_config(const std::string& path,
                                                  const std::vector<std::string>& overrides,
                                                  const parallel::Communicator& comm);

}  // namespace gravel::cli
