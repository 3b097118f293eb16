#include "gravel/domain/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "gravel/core/error.hpp"

namespace gravel::domain {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kSamplesPerRank = 32;  // per node and round: the bracket shrinks ~P*32-fold each round

/// One node being split at the current level, as seen by this rank: its keys still inside the bracket
/// [lo, hi) where the split must lie, with their work.
struct Pending {
  int node;
  std::vector<SplitKey> keys;
  std::vector<double> weight;
  SplitKey lo{-kInf, 0}, hi{kInf, 0};
  double work_below_lo = 0.0;  // global work of keys below lo
  double work_below_hi = 0.0;  // global work of keys below hi
  double target = 0.0;         // global work that should end up left of the split
  bool done = false;
};

/// The node splitting ranks [first, last) in two halves (the larger half right for odd counts).
OrbNode bisection(int first, int last) {
  OrbNode n;
  n.first = first;
  n.last = last;
  n.mid = first + (last - first) / 2;
  return n;
}

}  // namespace

Decomposition::Decomposition(int ranks) : ranks_(ranks) {}

Decomposition Decomposition::balance(const particles::ParticleSet& p, std::span<const double> work,
                                     const parallel::Communicator& comm) {
  Decomposition d(comm.size());
  if (comm.size() == 1) return d;
  const std::size_t n = p.size();
  const auto weight = [&](std::size_t i) { return work.empty() ? 1.0 : work[i]; };

  // node_of[i]: the node whose split decides particle i next (-1 once its side is a single rank).
  std::vector<int> node_of(n, 0);
  d.nodes_.push_back(bisection(0, comm.size()));
  std::vector<int> level = {0};
  while (!level.empty()) {
    const std::size_t K = level.size();
    std::vector<int> slot(d.nodes_.size(), -1);
    for (std::size_t k = 0; k < K; ++k) slot[level[k]] = static_cast<int>(k);

    // Bounding box and total work of each node's particles, over all ranks.
    std::vector<double> lo(3 * K, kInf), hi(3 * K, -kInf), total(K, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      if (node_of[i] < 0) continue;
      const int k = slot[node_of[i]];
      for (int a = 0; a < 3; ++a) {
        lo[3 * k + a] = std::min(lo[3 * k + a], p.position[i][a]);
        hi[3 * k + a] = std::max(hi[3 * k + a], p.position[i][a]);
      }
      total[k] += weight(i);
    }
    for (double& x : lo) x = -x;  // one max-reduction for both ends of the boxes
    comm.max_in_place<double>(lo);
    for (double& x : lo) x = -x;
    comm.max_in_place<double>(hi);
    comm.sum_in_place<double>(total);

    std::vector<Pending> pend(K);
    for (std::size_t k = 0; k < K; ++k) {
      OrbNode& node = d.nodes_[level[k]];
      node.axis = 0;
      for (int a = 1; a < 3; ++a)
        if (hi[3 * k + a] - lo[3 * k + a] > hi[3 * k + node.axis] - lo[3 * k + node.axis]) node.axis = a;
      pend[k].node = level[k];
      pend[k].target = total[k] * double(node.mid - node.first) / double(node.last - node.first);
      pend[k].work_below_hi = total[k];
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (node_of[i] < 0) continue;
      Pending& q = pend[slot[node_of[i]]];
      q.keys.push_back({p.position[i][d.nodes_[q.node].axis], p.id[i]});
      q.weight.push_back(weight(i));
    }

    // Weighted selection of each node's split key, without sorting: every round, candidate pivots sampled
    // on all ranks cut the bracket [lo, hi) into bins; a histogram of work (and counts) per bin over all
    // ranks says which bin holds the target; only the keys in that bin stay. Done when a bin holds at most
    // one key.
    for (int round = 0; round < 64; ++round) {
      std::vector<int> sample_node;
      std::vector<double> sample_coordinate;
      std::vector<std::uint64_t> sample_id;
      for (std::size_t k = 0; k < K; ++k) {
        const Pending& q = pend[k];
        if (q.done || q.keys.empty()) continue;
        // Deterministic, spread over the (unsorted) keys: every stride-th one.
        const std::size_t stride = std::max<std::size_t>(1, q.keys.size() / kSamplesPerRank);
        for (std::size_t j = stride / 2; j < q.keys.size(); j += stride) {
          sample_node.push_back(static_cast<int>(k));
          sample_coordinate.push_back(q.keys[j].coordinate);
          sample_id.push_back(q.keys[j].id);
        }
      }
      const auto all_node = comm.all_gather_v<int>(sample_node);
      const auto all_coordinate = comm.all_gather_v<double>(sample_coordinate);
      const auto all_id = comm.all_gather_v<std::uint64_t>(sample_id);
      std::vector<std::vector<SplitKey>> pivots(K);
      for (std::size_t s = 0; s < all_node.size(); ++s)
        pivots[all_node[s]].push_back({all_coordinate[s], all_id[s]});
      // Bins per node: (lo, p0), [p0, p1), ..., [p_last, hi): work and count in each, over all ranks.
      std::vector<double> histogram;  // per node: (pivots + 1) work entries, then as many counts
      std::vector<std::size_t> offset(K + 1, 0);
      for (std::size_t k = 0; k < K; ++k) {
        auto& v = pivots[k];
        std::sort(v.begin(), v.end());
        v.erase(std::unique(v.begin(), v.end(), [](auto& a, auto& b) { return !(a < b) && !(b < a); }),
                v.end());
        offset[k + 1] = offset[k] + 2 * (v.size() + 1);
      }
      histogram.assign(offset[K], 0.0);
      for (std::size_t k = 0; k < K; ++k) {
        const Pending& q = pend[k];
        if (q.done) continue;
        const std::size_t bins = pivots[k].size() + 1;
        for (std::size_t j = 0; j < q.keys.size(); ++j) {
          const auto bin = static_cast<std::size_t>(
              std::upper_bound(pivots[k].begin(), pivots[k].end(), q.keys[j]) - pivots[k].begin());
          histogram[offset[k] + bin] += q.weight[j];
          histogram[offset[k] + bins + bin] += 1.0;
        }
      }
      comm.sum_in_place<double>(histogram);
      bool any_active = false;
      for (std::size_t k = 0; k < K; ++k) {
        Pending& q = pend[k];
        if (q.done) continue;
        const std::size_t bins = pivots[k].size() + 1;
        // The bin where the running work first exceeds the target.
        double below = q.work_below_lo;
        std::size_t bin = 0;
        while (bin + 1 < bins && below + histogram[offset[k] + bin] <= q.target)
          below += histogram[offset[k] + bin++];
        const SplitKey new_lo = bin == 0 ? q.lo : pivots[k][bin - 1];
        const SplitKey new_hi = bin + 1 == bins ? q.hi : pivots[k][bin];
        const double count = histogram[offset[k] + bins + bin];
        q.work_below_hi = below + histogram[offset[k] + bin];
        q.work_below_lo = below;
        q.lo = new_lo, q.hi = new_hi;
        // Keep the keys in the chosen bin only.
        std::size_t kept = 0;
        for (std::size_t j = 0; j < q.keys.size(); ++j) {
          const bool inside =
              (bin == 0 ? true : !(q.keys[j] < q.lo)) && (bin + 1 == bins ? true : q.keys[j] < q.hi);
          if (inside) q.keys[kept] = q.keys[j], q.weight[kept] = q.weight[j], ++kept;
        }
        q.keys.resize(kept);
        q.weight.resize(kept);
        if (count <= 1.0 || pivots[k].empty()) q.done = true;
        any_active = any_active || !q.done;
      }
      if (!any_active) break;
    }

    // The split. The final bin [lo, hi) holds at most one key (with that key's work); splitting at lo sends
    // it right, splitting just above it sends it left: whichever leaves the left side closer to its target.
    std::vector<int> next;
    for (std::size_t k = 0; k < K; ++k) {
      Pending& q = pend[k];
      OrbNode& node = d.nodes_[q.node];
      // The bin's one key, wherever it lives: the smallest key above lo over all ranks (a min-reduction).
      SplitKey inside{kInf, 0};
      for (const auto& key : q.keys)
        if (key < inside) inside = key;
      const double c_min = comm.min(inside.coordinate);
      const std::uint64_t id_min =
          comm.min(inside.coordinate == c_min ? inside.id : std::numeric_limits<std::uint64_t>::max());
      const SplitKey only{c_min, id_min};
      // The key just above `only` in the order is (coordinate, id + 1).
      const SplitKey after = only.coordinate == kInf ? q.hi : SplitKey{only.coordinate, only.id + 1};
      node.key = (q.target - q.work_below_lo <= q.work_below_hi - q.target) ? q.lo : after;
      if (q.lo.coordinate == -kInf && node.key.coordinate == -kInf && q.work_below_hi == 0.0)
        node.key = {kInf, 0};
      // Children are appended to nodes_, which may move it: work on copies of the ranges.
      const int first = node.first, mid = node.mid, last = node.last;
      if (mid - first >= 2) {
        const int child = static_cast<int>(d.nodes_.size());
        d.nodes_.push_back(bisection(first, mid));
        d.nodes_[q.node].left = child;
        next.push_back(child);
      }
      if (last - mid >= 2) {
        const int child = static_cast<int>(d.nodes_.size());
        d.nodes_.push_back(bisection(mid, last));
        d.nodes_[q.node].right = child;
        next.push_back(child);
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (node_of[i] < 0) continue;
      const OrbNode& node = d.nodes_[node_of[i]];
      const bool left = SplitKey{p.position[i][node.axis], p.id[i]} < node.key;
      node_of[i] = left ? node.left : node.right;
    }
    level = std::move(next);
  }
  return d;
}

int Decomposition::owner(const Vec3& x, std::uint64_t id) const {
  if (ranks_ == 1 || nodes_.empty()) return 0;
  int k = 0;
  for (;;) {
    const OrbNode& node = nodes_[k];
    const bool left = SplitKey{x[node.axis], id} < node.key;
    const int child = left ? node.left : node.right;
    if (child < 0) return left ? node.first : node.mid;
    k = child;
  }
}

std::vector<double> Decomposition::serialise() const {
  std::vector<double> out;
  for (const auto& n : nodes_) {
    // The id is split in two 32-bit halves: a double holds each exactly.
    out.insert(out.end(),
               {double(n.first), double(n.mid), double(n.last), double(n.axis), n.key.coordinate,
                double(n.key.id >> 32), double(n.key.id & 0xffffffffULL), double(n.left), double(n.right)});
  }
  return out;
}

Decomposition Decomposition::deserialise(std::span<const double> data, int ranks) {
  Decomposition d(ranks);
  if (data.size() % 9 != 0) throw Error("domain decomposition data has a wrong length.");
  for (std::size_t k = 0; k < data.size(); k += 9) {
    OrbNode n;
    n.first = int(data[k]), n.mid = int(data[k + 1]), n.last = int(data[k + 2]), n.axis = int(data[k + 3]);
    n.key = {data[k + 4], (std::uint64_t(data[k + 5]) << 32) | std::uint64_t(data[k + 6])};
    n.left = int(data[k + 7]), n.right = int(data[k + 8]);
    d.nodes_.push_back(n);
  }
  return d;
}

}  // namespace gravel::domain
