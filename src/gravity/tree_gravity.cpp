#include "gravel/gravity/tree_gravity.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>

#include "essential_tree.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/gravity/interaction_list.hpp"
#include "gravel/gravity/opening.hpp"
#include "gravel/parallel/gather_by_id.hpp"

namespace gravel::gravity {

namespace {

using detail::CellRef;
using detail::GroupTargets;
using detail::LeafRef;

// A cell with fewer particles than this is cheaper as particle-particle interactions than as one
// multipole evaluation (an order-4 M2P costs about as much as 5 P2P pairs).
constexpr std::uint32_t kMinCellParticles = 5;
// Work of one M2P interaction in units of one P2P pair (for the per-particle cost the domain balances).
constexpr double kCellInteractionCost = 5.0;

/// One thread's scratch space.
struct Scratch {
  GroupTargets targets;
  std::vector<LeafRef> leaves;
  std::vector<CellRef> cells;
  std::vector<std::uint32_t> stack;
};

float as_float(double x) {
  return static_cast<float>(x);
}

}  // namespace

/// A tree the walk visits: this rank's, or another rank's essential tree.
struct TreeGravity::WalkTree {
  std::span<const tree::Cell> cells;
  const double* r_open;       // per cell
  const float* multipoles;    // terms::n_gradient_coefficients per cell
  std::uint32_t source_base;  // its particles' first index in the combined source arrays
};

TreeGravity::TreeGravity(config::GravityTree params) : params_(params) {}

TreeGravity::WalkTree TreeGravity::local_walk_tree() const {
  if (tree_.empty()) return {tree_.cells(), nullptr, nullptr, 0};
  return {tree_.cells(), moments_.r_open().data(), moments_.multipoles(0), 0};
}

void TreeGravity::add_sources(std::span<const tree::Cell> cells, std::span<const Vec3> position,
                              std::span<const double> mass, std::span<const double> radius) {
  const std::size_t base = leaf_x_.size();
  for (auto* v : {&leaf_x_, &leaf_y_, &leaf_z_, &mass_, &radius_}) v->resize(base + position.size());
  const auto n_cells = static_cast<std::ptrdiff_t>(cells.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t c = 0; c < n_cells; ++c) {
    const tree::Cell& leaf = cells[c];
    if (!leaf.is_leaf() || leaf.first == detail::kNoParticles) continue;
    const Vec3 centre = leaf.box.centre();
    for (std::uint32_t j = leaf.first; j < leaf.first + leaf.count; ++j) {
      const Vec3 d = position[j] - centre;
      const std::size_t k = base + j;
      leaf_x_[k] = as_float(d.x()), leaf_y_[k] = as_float(d.y()), leaf_z_[k] = as_float(d.z());
      mass_[k] = as_float(mass[j]), radius_[k] = as_float(radius[j]);
    }
  }
}

void TreeGravity::find_groups() {
  // Groups: the largest cells with at most group_size particles; each is walked once for all its buckets.
  const auto& cells = tree_.cells();
  groups_.clear();
  if (cells.empty()) return;
  std::vector<std::uint32_t> stack = {0};
  while (!stack.empty()) {
    const std::uint32_t c = stack.back();
    stack.pop_back();
    if (cells[c].is_leaf() || cells[c].count <= static_cast<std::uint32_t>(group_size_)) {
      groups_.push_back(c);
    } else {
      stack.push_back(static_cast<std::uint32_t>(cells[c].right));
      stack.push_back(static_cast<std::uint32_t>(cells[c].left));
    }
  }
}

void TreeGravity::evaluate(particles::ParticleSet& p, bool with_potential, std::span<const WalkTree> trees) {
  const auto& kernels = detail::best_kernels();
  const auto& cells = tree_.cells();
  const int order = params_.order;
  const detail::SourceParticles sources{leaf_x_.data(), leaf_y_.data(), leaf_z_.data(), mass_.data(),
                                        radius_.data()};
  const bool record_work = p.has(particles::Field::work);
  std::uint64_t pp = 0, pc = 0;
  double list_seconds = 0.0, p2p_seconds = 0.0, m2p_seconds = 0.0;  // summed over threads
#pragma omp parallel reduction(+ : pp, pc, list_seconds, p2p_seconds, m2p_seconds)
  {
    Scratch s;
#pragma omp for schedule(dynamic, 4)
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      const auto start = std::chrono::steady_clock::now();
      const tree::Cell& group = cells[groups_[g]];
      const Vec3 centre = group.box.centre();
      // Targets exactly as the same particles appear as sources (leaf offset + position in the leaf), so
      // that a particle's pair with itself has r = 0 to the last bit.
      s.targets.reset(static_cast<int>(group.count));
      s.stack.assign(1, groups_[g]);
      while (!s.stack.empty()) {
        const tree::Cell& c = cells[s.stack.back()];
        s.stack.pop_back();
        if (!c.is_leaf()) {
          s.stack.push_back(static_cast<std::uint32_t>(c.right));
          s.stack.push_back(static_cast<std::uint32_t>(c.left));
          continue;
        }
        const Vec3 o = c.box.centre() - centre;
        const float ox = as_float(o.x()), oy = as_float(o.y()), oz = as_float(o.z());
        for (std::uint32_t j = c.first; j < c.first + c.count; ++j) {
          const std::uint32_t i = j - group.first;
          s.targets.x[i] = ox + leaf_x_[j], s.targets.y[i] = oy + leaf_y_[j],
          s.targets.z[i] = oz + leaf_z_[j];
          s.targets.radius[i] = radius_[j];
          s.targets.index[i] = static_cast<std::int32_t>(j);
        }
      }
      s.targets.pad();
      // The walk, over every tree: accept a cell's multipoles for the whole group, or open it; opened
      // leaves are P2P. (A remote cell sent without children or particles was accepted for this rank's
      // whole domain, hence for every group in it: it is a multipole whatever the test says.)
      s.leaves.clear();
      s.cells.clear();
      std::uint64_t sources_in_leaves = 0;
      for (const WalkTree& t : trees) {
        if (t.cells.empty()) continue;
        s.stack.assign(1, 0);
        while (!s.stack.empty()) {
          const std::uint32_t ci = s.stack.back();
          s.stack.pop_back();
          const tree::Cell& c = t.cells[ci];
          const bool no_particles = c.is_leaf() && c.first == detail::kNoParticles;
          if (no_particles ||
              (c.count >= kMinCellParticles && accept(c, t.r_open[ci], group.box, group.max_radius))) {
            if (c.mass > 0.0) {
              const Vec3 d = c.com - centre;
              s.cells.push_back({as_float(d.x()), as_float(d.y()), as_float(d.z()), as_float(c.mass),
                                 as_float(c.b_max),
                                 t.multipoles + std::size_t(ci) * terms::n_gradient_coefficients});
            }
          } else if (c.is_leaf()) {
            const Vec3 d = c.box.centre() - centre;
            s.leaves.push_back(
                {as_float(d.x()), as_float(d.y()), as_float(d.z()), t.source_base + c.first, c.count});
            sources_in_leaves += c.count;
          } else {
            s.stack.push_back(static_cast<std::uint32_t>(c.right));
            s.stack.push_back(static_cast<std::uint32_t>(c.left));
          }
        }
      }
      const auto listed = std::chrono::steady_clock::now();
      kernels.p2p(s.targets, sources, s.leaves, with_potential);
      const auto p2p_done = std::chrono::steady_clock::now();
      if (!s.cells.empty()) kernels.m2p(s.targets, s.cells, order, with_potential);
      const auto m2p_done = std::chrono::steady_clock::now();
      list_seconds += std::chrono::duration<double>(listed - start).count();
      p2p_seconds += std::chrono::duration<double>(p2p_done - listed).count();
      m2p_seconds += std::chrono::duration<double>(m2p_done - p2p_done).count();
      pp += sources_in_leaves * group.count;
      pc += s.cells.size() * group.count;
      const double G = params_.G;
      const double work = double(sources_in_leaves) + kCellInteractionCost * double(s.cells.size());
      for (std::uint32_t i = 0; i < group.count; ++i) {
        const std::uint32_t j = group.first + i;
        p.acceleration[j] += G * Vec3(s.targets.ax[i], s.targets.ay[i], s.targets.az[i]);
        if (with_potential) p.potential[j] = G * s.targets.phi[i];
        if (record_work) p.work[j] = work;
      }
    }
  }
  stats_.particle_interactions = pp;
  stats_.cell_interactions = pc;
  stats_.list_thread_seconds = list_seconds;
  stats_.p2p_thread_seconds = p2p_seconds;
  stats_.m2p_thread_seconds = m2p_seconds;
  stats_.isa = kernels.isa;
}

void TreeGravity::build_local_tree(particles::ParticleSet& p) {
  tree_.build(p, params_.bucket_size, moments_.storage_to_lend());
  moments_.compute(tree_, p, params_.order, params_.theta);
  stats_.build_seconds = tree_.build_seconds();
  stats_.moments_seconds = moments_.seconds();
  for (auto* v : {&leaf_x_, &leaf_y_, &leaf_z_, &mass_, &radius_}) v->clear();
  add_sources(tree_.cells(), p.position, p.mass, p.radius);
  find_groups();
}

void TreeGravity::prepare(particles::ParticleSet& p) {
  if (replicated_) return;
  build_local_tree(p);
  prepared_ = true;
  prepared_rows_ = p.rows_version();
}

void TreeGravity::add_accelerations(particles::ParticleSet& p, const parallel::Communicator& comm,
                                    bool with_potential) {
  if (replicated_) {
    add_replicated(p, comm, with_potential);
    return;
  }
  const bool still_prepared = prepared_ && p.rows_version() == prepared_rows_ &&
                              (tree_.empty() ? p.size() == 0 : tree_.root().count == p.size());
  if (!still_prepared) build_local_tree(p);
  prepared_ = false;
  Stopwatch clock;
  std::vector<WalkTree> trees;
  trees.push_back(local_walk_tree());

  std::vector<detail::RemoteTree> remote;
  stats_.exchange_seconds = 0.0;
  stats_.bytes_sent = 0;
  if (comm.size() > 1) {
    Stopwatch exchange;
    // Every rank's domain, then to each the part of this tree it needs (the one opening criterion).
    detail::Domain mine;
    if (!tree_.empty()) mine = {tree_.root().box, tree_.root().max_radius, p.size()};
    std::vector<double> packed = {mine.box.lo.x(), mine.box.lo.y(), mine.box.lo.z(), mine.box.hi.x(),
                                  mine.box.hi.y(), mine.box.hi.z(), mine.max_radius, double(mine.count)};
    const std::vector<double> all = comm.all_gather_v<double>(packed);
    std::vector<std::vector<char>> send(static_cast<std::size_t>(comm.size()));
    for (int r = 0; r < comm.size(); ++r) {
      if (r == comm.rank()) continue;
      const double* d = &all[8 * static_cast<std::size_t>(r)];
      detail::Domain theirs{
          {Vec3(d[0], d[1], d[2]), Vec3(d[3], d[4], d[5])}, d[6], static_cast<std::uint64_t>(d[7])};
      detail::pack_essential_tree(tree_, moments_, p, theirs, kMinCellParticles, send[r]);
      stats_.bytes_sent += send[r].size();
    }
    std::vector<int> counts;
    const std::vector<char> received = comm.all_to_all_v(send, &counts);
    std::size_t at = 0;
    for (int r = 0; r < comm.size(); ++r) {
      if (counts[r] > 0)
        remote.push_back(detail::unpack_essential_tree({received.data() + at, std::size_t(counts[r])}));
      at += static_cast<std::size_t>(counts[r]);
    }
    for (const auto& t : remote) {
      const auto base = static_cast<std::uint32_t>(leaf_x_.size());
      add_sources(t.cells, t.position, t.mass, t.radius);
      trees.push_back({t.cells, t.r_open.data(), t.multipoles.data(), base});
    }
    stats_.exchange_seconds = exchange.seconds();
  }
  evaluate(p, with_potential, trees);
  stats_.walk_seconds = clock.seconds() - stats_.exchange_seconds;
  stats_.tree_bytes =
      tree_.bytes() + moments_.bytes() + (leaf_x_.capacity() * 5 + groups_.capacity()) * sizeof(float);
  stats_.depth = tree_.depth();
}

void TreeGravity::add_replicated(particles::ParticleSet& p, const parallel::Communicator& comm,
                                 bool with_potential) {
  Stopwatch exchange;
  const std::size_t n = p.size();
  std::vector<double> mine(5 * n);  // x, y, z, mass, radius
  for (std::size_t i = 0; i < n; ++i) {
    const double row[5] = {p.position[i].x(), p.position[i].y(), p.position[i].z(), p.mass[i], p.radius[i]};
    std::copy(row, row + 5, mine.begin() + static_cast<std::ptrdiff_t>(5 * i));
  }
  // In id order, which no rank count changes: the tree, its moments and every walk are then the same.
  const parallel::RowsById rows = parallel::all_gather_by_id(p.id, mine, 5, comm);
  stats_.exchange_seconds = exchange.seconds();
  stats_.bytes_sent = comm.size() > 1 ? n * (5 * sizeof(double) + sizeof(std::uint64_t)) : 0;

  particles::ParticleSet& all = everyone_;
  all.resize(0);
  if (with_potential) all.require(particles::Field::potential);
  if (p.has(particles::Field::work)) all.require(particles::Field::work);
  all.resize(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const double* v = rows.row(k);
    all.id[k] = rows.ids[k];
    all.position[k] = Vec3(v[0], v[1], v[2]);
    all.mass[k] = v[3];
    all.radius[k] = v[4];
    all.acceleration[k].setZero();
  }
  const std::vector<std::uint64_t> sorted_ids = all.id;  // before the tree reorders them
  build_local_tree(all);
  Stopwatch clock;
  const WalkTree whole = local_walk_tree();
  evaluate(all, with_potential, std::span(&whole, 1));

  // Back to the local particles, found by id (all is in tree order: its row of sorted row s is row_of[s]).
  const auto& original = tree_.original_index();
  std::vector<std::uint32_t> row_of(original.size());
  for (std::uint32_t r = 0; r < original.size(); ++r) row_of[original[r]] = r;
  for (std::size_t i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(std::lower_bound(sorted_ids.begin(), sorted_ids.end(), p.id[i]) -
                                            sorted_ids.begin());
    const std::uint32_t r = row_of[s];
    p.acceleration[i] += all.acceleration[r];
    if (with_potential) p.potential[i] = all.potential[r];
    if (p.has(particles::Field::work)) p.work[i] = all.work[r];
  }
  stats_.walk_seconds = clock.seconds();
  stats_.tree_bytes =
      tree_.bytes() + moments_.bytes() + (leaf_x_.capacity() * 5 + groups_.capacity()) * sizeof(float);
  stats_.depth = tree_.depth();
}

}  // namespace gravel::gravity
