// app (internal): the subcommands. Each returns the exit status; errors are thrown as gravel::Error. The
// bench and accuracy commands are bench/'s (gravel/bench/commands.hpp).
#pragma once

#include "gravel/cli/arguments.hpp"
#include "gravel/parallel/communicator.hpp"

namespace gravel::app {

using cli::Arguments;

inline constexpr int kExitStoppedBySignal = 75;  // EX_TEMPFAIL: stopped early, checkpoint written

int run_command(Arguments& args, const parallel::Communicator& comm);
int check_command(Arguments& args, const parallel::Communicator& comm);
int ic_command(Arguments& args, const parallel::Communicator& comm);
int handoff_command(Arguments& args, const parallel::Communicator& comm);
int compare_command(Arguments& args, const parallel::Communicator& comm);
int analyse_command(Arguments& args, const parallel::Communicator& comm);
int suite_command(Arguments& args, const parallel::Communicator& comm);

}  // namespace gravel::app
