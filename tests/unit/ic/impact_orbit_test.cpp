// ic::aim_impact against an independent integration: two HCP rubble piles moved as rigid bodies under the
// exact gravity of every pair of their spheres (not point masses), until two spheres first overlap (every
// pair tested). The speed and angle there must be the ones asked for.
#include "gravel/ic/impact_orbit.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/ic/hcp.hpp"

namespace gravel::ic {
namespace {

constexpr double kG = 6.674e-11;

struct Pile {
  std::vector<Vec3> x;  // about the centre of mass
  std::vector<double> r, m;
  double mass = 0.0, bounding = 0.0;
  Vec3 spin = Vec3::Zero();
  [[nodiscard]] RigidBody rigid() const { return {x, r, spin, mass, bounding, true}; }
  void turn(const Mat3& rotation) {
    for (Vec3& y : x) y = rotation * y;
  }
};

Pile hcp_pile(double radius, double sphere_radius, double density) {
  HcpLattice lattice;
  lattice.radius = sphere_radius;
  lattice.density = density;
  const particles::ParticleSet p = hcp_ball(lattice, radius, Containment::centre);
  Pile pile;
  Vec3 centre = Vec3::Zero();
  for (std::size_t k = 0; k < p.size(); ++k) {
    pile.mass += p.mass[k];
    centre += p.mass[k] * p.position[k];
  }
  centre /= pile.mass;
  for (std::size_t k = 0; k < p.size(); ++k) {
    pile.x.push_back(p.position[k] - centre);
    pile.r.push_back(p.radius[k]);
    pile.m.push_back(p.mass[k]);
    pile.bounding = std::max(pile.bounding, pile.x.back().norm() + p.radius[k]);
  }
  return pile;
}

Mat3 turned(const Vec3& spin, double t) {
  const double w = spin.norm();
  return w == 0.0 ? Mat3::Identity() : Mat3(Eigen::AngleAxisd(w * t, spin / w).toRotationMatrix());
}

// The spheres of both piles at time t, the impactor's centre at p from the target's.
struct Placed {
  std::vector<Vec3> target, impactor;
};
Placed place(const Pile& t, const Pile& i, const Vec3& p, double time) {
  Placed out;
  const Mat3 rt = turned(t.spin, time), ri = turned(i.spin, time);
  for (const Vec3& x : t.x) out.target.push_back(rt * x);
  for (const Vec3& x : i.x) out.impactor.push_back(p + ri * x);
  return out;
}

// d^2 p / dt^2 from the pairwise gravity of every sphere of one pile on every sphere of the other.
Vec3 relative_acceleration(const Pile& t, const Pile& i, const Vec3& p, double time) {
  const Placed s = place(t, i, p, time);
  Vec3 force = Vec3::Zero();  // on the impactor
  for (std::size_t a = 0; a < s.target.size(); ++a)
    for (std::size_t b = 0; b < s.impactor.size(); ++b) {
      const Vec3 d = s.target[a] - s.impactor[b];
      const double r = d.norm();
      force += kG * t.m[a] * i.m[b] / (r * r * r) * d;
    }
  return force * (1.0 / i.mass + 1.0 / t.mass);
}

bool overlapping(const Pile& t, const Pile& i, const Vec3& p, double time) {
  const Placed s = place(t, i, p, time);
  for (std::size_t a = 0; a < s.target.size(); ++a)
    for (std::size_t b = 0; b < s.impactor.size(); ++b)
      if ((s.target[a] - s.impactor[b]).norm() < t.r[a] + i.r[b]) return true;
  return false;
}

struct State {
  Vec3 p, v;
  double t;
};

State rk4(const Pile& t, const Pile& i, const State& s, double h) {
  const auto acc = [&](const Vec3& p, double time) { return relative_acceleration(t, i, p, time); };
  const Vec3 k1v = acc(s.p, s.t), k1p = s.v;
  const Vec3 k2v = acc(s.p + 0.5 * h * k1p, s.t + 0.5 * h), k2p = s.v + 0.5 * h * k1v;
  const Vec3 k3v = acc(s.p + 0.5 * h * k2p, s.t + 0.5 * h), k3p = s.v + 0.5 * h * k2v;
  const Vec3 k4v = acc(s.p + h * k3p, s.t + h), k4p = s.v + h * k3v;
  return {s.p + h / 6 * (k1p + 2 * k2p + 2 * k3p + k4p), s.v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v),
          s.t + h};
}

// Integrates from the aimed start to the first overlap; the speed and angle there.
State first_overlap(const Pile& t, const Pile& i, const ImpactStart& start) {
  State s{start.position, start.velocity, 0.0};
  const double h = start.time_to_contact / 400.0;
  while (true) {
    const State next = rk4(t, i, s, h);
    if (overlapping(t, i, next.p, next.t)) {
      double lo = 0.0, hi = h;
      for (int k = 0; k < 40; ++k) {
        const double mid = 0.5 * (lo + hi);
        const State m = rk4(t, i, s, mid);
        (overlapping(t, i, m.p, m.t) ? hi : lo) = mid;
      }
      return rk4(t, i, s, hi);
    }
    if (next.t > 2.0 * start.time_to_contact) ADD_FAILURE() << "no contact within twice the predicted time";
    if (next.t > 2.0 * start.time_to_contact) return next;
    s = next;
  }
}

double angle_at(const State& s) {
  return std::acos(-s.p.dot(s.v) / (s.p.norm() * s.v.norm()));
}

struct Case {
  double speed_over_escape, angle_degrees, separation, target_period_s;
};

class AimImpact : public ::testing::TestWithParam<Case> {};

TEST_P(AimImpact, MeetsAtTheAskedSpeedAndAngleUnderTheSpheresGravity) {
  const Case c = GetParam();
  Pile target = hcp_pile(100.0, 9.0, 3000.0), impactor = hcp_pile(45.0, 8.0, 3000.0);
  if (c.target_period_s > 0)
    target.spin = 2 * std::numbers::pi / c.target_period_s * Vec3(0.3, 0.0, 1.0).normalized();
  const double v_esc =
      std::sqrt(2 * kG * (target.mass + impactor.mass) / (target.bounding + impactor.bounding));
  ImpactGoal goal;
  goal.speed = c.speed_over_escape * v_esc;
  goal.angle = c.angle_degrees * std::numbers::pi / 180.0;
  goal.separation = c.separation;
  goal.G = kG;
  const ImpactStart start = aim_impact(target.rigid(), impactor.rigid(), goal);
  target.turn(start.target_turn);  // the orientation the aim chose for the piles
  impactor.turn(start.impactor_turn);
  EXPECT_NEAR(start.position.norm(), c.separation * (target.bounding + impactor.bounding),
              1e-6 * start.position.norm());

  const State met = first_overlap(target, impactor, start);
  const double speed_error = met.v.norm() / goal.speed - 1.0;
  const double angle_error = (angle_at(met) - goal.angle) * 180.0 / std::numbers::pi;
  std::printf(
      "%zu + %zu spheres, v = %.2f v_esc, %.0f deg, from %.1f radii (start speed %.4f x the goal's): "
      "at the first overlap speed %+.2e relative, angle %+.2e deg; after %.0f s (aimed %.0f s), %d aims\n",
      target.x.size(), impactor.x.size(), c.speed_over_escape, c.angle_degrees, c.separation,
      start.velocity.norm() / goal.speed, speed_error, angle_error, met.t, start.time_to_contact,
      start.iterations);
  EXPECT_LT(std::abs(speed_error), 5e-3);  // the acceptance: 0.5 % and 0.5 degrees
  EXPECT_LT(std::abs(angle_error), 0.5);
  // The orbit bends: straight-line kinematics from the start would be this far off.
  EXPECT_GT(std::abs(start.velocity.norm() / goal.speed - 1.0), 0.02);
}

INSTANTIATE_TEST_SUITE_P(Cases, AimImpact,
                         ::testing::Values(Case{1.5, 45.0, 3.0, 0.0}, Case{1.1, 0.0, 2.0, 0.0},
                                           Case{2.0, 70.0, 3.0, 0.0}, Case{1.5, 30.0, 2.5, 4.0 * 3600.0}));

TEST(AimImpact, RefusesABoundOrbitThatNeverReachesTheStart) {
  const Pile target = hcp_pile(100.0, 9.0, 3000.0), impactor = hcp_pile(45.0, 8.0, 3000.0);
  const double v_esc =
      std::sqrt(2 * kG * (target.mass + impactor.mass) / (target.bounding + impactor.bounding));
  // At half the escape speed (of the bounding balls) the apocentre is at most 4/3 of their contact distance.
  ImpactGoal goal{0.5 * v_esc, 0.0, 3.0, kG};
  EXPECT_THROW((void)aim_impact(target.rigid(), impactor.rigid(), goal), ConfigError);
  goal.separation = 1.05;
  EXPECT_NO_THROW((void)aim_impact(target.rigid(), impactor.rigid(), goal));
}

}  // namespace
}  // namespace gravel::ic
