// app (internal): the subcommands. Each returns the exit status; errors are thrown as gravel::Error.
#pragma once

#include "arguments.hpp"
#include "gravel/config/config.hpp"
#include "gravel/parallel/communicator.hpp"

namespace gravel::app {

inline constexpr int kExitStoppedBySignal = 75;  // EX_TEMPFAIL: stopped early, checkpoint written

int run_command(Arguments& args, const parallel::Communicator& comm);
int check_command(Arguments& args, const parallel::Communicator& comm);
int ic_command(Arguments& args, const parallel::Communicator& comm);
int handoff_command(Arguments& args, const parallel::Communicator& comm);
int compare_command(Arguments& args, const parallel::Communicator& comm);
int bench_command(Arguments& args, const parallel::Communicator& comm);
int accuracy_command(Arguments& args, const parallel::Communicator& comm);
/// `gravel accuracy handoff` (accuracy_handoff.cpp); its siblings gravity and contacts are in bench.hpp.
int accuracy_handoff(Arguments& args, const parallel::Communicator& comm);

/// The file's text, read on rank 0 and sent to all (an unreadable file fails on every rank alike).
[[nodiscard]] std::string shared_text(const std::string& path, const parallel::Communicator& comm);
/// Reads CONFIG on rank 0, shares the text, parses and validates it on every rank (same result everywhere).
[[nodiscard]] config::Config load_config(const std::string& path, const std::vector<std::string>& overrides,
                                         const parallel::Communicator& comm);
/// The same for CONFIG's [handoff] section alone (gravel handoff, gravel accuracy handoff).
[[nodiscard]] config::Handoff load_handoff_config(const std::string& path,
                                                  const std::vector<std::string>& overrides,
                                                  const parallel::Communicator& comm);

}  // namespace gravel::app
