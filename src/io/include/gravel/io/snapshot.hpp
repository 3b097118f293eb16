// io: gravel HDF5 snapshots — one file per output, written by all ranks together with parallel HDF5 — and
// reading snapshots (or checkpoints) back as initial conditions. Knows ParticleSet columns, not physics.
//
// Layout of "snap.h5" (format "gravel-snapshot", format_version 1), all SI:
//   root datasets, one per ParticleSet column in for_each_column order, each with a string attribute `units`:
//     /id [N] uint64, /mass [N], /radius [N], /position [N,3], /velocity [N,3], /acceleration [N,3]
//     (float64), optional /spin [N,3], /spin_rate [N,3], /color [N] int32, /potential [N].
//   Rows hold rank 0's particles first, then rank 1's, ...; that order is arbitrary (it changes with the
//   rank count and the tree order): /id is the identity of a particle, never the row number.
//   root attributes: format, format_version (int), time (float64, s), step (int64), n_particles (int64),
//     config (the run's TOML text), run_name (variable-length UTF-8 strings), plus the caller's scalars.
// Beside it, "snap.xmf" (xdmf.hpp) for ParaView.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "gravel/io/xdmf.hpp"
#include "gravel/parallel/communicator.hpp"
#include "gravel/particles/particle_set.hpp"

namespace gravel::io {

inline constexpr const char* snapshot_format = "gravel-snapshot";
inline constexpr std::int64_t snapshot_format_version = 1;

struct SnapshotMeta {
  double time = 0.0;  // s
  std::int64_t step = 0;
  std::string run_name;
  std::string config_text;
  /// Extra named root attributes (float64), e.g. {"total_energy", -1.2e9}; names must not clash with the
  /// fixed attributes above.
  std::vector<std::pair<std::string, double>> scalars;
};

/// Collective and atomic: writes `path` from every rank's `local` particles (a rank may have none; all ranks
/// must carry the same optional fields) and `meta` (taken from rank 0), then the XDMF sidecar
/// xdmf_path_for(path). Returns the sidecar's description, for adding to an XdmfSeries.
XdmfGrid write_snapshot(const std::string& path, const particles::ParticleSet& local,
                        const SnapshotMeta& meta, const parallel::Communicator& comm);

/// Collective: the XDMF description of an existing snapshot or checkpoint (rank 0 reads its metadata), e.g.
/// to rebuild an XdmfSeries on restart. Only particle columns are described. Every rank gets the same
/// grid or the same IoError.
[[nodiscard]] XdmfGrid describe_snapshot(const std::string& path, const parallel::Communicator& comm);

struct Snapshot {
  particles::ParticleSet particles;  // this rank's contiguous block of rows
  SnapshotMeta meta;
  std::int64_t n_total = 0;
};

/// Collective: reads a gravel snapshot or checkpoint (or any HDF5 file with those root datasets) as initial
/// conditions. Needs /id, /mass, /radius, /position, /velocity; /acceleration is zero when absent; optional
/// fields are enabled when their datasets exist; unknown datasets are ignored. Rank r gets the r-th of
/// comm.size() contiguous, nearly equal blocks of rows (a checkpoint read on the rank count that wrote it:
/// exactly the rows each rank wrote, see read_checkpoint), and a checkpoint's checksum is verified. Every
/// rank throws the same IoError, naming the file, dataset and particle id, for a missing dataset, a wrong
/// shape or length, a non-finite value, a non-positive mass, a negative radius or a duplicate id.
[[nodiscard]] Snapshot read_snapshot(const std::string& path, const parallel::Communicator& comm);

}  // namespace gravel::io
