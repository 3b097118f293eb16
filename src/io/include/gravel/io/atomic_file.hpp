// io: files that appear complete or not at all (write under a temporary name, then rename), and directories.
#pragma once

#include <functional>
#include <string>
#include <string_view>

#include "gravel/parallel/communicator.hpp"

namespace gravel::io {

/// The temporary name a file is written under: ".<name>.tmp" in the same directory, so the final rename
/// never crosses file systems (and stays atomic) and a listing of the directory skips it as hidden.
[[nodiscard]] std::string temporary_path(const std::string& path);

/// Calls write(temporary_path(path)) and, once it returns, flushes the temporary file to disk and renames
/// it to `path`. If `write` throws, the temporary file is removed, no file appears at `path` (an existing
/// one is left untouched), and the exception propagates unchanged.
void write_atomically(const std::string& path,
                      const std::function<void(const std::string& temp_path)>& write);

/// Collective version: every rank calls `write` (which may write the temporary file collectively, e.g. with
/// MPI-IO or parallel HDF5); then a barrier, rank 0 renames, and a barrier, so `path` exists on return on
/// every rank. If `write` throws on any rank, rank 0 removes the temporary file and every rank throws the
/// IoError of the lowest failing rank (other exceptions are turned into IoErrors naming `path`).
void write_atomically(const std::string& path, const std::function<void(const std::string& temp_path)>& write,
                      const parallel::Communicator& comm);

/// Atomic text file on the calling rank.
void write_text_atomically(const std::string& path, std::string_view text);

/// std::filesystem::create_directories with an IoError naming `dir` (also when it exists as a non-directory).
void create_directories(const std::string& dir);

/// Collective: rank 0 creates `dir`; every rank returns, or throws the same IoError.
void create_directories(const std::string& dir, const parallel::Communicator& comm);

}  // namespace gravel::io
