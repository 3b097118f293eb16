#include "gravel/io/escapers.hpp"

#include "gravel/core/error.hpp"
#include "gravel/io/atomic_file.hpp"
#include "gravel/parallel/agree.hpp"
#include "h5_columns.hpp"
#include "h5_file.hpp"
#include "particle_columns.hpp"
#include "snapshot_layout.hpp"

namespace gravel::io {

void write_escapers(const std::string& path, const Escapers& local, const SnapshotMeta& meta,
                    const parallel::Communicator& comm) {
  if (local.time.size() != local.particles.size() || local.step.size() != local.particles.size())
    throw IoError(path + ": every escaper needs its time and step.");
  h5::QuietErrors quiet;
  SnapshotMeta shared = meta;
  broadcast_meta(shared, comm);
  require_same_fields(local.particles, path, comm);
  const RowBlock block = block_in_rank_order(local.particles.size(), comm);
  write_atomically(
      path,
      [&](const std::string& temp) {
        h5::Handle file = h5::create_parallel(temp, path, comm);
        write_particle_columns(file, local.particles, block, path);
        h5::write_column(file, "escape_time", local.time, block, "s", path);
        h5::write_column(file, "escape_step", local.step, block, "", path);
        write_common_attributes(file,
                                {snapshot_format, snapshot_format_version, shared.time, shared.step,
                                 static_cast<std::int64_t>(block.total), shared.run_name, shared.config_text},
                                path);
      },
      comm);
}

Escapers read_escapers(const std::string& path, const parallel::Communicator& comm) {
  Escapers out;
  Snapshot snapshot = read_snapshot(path, comm);
  out.particles = std::move(snapshot.particles);
  h5::QuietErrors quiet;
  h5::Handle file = h5::open_parallel(path, comm);
  const RowBlock block = even_block(static_cast<std::uint64_t>(snapshot.n_total), comm.rank(), comm.size());
  h5::read_column(file, "escape_time", out.time, block, path);
  h5::read_column(file, "escape_step", out.step, block, path);
  return out;
}

}  // namespace gravel::io
