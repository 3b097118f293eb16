// cli: starting this gravel binary again, under mpirun (bench contacts --ranks, gravel suite's runs).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gravel::cli {

/// The path of the running gravel executable (/proc/self/exe); IoError if it cannot be read.
[[nodiscard]] std::string own_executable();

/// Clears the variables an MPI runtime set in this process (OMPI_, PMIX_, ...): this process is an MPI
/// singleton, and they would confuse an mpirun or a gravel started from it.
void forget_mpi_environment();

/// The words that run this gravel binary under mpirun with `ranks` ranks, oversubscribed and allowed as
/// root when we are root: {mpirun, -np, R, ..., gravel}. Calls forget_mpi_environment().
[[nodiscard]] std::vector<std::string> mpirun_words(std::int64_t ranks);

}  // namespace gravel::cli
