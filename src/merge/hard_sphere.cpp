#include "gravel/merge/hard_sphere.hpp"

#include <cmath>
#include <limits>

namespace gravel::merge {

double time_of_impact(const Vec3& r, const Vec3& v, double reach) {
  const double rv = r.dot(v);
  const double c = r.squaredNorm() - reach * reach;
  if (c <= 0.0) return rv < 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  const double vv = v.squaredNorm();
  if (!(rv < 0.0) || !(vv > 0.0)) return std::numeric_limits<double>::infinity();
  const double discriminant = rv * rv - vv * c;
  if (discriminant < 0.0) return std::numeric_limits<double>::infinity();
  // The smaller root, written so that it does not cancel: (-rv - sqrt(d)) / vv = c / (-rv + sqrt(d)).
  return c / (-rv + std::sqrt(discriminant));
}

void bounce(Body& a, Body& b, const Restitution& e) {
  const Vec3 n = (b.position - a.position).normalized();
  const double m = a.mass + b.mass;
  const double mu = a.mass * b.mass / m;
  // Relative velocity of the contact points: b's minus a's.
  const Vec3 u = (b.velocity - b.radius * b.spin.cross(n)) - (a.velocity + a.radius * a.spin.cross(n));
  const Vec3 u_n = u.dot(n) * n;
  const Vec3 u_t = u - u_n;
  constexpr double beta = 2.0 / 7.0;  // 1 / (1 + mu R^2 / I_reduced) for uniform spheres
  const double eps_n = std::abs(u.dot(n)) < e.elastic_below ? 1.0 : e.eps_n;
  const Vec3 p = (1.0 + eps_n) * u_n + beta * (1.0 - e.eps_t) * u_t;
  const Vec3 q = mu * beta * (1.0 - e.eps_t) * n.cross(u);
  a.velocity += (b.mass / m) * p;
  b.velocity -= (a.mass / m) * p;
  a.spin += q / (0.4 * a.mass * a.radius);
  b.spin += q / (0.4 * b.mass * b.radius);
}

Decision decide(const Body& a, const Body& b, const OutcomeRule& rule, double G) {
  Decision d;
  const double speed2 = (b.velocity - a.velocity).squaredNorm();
  const double escape2 = 2.0 * G * (a.mass + b.mass) / (a.radius + b.radius);
  d.speed = std::sqrt(speed2);
  d.escape_speed = std::sqrt(escape2);
  if (!rule.merge) return d;
  d.outcome = Outcome::merge;
  if (!rule.bounce) return d;  // merge only: always
  const double limit2 = rule.merge_limit >= 0.0 ? rule.merge_limit * rule.merge_limit * escape2
                                                : rule.merge_limit * rule.merge_limit;
  d.too_fast = speed2 > limit2;
  if (!d.too_fast && rule.spin_check) {
    const Body merged = merge_pair(a, b, rule.density);
    const double r3 = merged.radius * merged.radius * merged.radius;
    d.spins_too_fast = merged.spin.squaredNorm() > G * merged.mass / r3;
  }
  if (d.too_fast || d.spins_too_fast) d.outcome = Outcome::bounce;
  return d;
}

double kinetic_energy(const Body& b) {
  return 0.5 * b.mass * b.velocity.squaredNorm() + 0.2 * b.mass * b.radius * b.radius * b.spin.squaredNorm();
}

}  // namespace gravel::merge
