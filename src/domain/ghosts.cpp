#include "gravel/domain/ghosts.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>

#include "gravel/core/strings.hpp"

namespace gravel::domain {
namespace {

constexpr std::size_t kRegionDoubles = 9;  // lo (3), hi (3), margin, reach, optional fields (bit mask)

double field_mask(const particles::ParticleSet& p) {
  std::uint32_t mask = 0;
  for (auto f : p.fields()) mask |= 1u << static_cast<unsigned>(f);
  return double(mask);
}

/// Every rank's region, checked the same way on every rank (so that all ranks throw alike and none is left
/// waiting): valid margins, and the same fields on every rank with particles (the packed rows assume one
/// layout).
std::vector<ImportRegion> gather_regions(const ImportRegion& mine, const particles::ParticleSet& local,
                                         const parallel::Communicator& comm) {
  const double flat[kRegionDoubles] = {
      mine.lo.x(),      mine.lo.y(), mine.lo.z(), mine.hi.x(),
      mine.hi.y(),      mine.hi.z(), mine.margin, double(static_cast<int>(mine.reach)),
      field_mask(local)};
  const std::vector<double> all = comm.all_gather_v<double>(std::span<const double>(flat, kRegionDoubles));
  std::vector<ImportRegion> regions(static_cast<std::size_t>(comm.size()));
  int first_with_particles = -1;
  for (std::size_t r = 0; r < regions.size(); ++r) {
    const double* v = &all[r * kRegionDoubles];
    regions[r].lo = Vec3(v[0], v[1], v[2]);
    regions[r].hi = Vec3(v[3], v[4], v[5]);
    regions[r].margin = v[6];
    regions[r].reach = static_cast<Reach>(static_cast<int>(v[7]));
    if (!(regions[r].margin >= 0.0))
      throw Error("ghost import: rank " + std::to_string(r) + " asked for a margin of " +
                  format_double(regions[r].margin) + " m; it must be a non-negative length.");
    if (regions[r].empty()) continue;
    if (first_with_particles < 0) first_with_particles = int(r);
    if (v[8] != all[std::size_t(first_with_particles) * kRegionDoubles + 8])
      throw Error("ghost import: ranks " + std::to_string(first_with_particles) + " and " +
                  std::to_string(r) +
                  " carry different particle fields; require() the same fields on every rank.");
  }
  return regions;
}

/// Bytes of one particle row over all columns of p (the same for every set with p's fields).
std::size_t row_bytes(const particles::ParticleSet& p) {
  std::size_t bytes = 0;
  p.for_each_column([&](const particles::ColumnInfo&, const auto& column) { bytes += sizeof(column[0]); });
  return bytes;
}

}  // namespace

Ghosts import_ghosts(const particles::ParticleSet& local, double margin, const parallel::Communicator& comm,
                     Reach reach) {
  const auto P = static_cast<std::size_t>(comm.size());
  const auto me = static_cast<std::size_t>(comm.rank());
  Ghosts g;
  g.n_local_ = local.size();
  // A bad margin is published as it is and refused by every rank in gather_regions, not here alone.
  ImportRegion mine = import_region(local, margin >= 0.0 ? margin : 0.0, reach);
  mine.margin = margin;
  g.regions_ = gather_regions(mine, local, comm);

  // Selection, by importing rank then row. Ranks whose region cannot reach this rank's box are skipped
  // whole (may_need never rejects what needs() would accept), so the cost is O(n_local * neighbours).
  Vec3 box_lo = Vec3::Constant(std::numeric_limits<double>::infinity()), box_hi = -box_lo;
  double max_radius = 0.0;
  for (std::size_t i = 0; i < local.size(); ++i) {
    box_lo = box_lo.cwiseMin(local.position[i]);
    box_hi = box_hi.cwiseMax(local.position[i]);
    max_radius = std::max(max_radius, local.radius[i]);
  }
  g.export_counts_.assign(P, 0);
  for (std::size_t r = 0; r < P; ++r) {
    if (r == me || !may_need(g.regions_[r], box_lo, box_hi, max_radius)) continue;
    const std::size_t first = g.exported_rows_.size();
    for (std::size_t i = 0; i < local.size(); ++i)
      if (needs(g.regions_[r], local.position[i], local.radius[i])) g.exported_rows_.push_back(i);
    g.export_counts_[r] = parallel::checked_count(g.exported_rows_.size() - first, 1);
  }
  g.import_counts_ = comm.all_to_all_counts(g.export_counts_);

  // One message per rank pair: for each importing rank a block of its rows, column after column (the one
  // column list), then the origin rows. Row sizes are the same everywhere (same fields on every rank).
  const std::size_t row = row_bytes(local) + sizeof(std::uint64_t);
  std::vector<int> send_bytes(P), receive_bytes(P);
  std::vector<std::size_t> send_start(P + 1, 0), receive_start(P + 1, 0);
  for (std::size_t r = 0; r < P; ++r) {
    send_bytes[r] = parallel::checked_count(std::size_t(g.export_counts_[r]) * row, 1);
    receive_bytes[r] = parallel::checked_count(std::size_t(g.import_counts_[r]) * row, 1);
    send_start[r + 1] = send_start[r] + std::size_t(send_bytes[r]);
    receive_start[r + 1] = receive_start[r] + std::size_t(receive_bytes[r]);
  }
  std::vector<std::uint8_t> send(send_start[P]);
  std::size_t column_offset = 0;  // bytes per row of the columns already packed
  // value_of(k): the value of column c for exported row k (a reference into the column).
  const auto pack = [&](auto&& value_of) {
    using T = std::decay_t<decltype(value_of(std::size_t{0}))>;
    std::size_t k = 0;
    for (std::size_t r = 0; r < P; ++r) {
      std::uint8_t* out = send.data() + send_start[r] + std::size_t(g.export_counts_[r]) * column_offset;
      for (int n = 0; n < g.export_counts_[r]; ++n, ++k, out += sizeof(T))
        std::memcpy(static_cast<void*>(out), &value_of(k), sizeof(T));
    }
    column_offset += sizeof(T);
  };
  local.for_each_column([&](const particles::ColumnInfo&, const auto& column) {
    pack([&](std::size_t k) -> const auto& { return column[g.exported_rows_[k]]; });
  });
  pack([&](std::size_t k) -> const std::uint64_t& { return g.exported_rows_[k]; });  // the origin rows
  const std::vector<std::uint8_t> received = comm.all_to_all_v<std::uint8_t>(send, send_bytes, receive_bytes);

  // Unpack into a set with local's fields, column after column in the same order.
  for (auto f : local.fields()) g.particles_.require(f);
  const std::size_t n_ghosts = receive_start[P] / row;
  g.particles_.resize(n_ghosts);
  column_offset = 0;
  const auto unpack = [&](auto& column) {
    using T = typename std::decay_t<decltype(column)>::value_type;
    std::size_t k = 0;
    for (std::size_t r = 0; r < P; ++r) {
      const std::size_t n = std::size_t(g.import_counts_[r]);
      const std::uint8_t* in = received.data() + receive_start[r] + n * column_offset;
      std::memcpy(static_cast<void*>(column.data() + k), in, n * sizeof(T));
      k += n;
    }
    column_offset += sizeof(T);
  };
  g.particles_.for_each_column([&](const particles::ColumnInfo&, auto& column) { unpack(column); });
  g.origin_row_.resize(n_ghosts);
  unpack(g.origin_row_);
  g.origin_rank_.reserve(n_ghosts);
  for (std::size_t r = 0; r < P; ++r)
    g.origin_rank_.insert(g.origin_rank_.end(), std::size_t(g.import_counts_[r]), int(r));

  g.bytes_sent_ = send.size();
  // Logical bytes of the O(P) collectives: this rank's region and its count to every other rank.
  g.bytes_sent_fixed_ = (P - 1) * (kRegionDoubles * sizeof(double) + 2 * sizeof(int));
  return g;
}

void Ghosts::retain(std::span<const std::uint8_t> kept, const parallel::Communicator& comm) {
  check_routes(kept.size(), n_local_, comm, "retain");
  // To each owner, the positions of the kept ghosts within its group here (the ghosts are grouped by
  // origin rank, in the order of that rank's exported rows to this one).
  const auto P = static_cast<std::size_t>(comm.size());
  std::vector<std::uint32_t> positions;
  std::vector<int> kept_counts(P, 0);
  std::size_t k = 0;
  for (std::size_t r = 0; r < P; ++r)
    for (std::uint32_t j = 0; j < static_cast<std::uint32_t>(import_counts_[r]); ++j, ++k)
      if (kept[k] != 0) positions.push_back(j), ++kept_counts[r];
  const std::vector<int> export_kept = comm.all_to_all_counts(kept_counts);
  const std::vector<std::uint32_t> wanted =
      comm.all_to_all_v<std::uint32_t>(positions, kept_counts, export_kept);

  // The owner's side: each importer's group of exported rows cut to the positions it kept.
  std::vector<std::uint64_t> rows;
  rows.reserve(wanted.size());
  std::size_t group = 0, at = 0;
  for (std::size_t r = 0; r < P; ++r) {
    for (int j = 0; j < export_kept[r]; ++j) rows.push_back(exported_rows_[group + wanted[at++]]);
    group += static_cast<std::size_t>(export_counts_[r]);
  }
  exported_rows_ = std::move(rows);
  export_counts_ = export_kept;

  // This side: the layer cut to the kept ghosts (their origin ranks follow from the counts).
  std::vector<std::uint8_t> dropped(kept.size());
  std::size_t n_kept = 0;
  for (std::size_t g = 0; g < kept.size(); ++g) {
    dropped[g] = kept[g] == 0;
    if (kept[g] != 0) origin_row_[n_kept++] = origin_row_[g];
  }
  origin_row_.resize(n_kept);
  origin_rank_.clear();
  for (std::size_t r = 0; r < P; ++r)
    origin_rank_.insert(origin_rank_.end(), std::size_t(kept_counts[r]), int(r));
  particles_.erase_if(dropped);
  import_counts_ = kept_counts;
}

void Ghosts::check_routes(std::size_t n_ghost_values, std::size_t n_local_values,
                          const parallel::Communicator& comm, const char* step) const {
  if (export_counts_.size() != static_cast<std::size_t>(comm.size()))
    throw Error(std::string("ghost ") + step + " called without a ghost import on this communicator.");
  if (n_ghost_values != size() || n_local_values != n_local_)
    throw Error(std::string("ghost ") + step + ": got " + std::to_string(n_ghost_values) + " ghost and " +
                std::to_string(n_local_values) + " local values for a layer of " + std::to_string(size()) +
                " ghosts over " + std::to_string(n_local_) + " local particles.");
}

}  // namespace gravel::domain
