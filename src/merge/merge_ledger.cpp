#include "merge_ledger.hpp"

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
  any_ = true;
  const double ma = p.mass[lo], mb = p.mass[hi], M = ma + mb, fa = ma / M, fb = mb / M;
  const Vec3 xa(x_[lo], y_[lo], z_[lo]), xb(x_[hi], y_[hi], z_[hi]);
  const Vec3 va(vx_[lo], vy_[lo], vz_[lo]), vb(vx_[hi], vy_[hi], vz_[hi]);
  const Vec3 X = fa * xa + fb * xb, V = fa * va + fb * vb;
  MergingPair pair{lo, hi, ma, mb, {}, {}, {}, {}, {}, {}};
  for (int d = 0; d < 3; ++d) {
    pair.xa[d] = xa[d], pair.xb[d] = xb[d], pair.X[d] = X[d];
    pair.va[d] = va[d], pair.vb[d] = vb[d], pair.V[d] = V[d];
  }
  const LedgerColumns columns{x_.data(),   y_.data(),   z_.data(),   vx_.data(),   vy_.data(),  vz_.data(),
                              dax_.data(), day_.data(), daz_.data(), mass_.data(), mass_.size()};
  const PairSums sums = merge_sums(columns, pair, G_);

  const Vec3 r = xb - xa, u = vb - va;
  const double ir = 1.0 / r.norm(), mu = ma * fb;
  const double kinetic = -0.5 * mu * u.squaredNorm() + spin_energy(M, merged.radius, merged.spin) -
                         spin_energy(ma, p.radius[lo], p.spin[lo]) -
                         spin_energy(mb, p.radius[hi], p.spin[hi]);
  const double own = ma * mb * ir;  // the pair's term of -W, which the merge removes
  modified_change_ += kinetic + G_ * (own + sums.potential) +
                      h_ * h_ / 12.0 * G_ * (ma * mb * hessian_form(u, r, ir) - sums.hessian);
  const Vec3 pull(sums.pull[0], sums.pull[1], sums.pull[2]);
  const Vec3 da =
      fa * Vec3(dax_[lo], day_[lo], daz_[lo]) + fb * Vec3(dax_[hi], day_[hi], daz_[hi]) + G_ * pull;
  x_[lo] = X.x(), y_[lo] = X.y(), z_[lo] = X.z();
  vx_[lo] = V.x(), vy_[lo] = V.y(), vz_[lo] = V.z();
  dax_[lo] = da.x(), day_[lo] = da.y(), daz_[lo] = da.z();
  mass_[lo] = M, mass_[hi] = 0.0;
}

double MergeLedger::energy_taken(const particles::ParticleSet& p, std::span<const std::uint8_t> alive) const {
  if (!any_) return 0.0;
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
