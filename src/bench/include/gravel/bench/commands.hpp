// bench: the benchmark and accuracy commands (`gravel bench ...`, `gravel accuracy ...`) and the validation
// scenes they run — apart from the physics libraries, which know nothing of them. app/ dispatches to these.
#pragma once

#include "gravel/cli/arguments.hpp"
#include "gravel/parallel/communicator.hpp"

namespace gravel::bench {

/// `gravel bench gravity|kernels|contacts ...`; returns the exit status, throws gravel::Error.
int bench_command(cli::Arguments& args, const parallel::Communicator& comm);
/// `gravel accuracy gravity|contacts|handoff ...`; returns the exit status, throws gravel::Error.
int accuracy_command(cli::Arguments& args, const parallel::Communicator& comm);

}  // namespace gravel::bench
