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
  Event merge{lo, hi, hi};
  merge.spin_change = spin_energy(merged.mass, merged.radius, merged.spin) -
                      spin_energy(p.mass[lo], p.radius[lo], p.spin[lo]) -
                      spin_energy(p.mass[hi], p.radius[hi], p.spin[hi]);
  events_.push_back(merge);
}

void MergeLedger::bounce(const particles::ParticleSet& p, std::uint32_t lo, std::uint32_t hi, const Body& a,
                         const Body& b, double t, double dissipated) {
  for (const auto& [row, body] : {std::pair{lo, &a}, std::pair{hi, &b}}) {
    Event move{row, row, row == lo ? hi : lo};
    // The start the body's new path comes from, and its velocity there (the opening kick taken off).
    move.x = body->position - t * body->velocity;
    move.v = body->velocity - 0.5 * h_ * p.acceleration[row];
    move.spin_change = spin_energy(body->mass, body->radius, body->spin) -
                       spin_energy(p.mass[row], p.radius[row], p.spin[row]);
    move.dissipated = row == lo ? dissipated : 0.0;
    events_.push_back(move);
  }
}

// Bounces count as moves only among bodies that merge in the step: rows linked by the step's collisions
// into one group, and the groups with a merge in them. Elsewhere a bounce is its kinetic loss at its time.
double MergeLedger::keep_the_merging_groups(std::size_t n) {
  std::vector<std::uint32_t> parent(n);
  for (std::uint32_t i = 0; i < n; ++i) parent[i] = i;
  const auto root = [&](std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const Event& e : events_) parent[root(e.lo)] = root(e.partner);
  std::vector<std::uint8_t> merging(n, 0);
  for (const Event& e : events_)
    if (e.lo != e.hi) merging[root(e.lo)] = 1;
  double bounce_loss = 0.0;
  std::vector<Event> kept;
  for (const Event& e : events_) {
    if (merging[root(e.lo)]) {
      modified_change_ += e.spin_change;
      kept.push_back(e);
    } else {
      bounce_loss += e.dissipated;
    }
  }
  events_ = std::move(kept);
  return bounce_loss;
}

namespace {

/// Columns of a few rows (the ones a batch of merges touches), in the layout of LedgerColumns.
struct SmallColumns {
  std::vector<double> x, y, z, vx, vy, vz, dax, day, daz, mass;

  [[nodiscard]] LedgerColumns view() {
    return {x.data(),   y.data(),   z.data(),   vx.data(),   vy.data(),  vz.data(),
            dax.data(), day.data(), daz.data(), mass.data(), mass.size()};
  }
  [[nodiscard]] Vec3 position(std::size_t k) const { return {x[k], y[k], z[k]}; }
  [[nodiscard]] Vec3 velocity(std::size_t k) const { return {vx[k], vy[k], vz[k]}; }
  [[nodiscard]] Vec3 da(std::size_t k) const { return {dax[k], day[k], daz[k]}; }
};

/// The pair (rows lo and hi of `c`) as it is now, and `c` after the merge (all but the acceleration change,
/// which needs the sums). A move (lo == hi) is a pair of the body where it was (a) and nothing (b, of no
/// mass) becoming the body at x, v.
MergingPair merge_in(SmallColumns& c, std::size_t lo, std::size_t hi, const Vec3& x, const Vec3& v) {
  const bool move = lo == hi;
  const double ma = c.mass[lo], mb = move ? 0.0 : c.mass[hi], M = ma + mb, fa = ma / M, fb = mb / M;
  MergingPair pair{lo, hi, ma, mb, {}, {}, {}, {}, {}, {}};
  const Vec3 xa = c.position(lo), xb = c.position(hi), va = c.velocity(lo), vb = c.velocity(hi);
  const Vec3 X = move ? x : Vec3(fa * xa + fb * xb), V = move ? v : Vec3(fa * va + fb * vb);
  for (int d = 0; d < 3; ++d) {
    pair.xa[d] = xa[d], pair.xb[d] = xb[d], pair.X[d] = X[d];
    pair.va[d] = va[d], pair.vb[d] = vb[d], pair.V[d] = V[d];
  }
  c.x[lo] = X.x(), c.y[lo] = X.y(), c.z[lo] = X.z();
  c.vx[lo] = V.x(), c.vy[lo] = V.y(), c.vz[lo] = V.z();
  if (!move) c.mass[lo] = M, c.mass[hi] = 0.0;
  return pair;
}

}  // namespace

// Merges first..last-1, in order. The sums over the bodies that no merge of the batch touches are done in
// one pass over the columns, a tile at a time for every merge of the batch (those bodies do not change
// within the batch); the touched rows' terms are then added merge by merge, as those rows are at each.
void MergeLedger::replay(std::size_t first, std::size_t last) {
  std::vector<std::uint32_t> rows;  // the touched rows; local index = position here
  const auto local = [&](std::uint32_t r) {
    const auto it = std::find(rows.begin(), rows.end(), r);
    if (it != rows.end()) return static_cast<std::size_t>(it - rows.begin());
    rows.push_back(r);
    return rows.size() - 1;
  };
  std::vector<std::pair<std::size_t, std::size_t>> locals;
  for (std::size_t e = first; e < last; ++e) locals.emplace_back(local(events_[e].lo), local(events_[e].hi));
  SmallColumns touched;
  for (auto* c : {&touched.x, &touched.y, &touched.z, &touched.vx, &touched.vy, &touched.vz, &touched.dax,
                  &touched.day, &touched.daz, &touched.mass})
    c->resize(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::uint32_t r = rows[k];
    touched.x[k] = x_[r], touched.y[k] = y_[r], touched.z[k] = z_[r];
    touched.vx[k] = vx_[r], touched.vy[k] = vy_[r], touched.vz[k] = vz_[r];
    touched.dax[k] = dax_[r], touched.day[k] = day_[r], touched.daz[k] = daz_[r];
    touched.mass[k] = mass_[r];
  }
  // The pairs as they are at each merge (a row may merge more than once in the batch), in global rows.
  std::vector<MergingPair> pairs;
  {
    SmallColumns now = touched;
    for (std::size_t e = first; e < last; ++e) {
      const auto [lo, hi] = locals[e - first];
      MergingPair pair = merge_in(now, lo, hi, events_[e].x, events_[e].v);
      pair.lo = rows[lo], pair.hi = rows[hi];
      pairs.push_back(pair);
    }
  }
  // The untouched bodies; the touched rows weigh nothing in this pass.
  for (const std::uint32_t r : rows) mass_[r] = 0.0;
  std::vector<PairSums> sums(pairs.size());
  const auto add = [](PairSums& sum, const PairSums& part) {
    sum.potential += part.potential, sum.hessian += part.hessian;
    for (int d = 0; d < 3; ++d) sum.pull[d] += part.pull[d];
  };
  const LedgerColumns columns{x_.data(),   y_.data(),   z_.data(),   vx_.data(),   vy_.data(),  vz_.data(),
                              dax_.data(), day_.data(), daz_.data(), mass_.data(), mass_.size()};
  constexpr std::size_t kTile = 256;  // 13 columns of it stay in the first-level cache
  for (std::size_t begin = 0; begin < mass_.size(); begin += kTile) {
    const std::size_t end = std::min(begin + kTile, mass_.size());
    for (std::size_t e = 0; e < pairs.size(); ++e)
      add(sums[e], merge_sums(columns, pairs[e], G_, begin, end));
  }
  // Merge by merge: the touched rows' terms (the kernel skips the pair's own rows), then the pair's own.
  for (std::size_t e = 0; e < pairs.size(); ++e) {
    const Event& event = events_[first + e];
    const auto [lo, hi] = locals[e];
    const Vec3 da_lo = touched.da(lo), da_hi = touched.da(hi);
    MergingPair pair = merge_in(touched, lo, hi, event.x, event.v);
    add(sums[e], merge_sums(touched.view(), pair, G_, 0, rows.size()));
    const double ma = pair.ma, mb = pair.mb, M = ma + mb, fa = ma / M, fb = mb / M;
    const double others = G_ * sums[e].potential - h_ * h_ / 12.0 * G_ * sums[e].hessian;
    if (lo == hi) {  // a move: the body's own kinetic energy changes
      const Vec3 va(pair.va[0], pair.va[1], pair.va[2]), V(pair.V[0], pair.V[1], pair.V[2]);
      modified_change_ += 0.5 * ma * (V.squaredNorm() - va.squaredNorm()) + others;
    } else {
      const Vec3 r(pair.xb[0] - pair.xa[0], pair.xb[1] - pair.xa[1], pair.xb[2] - pair.xa[2]);
      const Vec3 u(pair.vb[0] - pair.va[0], pair.vb[1] - pair.va[1], pair.vb[2] - pair.va[2]);
      const double ir = 1.0 / r.norm(), mu = ma * fb;
      const double own = ma * mb * ir;  // the pair's term of -W, which the merge removes
      modified_change_ += -0.5 * mu * u.squaredNorm() + G_ * own +
                          h_ * h_ / 12.0 * G_ * ma * mb * hessian_form(u, r, ir) + others;
    }
    const Vec3 pull(sums[e].pull[0], sums[e].pull[1], sums[e].pull[2]);
    const Vec3 da = lo == hi ? Vec3(da_lo + G_ * pull) : Vec3(fa * da_lo + fb * da_hi + G_ * pull);
    touched.dax[lo] = da.x(), touched.day[lo] = da.y(), touched.daz[lo] = da.z();
  }
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::uint32_t r = rows[k];
    x_[r] = touched.x[k], y_[r] = touched.y[k], z_[r] = touched.z[k];
    vx_[r] = touched.vx[k], vy_[r] = touched.vy[k], vz_[r] = touched.vz[k];
    dax_[r] = touched.dax[k], day_[r] = touched.day[k], daz_[r] = touched.daz[k];
    mass_[r] = touched.mass[k];
  }
}

double MergeLedger::energy_taken(const particles::ParticleSet& p, std::span<const std::uint8_t> alive) {
  if (events_.empty()) return 0.0;
  const double bounce_loss = keep_the_merging_groups(mass_.size());
  constexpr std::size_t kBatch = 32;  // events per pass over the bodies
  for (std::size_t first = 0; first < events_.size(); first += kBatch)
    replay(first, std::min(first + kBatch, events_.size()));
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
  return -modified_change - kick + bounce_loss;
}

}  // namespace gravel::merge::detail
