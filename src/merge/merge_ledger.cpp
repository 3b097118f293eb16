#include "merge_ledger.hpp"

#include <algorithm>

#include "merge_ledger_kernel.hpp"

namespace gravel::merge::detail {
namespace {

/// The pair term of v.U''.v for U = -G m_i m_j / r is -G m_i m_j q(u, r), with u the relative velocity,
/// r the separation and inv = 1 / |r|.
double hessian_form(const Vec3& u, const Vec3& r, double inv) {
  const double ur = u.dot(r) * inv;
  return (3.0 * ur * ur - u.squaredNorm()) * inv * inv * inv;
}

double spin_energy(double m, double R, const Vec3& w) {
  return 0.2 * m * R * R * w.squaredNorm();
}

}  // namespace

MergeLedger::MergeLedger(const particles::ParticleSet& p, double dt, double G) : h_(dt), G_(G) {
  const std::size_t n = p.size();
  for (auto* c : {&x_, &y_, &z_, &vx_, &vy_, &vz_, &dax_, &day_, &daz_, &mass_}) c->assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 v = p.velocity[i] - 0.5 * dt * p.acceleration[i];
    x_[i] = p.position[i].x(), y_[i] = p.position[i].y(), z_[i] = p.position[i].z();
    vx_[i] = v.x(), vy_[i] = v.y(), vz_[i] = v.z();
    mass_[i] = p.mass[i];
    force_before_ += p.mass[i] * p.acceleration[i].squaredNorm();
  }
}

void MergeLedger::merge(const particles::ParticleSet& p, std::uint32_t lo, std::uint32_t hi,
                        const Body& merged) {
  // The merged body's spin is the one it ends the step with (the orbital part at the mid-step velocities).
  modified_change_ += spin_energy(merged.mass, merged.radius, merged.spin) -
                      spin_energy(p.mass[lo], p.radius[lo], p.spin[lo]) -
                      spin_energy(p.mass[hi], p.radius[hi], p.spin[hi]);
  merges_.push_back({lo, hi});
}

namespace {

/// A body's state in the replay of a batch of merges.
struct RowState {
  std::uint32_t row;
  Vec3 x, v, da;
  double mass;
};

}  // namespace

// Merges first..last-1, in order. The sums over the bodies no merge of the batch touches are done in one
// pass over the columns, a tile at a time for every merge of the batch (the bodies' states do not change
// within the batch: only the merging rows' do); the merging rows' own terms are then added in order.
void MergeLedger::replay(std::size_t first, std::size_t last) {
  std::vector<RowState> rows;  // the rows the batch's merges touch, as they are before it
  const auto find = [&](std::vector<RowState>& in, std::uint32_t r) -> RowState& {
    for (RowState& s : in)
      if (s.row == r) return s;
    return in.front();  // not reached: every row looked up was added first
  };
  for (std::size_t e = first; e < last; ++e)
    for (const std::uint32_t r : {merges_[e].lo, merges_[e].hi}) {
      bool seen = false;
      for (const RowState& s : rows) seen = seen || s.row == r;
      if (!seen)
        rows.push_back({r, Vec3(x_[r], y_[r], z_[r]), Vec3(vx_[r], vy_[r], vz_[r]),
                        Vec3(dax_[r], day_[r], daz_[r]), mass_[r]});
    }
  // The pairs as they are at each merge (a row may merge more than once in the batch).
  std::vector<MergingPair> pairs;
  {
    std::vector<RowState> now = rows;
    for (std::size_t e = first; e < last; ++e) {
      RowState &a = find(now, merges_[e].lo), &b = find(now, merges_[e].hi);
      MergingPair pair{a.row, b.row, a.mass, b.mass, {}, {}, {}, {}, {}, {}};
      const double M = a.mass + b.mass, fa = a.mass / M, fb = b.mass / M;
      const Vec3 X = fa * a.x + fb * b.x, V = fa * a.v + fb * b.v;
      for (int d = 0; d < 3; ++d) {
        pair.xa[d] = a.x[d], pair.xb[d] = b.x[d], pair.X[d] = X[d];
        pair.va[d] = a.v[d], pair.vb[d] = b.v[d], pair.V[d] = V[d];
      }
      pairs.push_back(pair);
      a.x = X, a.v = V, a.mass = M, b.mass = 0.0;
    }
  }
  // The other bodies: the merging rows weigh nothing in this pass.
  for (const RowState& s : rows) mass_[s.row] = 0.0;
  std::vector<PairSums> sums(pairs.size());
  const LedgerColumns columns{x_.data(),   y_.data(),   z_.data(),   vx_.data(),   vy_.data(),  vz_.data(),
                              dax_.data(), day_.data(), daz_.data(), mass_.data(), mass_.size()};
  constexpr std::size_t kTile = 256;  // 13 columns of it stay in the first-level cache
  for (std::size_t begin = 0; begin < mass_.size(); begin += kTile) {
    const std::size_t end = std::min(begin + kTile, mass_.size());
    for (std::size_t e = 0; e < pairs.size(); ++e) {
      const PairSums part = merge_sums(columns, pairs[e], G_, begin, end);
      sums[e].potential += part.potential, sums[e].hessian += part.hessian;
      for (int d = 0; d < 3; ++d) sums[e].pull[d] += part.pull[d];
    }
  }
  // In order: each merge with the merging rows as they are then, and its own terms.
  for (std::size_t e = 0; e < pairs.size(); ++e) {
    const MergingPair& pair = pairs[e];
    const double ma = pair.ma, mb = pair.mb, M = ma + mb, fa = ma / M, fb = mb / M;
    const Vec3 xa(pair.xa[0], pair.xa[1], pair.xa[2]), xb(pair.xb[0], pair.xb[1], pair.xb[2]);
    const Vec3 va(pair.va[0], pair.va[1], pair.va[2]), vb(pair.vb[0], pair.vb[1], pair.vb[2]);
    const Vec3 X(pair.X[0], pair.X[1], pair.X[2]), V(pair.V[0], pair.V[1], pair.V[2]);
    double potential = sums[e].potential, hessian = sums[e].hessian;
    Vec3 pull(sums[e].pull[0], sums[e].pull[1], sums[e].pull[2]);
    for (RowState& k : rows) {
      if (k.row == pair.lo || k.row == pair.hi || !(k.mass > 0.0)) continue;
      const Vec3 ra = k.x - xa, rb = k.x - xb, rm = k.x - X;
      const double ia = 1.0 / ra.norm(), ib = 1.0 / rb.norm(), im = 1.0 / rm.norm();
      potential += k.mass * (ma * ia + mb * ib - M * im);
      hessian += k.mass * (M * hessian_form(k.v - V, rm, im) - ma * hessian_form(k.v - va, ra, ia) -
                           mb * hessian_form(k.v - vb, rb, ib));
      const Vec3 ga = (ia * ia * ia) * ra, gb = (ib * ib * ib) * rb, gm = (im * im * im) * rm;
      k.da += G_ * (ma * ga + mb * gb - M * gm);
      pull += k.mass * (gm - fa * ga - fb * gb);
    }
    const Vec3 r = xb - xa, u = vb - va;
    const double ir = 1.0 / r.norm(), mu = ma * fb;
    const double own = ma * mb * ir;  // the pair's term of -W, which the merge removes
    modified_change_ += -0.5 * mu * u.squaredNorm() + G_ * (own + potential) +
                        h_ * h_ / 12.0 * G_ * (ma * mb * hessian_form(u, r, ir) - hessian);
    RowState &a = find(rows, pair.lo), &b = find(rows, pair.hi);
    a.da = fa * a.da + fb * b.da + G_ * pull;
    a.x = X, a.v = V, a.mass = M, b.mass = 0.0;
  }
  for (const RowState& s : rows) {
    x_[s.row] = s.x.x(), y_[s.row] = s.x.y(), z_[s.row] = s.x.z();
    vx_[s.row] = s.v.x(), vy_[s.row] = s.v.y(), vz_[s.row] = s.v.z();
    dax_[s.row] = s.da.x(), day_[s.row] = s.da.y(), daz_[s.row] = s.da.z();
    mass_[s.row] = s.mass;
  }
}

double MergeLedger::energy_taken(const particles::ParticleSet& p, std::span<const std::uint8_t> alive) {
  if (merges_.empty()) return 0.0;
  constexpr std::size_t kBatch = 32;  // merges per pass over the bodies
  for (std::size_t first = 0; first < merges_.size(); first += kBatch)
    replay(first, std::min(first + kBatch, merges_.size()));
  // The modified energy's force term, and the energy the opening kick put in by missing da (the state at
  // the end of the step, to second order in h, less the one of the merged configuration's step).
  double force_after = 0.0, kick = 0.0;
  for (std::size_t j = 0; j < mass_.size(); ++j) {
    if (!alive[j]) continue;
    const Vec3 da(dax_[j], day_[j], daz_[j]);
    const Vec3 a = p.acceleration[j] + da;
    force_after += p.mass[j] * a.squaredNorm();
    kick += p.mass[j] * (-0.5 * h_ * p.velocity[j].dot(da) + 0.25 * h_ * h_ * a.dot(da) -
                         0.125 * h_ * h_ * da.squaredNorm());
  }
  const double modified_change = modified_change_ - h_ * h_ / 24.0 * (force_after - force_before_);
  return -modified_change - kick;
}

}  // namespace gravel::merge::detail
