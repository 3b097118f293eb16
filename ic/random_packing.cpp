#include "gravel/ic/random_packing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>

#include "common.hpp"
#include "gravel/core/compensated_sum.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/rng.hpp"
#include "packing_grid.hpp"

namespace gravel::ic {
namespace {

using detail::Point;

/// Final stretch of the inner configuration: gaps of >= 1e-10 contact distances, far above the rounding
/// (~1e-16 box) of any distance computation, at a cost of 3e-10 in packing fraction.
constexpr double final_stretch = 1e-10;
/// Stop when the outer and inner packing fractions are this close: jammed, nothing left to gain.
constexpr double jamming_tolerance = 1e-4;
/// Verlet skin, in mean radii: it adapts between these to the rate at which the lists go stale (a list is
/// stale once a centre has moved half the skin).
constexpr double skin_min_radii = 0.2;
constexpr double skin_start_radii = 0.8;
constexpr double skin_max_radii = 1.6;
/// Outer overlaps deeper than 20 % of the contact distance are removed by their exact depth and without
/// over-relaxation (the random start has nearly coincident centres, which would otherwise fly far).
constexpr double deep_overlap_ratio2 = 0.64;
constexpr double deep_relaxation = 1.0;
/// While the worst overlap is deep (the random start), the outer scale shrinks by at most this fraction of
/// itself per `contraction` iterations: the outer spheres stay compressed long enough to anneal the
/// random start into a dense, still random packing (the jammed packing fraction rises with this time).
constexpr double max_contraction_gap = 0.2;

/// The shape of one pair of the Verlet list (polydisperse only: equal spheres all share one). float is
/// ample for steering the iteration; the inner scale is recomputed in double.
struct PairShape {
  float weight;        // share of the separation the list's owner i moves: r_j^3 / (r_i^3 + r_j^3)
  float inv_contact2;  // 1 / (r_i + r_j)^2
};
/// A listed neighbour: its index in the upper 27 bits, the PeriodicImages code that brings it next to the
/// list's owner in the lower 5 (4 bytes: the list is the bulk of the memory traffic).
constexpr int image_bits = 5;
constexpr std::uint32_t image_mask = (1u << image_bits) - 1;

/// The iteration state. Arrays are in cell order (re-sorted at every rebuild) for locality; index_ maps
/// back to the sphere's id.
class ForceBiased {
 public:
  ForceBiased(std::vector<Point> position, std::vector<double> radius, double box, double skin_min,
              double skin_start, double skin_max)
      : box_(box),
        skin_(skin_start),
        skin_min_(skin_min),
        skin_max_(skin_max),
        images_(box),
        position_(std::move(position)),
        radius_(std::move(radius)) {
    index_.resize(position_.size());
    for (std::uint32_t i = 0; i < index_.size(); ++i) index_[i] = i;
    const auto [r_min, r_max] = std::minmax_element(radius_.begin(), radius_.end());
    r_max_ = *r_max;
    for (double r : radius_) r_mean_ += r / static_cast<double>(radius_.size());
    equal_ = *r_min == *r_max;
    equal_shape_ = PairShape{0.5f, static_cast<float>(0.25 / (r_max_ * r_max_))};
  }

  /// Re-sorts by cell and lists every pair closer than s_out (r_i + r_j) + skin.
  void rebuild(double s_out) {
    // A list that went stale within a few sweeps costs more rebuilds than its pairs: widen the skin while
    // the centres move fast (the random start), narrow it again as they settle.
    if (sweeps_ < 4)
      skin_ = std::min(2.0 * skin_, skin_max_);
    else if (sweeps_ > 20)
      skin_ = std::max(skin_ / 1.5, skin_min_);
    sweeps_ = 0;
    for (Point& p : position_)
      p = Point{detail::wrap(p.x, box_), detail::wrap(p.y, box_), detail::wrap(p.z, box_)};
    // Equal spheres: cells one reach wide, each pair found once from its forward half. Unequal: cells one
    // mean reach wide, and each sphere searches (all round) only as far as a partner its own size.
    const double max_reach = 2.0 * r_max_ * s_out + skin_;
    const double cell = equal_ ? max_reach : 2.0 * r_mean_ * s_out + skin_;
    const detail::PeriodicGrid grid(position_, box_, cell, max_reach);
    permute(grid.order());
    const auto n = static_cast<std::uint32_t>(position_.size());
    pair_.clear();
    shape_.clear();
    pair_start_.resize(n + 1);
    Point p;
    double rk = 0.0, rk3 = 0.0;
    std::uint32_t k = 0;
    auto on_point = [&](std::uint32_t point) {
      k = point;
      pair_start_[k] = static_cast<std::uint32_t>(pair_.size());
      p = position_[k];
      rk = radius_[k];
      rk3 = rk * rk * rk;
    };
    auto visit = [&](std::uint32_t l, std::uint8_t image) {
      // Polydisperse: each pair is listed once, by its larger sphere (ties: the earlier one).
      if (!equal_ && (radius_[l] > rk || (radius_[l] == rk && l < k))) return;
      const Point& s = images_.shift(image);
      const double dx = position_[l].x + s.x - p.x, dy = position_[l].y + s.y - p.y,
                   dz = position_[l].z + s.z - p.z;
      const double contact = rk + radius_[l];
      const double cutoff = s_out * contact + skin_;
      if (dx * dx + dy * dy + dz * dz >= cutoff * cutoff) return;
      pair_.push_back(l << image_bits | image);
      if (equal_) return;
      const double rl3 = radius_[l] * radius_[l] * radius_[l];
      shape_.push_back(
          PairShape{static_cast<float>(rl3 / (rk3 + rl3)), static_cast<float>(1.0 / (contact * contact))});
    };
    if (equal_)
      grid.for_each_candidate<true>(
          position_, [&](std::uint32_t) { return max_reach; }, on_point, visit);
    else
      grid.for_each_candidate<false>(
          position_, [&](std::uint32_t q) { return 2.0 * radius_[q] * s_out + skin_; }, on_point, visit);
    pair_start_[n] = static_cast<std::uint32_t>(pair_.size());
    at_rebuild_ = position_;
  }

  /// True once some centre has moved half the skin since the last rebuild (two such centres could have
  /// closed the skin between them).
  [[nodiscard]] bool list_stale() const {
    const double limit2 = 0.25 * skin_ * skin_;
    for (std::size_t i = 0; i < position_.size(); ++i) {
      const double dx = position_[i].x - at_rebuild_[i].x, dy = position_[i].y - at_rebuild_[i].y,
                   dz = position_[i].z - at_rebuild_[i].z;
      if (dx * dx + dy * dy + dz * dz > limit2) return true;
    }
    return sweeps_ > 50 && skin_ > skin_min_;  // settled: a narrower skin lists fewer pairs
  }

  /// One Gauss-Seidel sweep at outer scale s_out: each listed pair that overlaps as outer spheres is pushed
  /// apart along its line of centres by `relaxation` x its overlap (linearised, 1 - d^2 / D^2 ~ 2 h / D),
  /// shared by volume so that the smaller sphere moves more. The owner's own displacement is applied at
  /// the end of its row, which keeps the loop free of a serial dependence through its position.
  /// Returns the smallest d^2 / (r_i + r_j)^2 met (an estimate of s_in^2, measured mid-sweep).
  double sweep(double s_out, double relaxation) {
    ++sweeps_;
    return equal_ ? sweep<true>(s_out, relaxation) : sweep<false>(s_out, relaxation);
  }

  /// The largest s at which the spheres s r_i do not overlap, given that none overlaps as outer spheres
  /// outside the pair list (true while the list is fresh): exact, in double, over the listed pairs.
  [[nodiscard]] double inner_scale(double s_out) const {
    double q_min = s_out * s_out;
    const auto n = static_cast<std::uint32_t>(position_.size());
    for (std::uint32_t k = 0; k < n; ++k)
      for (std::uint32_t m = pair_start_[k]; m < pair_start_[k + 1]; ++m) {
        const std::uint32_t j = pair_[m] >> image_bits;
        const Point& s = images_.shift(static_cast<std::uint8_t>(pair_[m] & image_mask));
        const double dx = position_[j].x + s.x - position_[k].x, dy = position_[j].y + s.y - position_[k].y,
                     dz = position_[j].z + s.z - position_[k].z;
        const double contact = radius_[k] + radius_[j];
        q_min = std::min(q_min, (dx * dx + dy * dy + dz * dz) / (contact * contact));
      }
    return std::sqrt(q_min);
  }

  [[nodiscard]] const std::vector<Point>& positions() const noexcept { return position_; }
  [[nodiscard]] const std::vector<std::uint32_t>& index() const noexcept { return index_; }

 private:
  template <bool Equal>
  double sweep(double s_out, double relaxation) {
    const double inv_s2 = 1.0 / (s_out * s_out);
    const double half_relaxation = 0.5 * relaxation;
    double q_min = std::numeric_limits<double>::infinity();
    const auto n = static_cast<std::uint32_t>(position_.size());
    for (std::uint32_t k = 0; k < n; ++k) {
      const Point p = position_[k];
      double mx = 0.0, my = 0.0, mz = 0.0;
      for (std::uint32_t m = pair_start_[k]; m < pair_start_[k + 1]; ++m) {
        const PairShape& shape = Equal ? equal_shape_ : shape_[m];
        Point& q = position_[pair_[m] >> image_bits];
        const Point& s = images_.shift(static_cast<std::uint8_t>(pair_[m] & image_mask));
        const double dx = q.x + s.x - p.x, dy = q.y + s.y - p.y, dz = q.z + s.z - p.z;
        const double ratio2 = (dx * dx + dy * dy + dz * dz) * static_cast<double>(shape.inv_contact2);
        q_min = std::min(q_min, ratio2);
        const double t = ratio2 * inv_s2;  // (d / D)^2 with D the outer contact distance
        double f = half_relaxation * (1.0 - t);
        if (t < deep_overlap_ratio2) {
          const double r = std::max(std::sqrt(t), 1e-3);  // coincident centres: no direction, no push
          f = deep_relaxation * (1.0 - r) / r;
        }
        f = t < 1.0 ? f : 0.0;  // a select, not a branch: about half the listed pairs overlap
        const double fk = f * static_cast<double>(shape.weight), fj = f - fk;
        mx -= fk * dx, my -= fk * dy, mz -= fk * dz;
        q.x += fj * dx, q.y += fj * dy, q.z += fj * dz;
      }
      position_[k] = Point{p.x + mx, p.y + my, p.z + mz};
    }
    return q_min;
  }

  void permute(std::span<const std::uint32_t> order) {
    std::vector<Point> p(order.size());
    std::vector<double> r(order.size());
    std::vector<std::uint32_t> id(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
      p[k] = position_[order[k]];
      r[k] = radius_[order[k]];
      id[k] = index_[order[k]];
    }
    position_.swap(p);
    radius_.swap(r);
    index_.swap(id);
  }

  double box_;
  double skin_, skin_min_, skin_max_;
  int sweeps_ = 100;  // since the last rebuild
  double r_max_ = 0.0;
  double r_mean_ = 0.0;
  detail::PeriodicImages images_;
  std::vector<Point> position_;
  std::vector<double> radius_;
  std::vector<std::uint32_t> index_;
  std::vector<Point> at_rebuild_;
  bool equal_ = false;  // all radii equal: one shape for every pair
  PairShape equal_shape_{};
  std::vector<std::uint32_t> pair_;        // the Verlet list: owner k's neighbours are
  std::vector<std::uint32_t> pair_start_;  // pair_[pair_start_[k], pair_start_[k + 1])
  std::vector<PairShape> shape_;           // of each listed pair (polydisperse)
};

void check(const RandomPacking& p) {
  detail::require(p.n >= 0 && p.n < (std::int64_t{1} << 27), "n", "in [0, 2^27)", static_cast<double>(p.n));
  detail::require(p.packing_fraction > 0.0 && p.packing_fraction < 0.7405, "packing_fraction",
                  "in (0, 0.7405)", p.packing_fraction);
  detail::require(p.density >= 0.0 && std::isfinite(p.density), "density", ">= 0", p.density);
  detail::require(p.max_iterations >= 0, "max_iterations", ">= 0", static_cast<double>(p.max_iterations));
  detail::require(p.initial_packing_fraction > 0.0 && p.initial_packing_fraction <= 2.0,
                  "initial_packing_fraction", "in (0, 2]", p.initial_packing_fraction);
  detail::require(p.contraction >= 1.0 && std::isfinite(p.contraction), "contraction", ">= 1", p.contraction);
  detail::require(p.relaxation > 0.0 && p.relaxation < 2.0, "relaxation", "in (0, 2)", p.relaxation);
}

std::int64_t sphere_count(const RandomPacking& p) {
  if (const auto* list = std::get_if<RadiiList>(&p.radii); list && p.n == 0)
    return static_cast<std::int64_t>(list->radii.size());
  return p.n;
}

}  // namespace

PeriodicPacking random_close_packing(const RandomPacking& p, std::uint64_t seed) {
  check(p);
  const std::int64_t n = sphere_count(p);
  detail::require(n >= 2, "n", ">= 2", static_cast<double>(n));
  const std::vector<double> radii = sample_radii(p.radii, n, seed);
  const auto count = static_cast<std::size_t>(n);

  CompensatedSum volume_sum, radius_sum;
  double r_max = 0.0;
  for (double r : radii) {
    volume_sum.add(4.0 / 3.0 * constants::pi * r * r * r);
    radius_sum.add(r);
    r_max = std::max(r_max, r);
  }
  const double volume = volume_sum.value();
  const double box = std::cbrt(volume / p.initial_packing_fraction);
  // The pair search needs box >= 2 (largest outer contact + skin), the final check box >= 6 r_max.
  detail::require(box >= 6.0 * r_max, "n", "large enough for a periodic cube 6 largest radii wide",
                  static_cast<double>(n));
  const double skin_limit = 0.5 * box - 2.0 * r_max;
  const double mean_radius = radius_sum.value() / static_cast<double>(n);
  auto skin = [&](double radii) { return std::min(radii * mean_radius, skin_limit); };

  std::vector<Point> start(count);
  for (std::size_t i = 0; i < count; ++i) {
    Rng rng = Rng::stream(seed, i);
    start[i].x = rng.uniform(0.0, box);
    start[i].y = rng.uniform(0.0, box);
    start[i].z = rng.uniform(0.0, box);
  }

  // phi(s) = initial_packing_fraction s^3: the packing fraction of the spheres s r_i in the cube `box`.
  const double phi_start = p.initial_packing_fraction;
  auto phi = [&](double s) { return phi_start * s * s * s; };
  ForceBiased state(std::move(start), radii, box, skin(skin_min_radii), skin(skin_start_radii),
                    skin(skin_max_radii));
  double s_out = 1.0;
  state.rebuild(s_out);
  double s_in = 0.0;
  std::int64_t iteration = 0;
  bool reached = false;
  for (; iteration < p.max_iterations; ++iteration) {
    const double s_estimate = std::min(std::sqrt(state.sweep(s_out, p.relaxation)), s_out);
    if (state.list_stale()) state.rebuild(s_out);
    const bool jammed = phi(s_out) - phi(s_estimate) < jamming_tolerance;
    if (phi(s_estimate) >= p.packing_fraction || jammed) {
      s_in = state.inner_scale(s_out);
      reached = phi(s_in) >= p.packing_fraction * (1.0 + 1e-9);  // margin for the final stretch
      if (reached || jammed) {
        ++iteration;
        break;
      }
    }
    s_out -= std::min(s_out - s_estimate, max_contraction_gap * s_out) / p.contraction;
  }
  if (!reached) s_in = state.inner_scale(s_out);  // max_iterations, or jammed below the target
  if (!(s_in > 0.0)) throw std::logic_error("random_close_packing: coincident centres");

  // Inner spheres s_in r_i in the cube `box` -> spheres r_i in the cube box / s_in, stretched a hair. A
  // reached target is met exactly: the first sweeps overshoot a low one (0.1 asked, 0.15 after one sweep),
  // and a uniform dilation of an overlap-free packing stays overlap-free.
  PeriodicPacking out;
  double stretch = (1.0 + final_stretch) / s_in;
  if (reached) stretch = std::max(stretch, 1.0 / std::cbrt(p.packing_fraction / phi_start));
  particles::ParticleSet set = detail::make_set(whole(static_cast<std::uint64_t>(n)));
  for (int attempt = 0;; ++attempt) {
    out.box = box * stretch;
    for (std::size_t k = 0; k < count; ++k) {
      const std::uint32_t i = state.index()[k];
      const Point& q = state.positions()[k];
      set.position[i] = Vec3(detail::wrap(q.x * stretch, out.box), detail::wrap(q.y * stretch, out.box),
                             detail::wrap(q.z * stretch, out.box));
    }
    out.min_gap = detail::min_periodic_gap(set.position, radii, out.box);
    if (out.min_gap >= 0.0) break;
    if (attempt == 3) throw std::logic_error("random_close_packing: overlaps after the final stretch");
    stretch *= 1.0 + 16.0 * final_stretch;
  }
  for (std::size_t i = 0; i < count; ++i) {
    set.radius[i] = radii[i];
    set.mass[i] = p.density * 4.0 / 3.0 * constants::pi * radii[i] * radii[i] * radii[i];
  }
  out.particles = std::move(set);
  out.packing_fraction = volume / (out.box * out.box * out.box);
  out.iterations = iteration;
  out.reached_target = reached;
  return out;
}

}  // namespace gravel::ic
