#include "gravel/analysis/decomposed_aggregates.hpp"

#include <algorithm>
#include <iterator>
#include <limits>

#include "gravel/domain/decomposition.hpp"
#include "gravel/domain/ghosts.hpp"

namespace gravel::analysis {
namespace {

constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();

/// The columns the analysis reads, spin zero-filled on ranks without it so that every rank carries the
/// same fields (the ghost exchange requires it).
particles::ParticleSet slim_copy(const particles::ParticleSet& p, bool spins) {
  particles::ParticleSet s;
  if (spins) s.require(particles::Field::spin);
  s.resize(p.size());
  s.id = p.id, s.mass = p.mass, s.radius = p.radius, s.position = p.position, s.velocity = p.velocity;
  if (spins && p.has(particles::Field::spin)) s.spin = p.spin;
  return s;
}

/// Labels every local row with its aggregate's label: the lowest id of the local rows linked to it here
/// (through local spheres and ghosts), then the pieces joined over all ranks through the ghosts.
std::vector<std::uint64_t> label_rows(const particles::ParticleSet& local, double gap,
                                      const parallel::Communicator& comm) {
  double r_max = 0.0;
  for (const double r : local.radius) r_max = std::max(r_max, r);
  r_max = comm.max(r_max);
  const domain::Ghosts ghosts = domain::import_ghosts(local, gap * r_max, comm, domain::Reach::spheres);
  const std::size_t n = local.size(), g = ghosts.size();
  particles::ParticleSet both = local;
  both.reserve(n + g);
  for (std::size_t k = 0; k < g; ++k) both.append(ghosts.particles(), k);
  RowGroups groups(n + g);
  link_touching(both, gap, groups);
  std::vector<std::uint64_t> lowest(n + g, kNone);  // per root: the lowest id of its local rows
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = groups.root(i);
    lowest[r] = std::min(lowest[r], local.id[i]);
  }
  std::vector<std::uint64_t> label(n);
  for (std::size_t i = 0; i < n; ++i) label[i] = lowest[groups.root(i)];
  if (comm.size() == 1) return label;

  // A ghost linked to local rows ties their label to the one its owner gave it.
  const std::vector<std::uint64_t> ghost_label = ghosts.refresh<std::uint64_t>(label, comm);
  std::vector<std::uint64_t> ties;
  for (std::size_t k = 0; k < g; ++k) {
    const std::uint64_t here = lowest[groups.root(n + k)];
    if (here != kNone && here != ghost_label[k]) ties.insert(ties.end(), {here, ghost_label[k]});
  }
  const std::vector<std::uint64_t> all = comm.all_gather_v<std::uint64_t>(ties);
  std::vector<std::uint64_t> labels(all);
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  const auto index = [&](std::uint64_t l) {
    return static_cast<std::size_t>(std::lower_bound(labels.begin(), labels.end(), l) - labels.begin());
  };
  RowGroups pieces(labels.size());  // roots are the lowest index, so the lowest label
  for (std::size_t k = 0; k + 1 < all.size(); k += 2) pieces.join(index(all[k]), index(all[k + 1]));
  for (std::uint64_t& l : label) {
    const std::size_t k = index(l);
    if (k < labels.size() && labels[k] == l) l = labels[pieces.root(k)];
  }
  return label;
}

/// This rank's part of each aggregate: its labels ascending, and for each the rows of `local` in it.
struct Parts {
  std::vector<std::uint64_t> labels;
  std::vector<std::vector<std::size_t>> rows;
};

Parts parts_of(const std::vector<std::uint64_t>& label) {
  std::vector<std::size_t> order(label.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return label[a] < label[b]; });
  Parts parts;
  for (const std::size_t i : order) {
    if (parts.labels.empty() || parts.labels.back() != label[i])
      parts.labels.push_back(label[i]), parts.rows.emplace_back();
    parts.rows.back().push_back(i);
  }
  return parts;
}

// The sums as flat doubles for the gather.
constexpr std::size_t kCentreWidth = 9, kSpreadWidth = 14;

void pack(const CentreSums& s, double* out) {
  const double head[] = {s.count, s.mass, s.volume};
  out = std::copy(std::begin(head), std::end(head), out);
  out = std::copy_n(s.moment.data(), 3, out);
  std::copy_n(s.momentum.data(), 3, out);
}

void unpack(const double* in, CentreSums& s) {
  s.count = in[0], s.mass = in[1], s.volume = in[2];
  s.moment = Vec3(in[3], in[4], in[5]);
  s.momentum = Vec3(in[6], in[7], in[8]);
}

void pack(const SpreadSums& s, double* out) {
  out = std::copy_n(s.inertia.data(), 9, out);
  out = std::copy_n(s.angular_momentum.data(), 3, out);
  out[0] = s.angular_momentum_scale, out[1] = s.bounding_radius;
}

void unpack(const double* in, SpreadSums& s) {
  std::copy_n(in, 9, s.inertia.data());
  s.angular_momentum = Vec3(in[9], in[10], in[11]);
  s.angular_momentum_scale = in[12], s.bounding_radius = in[13];
}

/// Gathers every rank's part sums (one per label of `all_labels`, which holds every rank's labels in rank
/// order) and adds those of each label in rank order: the totals, one per distinct label, ascending.
template <class Sums, std::size_t width>
std::vector<Sums> gather_sums(const std::vector<Sums>& sums, const std::vector<std::uint64_t>& all_labels,
                              const parallel::Communicator& comm) {
  std::vector<double> flat(width * sums.size());
  for (std::size_t k = 0; k < sums.size(); ++k) pack(sums[k], flat.data() + width * k);
  const std::vector<double> all = comm.all_gather_v<double>(flat);
  std::vector<std::size_t> order(all_labels.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return all_labels[a] < all_labels[b]; });
  std::vector<Sums> totals;
  for (std::size_t k = 0; k < order.size(); ++k) {
    Sums s;
    unpack(all.data() + width * order[k], s);
    if (k > 0 && all_labels[order[k]] == all_labels[order[k - 1]])
      totals.back() += s;
    else
      totals.push_back(s);
  }
  return totals;
}

}  // namespace

DecomposedAggregates find_aggregates(const particles::ParticleSet& local, double gap,
                                     const parallel::Communicator& comm) {
  DecomposedAggregates out;
  out.local = slim_copy(local, comm.any(local.has(particles::Field::spin)));
  if (comm.size() > 1) {
    const domain::Decomposition orb = domain::Decomposition::balance(out.local, {}, comm);
    domain::migrate(out.local, orb, comm);
  }
  out.label = label_rows(out.local, gap, comm);
  const Parts parts = parts_of(out.label);
  const std::vector<std::uint64_t> all_labels = comm.all_gather_v<std::uint64_t>(parts.labels);

  std::vector<CentreSums> centre(parts.labels.size());
  for (std::size_t k = 0; k < centre.size(); ++k)
    for (const std::size_t i : parts.rows[k]) centre[k].add(out.local, i);
  std::vector<std::uint64_t> labels = all_labels;  // every aggregate's, ascending
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  const std::vector<CentreSums> centres = gather_sums<CentreSums, kCentreWidth>(centre, all_labels, comm);

  std::vector<SpreadSums> spread(parts.labels.size());
  for (std::size_t k = 0; k < spread.size(); ++k) {
    const std::size_t t = static_cast<std::size_t>(
        std::lower_bound(labels.begin(), labels.end(), parts.labels[k]) - labels.begin());
    const Vec3 c = centre_of(centres[t]), v = velocity_of(centres[t]);
    for (const std::size_t i : parts.rows[k]) spread[k].add(out.local, i, c, v);
  }
  const std::vector<SpreadSums> spreads = gather_sums<SpreadSums, kSpreadWidth>(spread, all_labels, comm);

  out.aggregates.reserve(labels.size());
  for (std::size_t t = 0; t < labels.size(); ++t)
    out.aggregates.push_back(make_aggregate(labels[t], centres[t], spreads[t]));
  sort_heaviest_first(out.aggregates);
  return out;
}

}  // namespace gravel::analysis
