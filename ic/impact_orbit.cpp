#include "gravel/ic/impact_orbit.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <unordered_map>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"

namespace gravel::ic {
namespace {

// The relative motion of the centres: p'' = -mu p / |p|^3.
struct Orbit {
  Vec3 p, v;
  double t = 0.0;
};

Vec3 pull(const Vec3& p, double mu) {
  const double r = p.norm();
  return -mu / (r * r * r) * p;
}

Orbit rk4(const Orbit& s, double h, double mu) {
  const Vec3 k1v = pull(s.p, mu), k1p = s.v;
  const Vec3 k2v = pull(s.p + 0.5 * h * k1p, mu), k2p = s.v + 0.5 * h * k1v;
  const Vec3 k3v = pull(s.p + 0.5 * h * k2p, mu), k3p = s.v + 0.5 * h * k2v;
  const Vec3 k4v = pull(s.p + h * k3p, mu), k4p = s.v + h * k3v;
  return {s.p + h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p),
          s.v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v), s.t + h};
}

// A step of 1e-3 of the local orbital time scale: RK4's error is then far below the tolerances here.
double orbit_step(const Orbit& s, double mu) {
  const double r = s.p.norm();
  return 1e-3 * std::min(r / s.v.norm(), std::sqrt(r * r * r / mu));
}

Mat3 turned(const Vec3& spin, double t) {
  const double w = spin.norm();
  if (w == 0.0) return Mat3::Identity();
  return Eigen::AngleAxisd(w * t, spin / w).toRotationMatrix();
}

// Whether any sphere of the impactor, its centre at p from the target's, touches one of the target's at
// time t (each body turned by its spin since the start). The target's spheres sit in a hash grid of its
// own frame; the impactor's spheres are carried into it.
class TouchTest {
 public:
  TouchTest(const RigidBody& target, const RigidBody& impactor) : target_(target), impactor_(impactor) {
    for (const double r : target.radii) largest_ = std::max(largest_, r);
    cell_ = 2.0 * largest_;
    for (std::size_t k = 0; k < target.positions.size(); ++k)
      grid_[key(cell_of(target.positions[k]))].push_back(k);
  }

  [[nodiscard]] bool touching(double t, const Vec3& p) const {
    const Mat3 to_target = turned(target_.spin, t).transpose();
    const Mat3 impactor_turn = turned(impactor_.spin, t);
    for (std::size_t j = 0; j < impactor_.positions.size(); ++j) {
      const double rj = impactor_.radii[j];
      const Vec3 q = to_target * (p + impactor_turn * impactor_.positions[j]);
      if (q.norm() > target_.bounding_radius + rj) continue;
      const std::array<std::int64_t, 3> c = cell_of(q);
      const auto reach = static_cast<std::int64_t>(std::ceil((rj + largest_) / cell_));
      for (std::int64_t a = -reach; a <= reach; ++a)
        for (std::int64_t b = -reach; b <= reach; ++b)
          for (std::int64_t d = -reach; d <= reach; ++d) {
            const auto it = grid_.find(key({c[0] + a, c[1] + b, c[2] + d}));
            if (it == grid_.end()) continue;
            for (const std::size_t k : it->second) {
              const double contact = rj + target_.radii[k];
              if ((q - target_.positions[k]).squaredNorm() < contact * contact) return true;
            }
          }
    }
    return false;
  }

 private:
  [[nodiscard]] std::array<std::int64_t, 3> cell_of(const Vec3& x) const {
    return {static_cast<std::int64_t>(std::floor(x[0] / cell_)),
            static_cast<std::int64_t>(std::floor(x[1] / cell_)),
            static_cast<std::int64_t>(std::floor(x[2] / cell_))};
  }
  static std::uint64_t key(const std::array<std::int64_t, 3>& c) {
    return (static_cast<std::uint64_t>(c[0] & 0x1fffff) << 42) |
           (static_cast<std::uint64_t>(c[1] & 0x1fffff) << 21) | static_cast<std::uint64_t>(c[2] & 0x1fffff);
  }

  const RigidBody& target_;
  const RigidBody& impactor_;
  double largest_ = 0.0, cell_ = 1.0;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid_;
};

// Back along the orbit from the contact state to the start distance (time runs backwards: the bodies
// separate). Throws if the orbit turns round first (bound, apocentre inside the start).
Orbit back_to_start(Orbit s, double start, double mu, const ImpactGoal& goal) {
  while (s.p.norm() < start) {
    const Orbit next = rk4(s, -orbit_step(s, mu), mu);
    if (next.p.norm() <= s.p.norm())
      throw ConfigError("initial.separation = " + format_double(goal.separation) +
                        ": at initial.speed = " + format_double(goal.speed) +
                        " m/s the bodies are bound and never that far apart before they meet; use a smaller "
                        "separation or a higher speed.");
    if (next.p.norm() >= start) {
      // The last step cut to land on the start distance (bisection on its length).
      double lo = 0.0, hi = next.t - s.t;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (rk4(s, mid, mu).p.norm() < start ? lo : hi) = mid;
      }
      return rk4(s, hi, mu);
    }
    s = next;
  }
  return s;
}

// Forward from the start until two spheres touch; nothing if the centres pass their closest approach first.
std::optional<Orbit> first_contact(Orbit s, const TouchTest& touch, double reach, double smallest,
                                   double mu) {
  if (touch.touching(s.t, s.p)) return s;
  while (true) {
    // Inside the bounding balls, steps of at most 5 % of the smallest sphere's radius.
    double h = orbit_step(s, mu);
    if (s.p.norm() < reach + s.v.norm() * h) h = std::min(h, 0.05 * smallest / s.v.norm());
    const Orbit next = rk4(s, h, mu);
    if (next.p.norm() < reach && touch.touching(next.t, next.p)) {
      double lo = 0.0, hi = h;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        const Orbit m = rk4(s, mid, mu);
        (touch.touching(m.t, m.p) ? hi : lo) = mid;
      }
      return rk4(s, hi, mu);
    }
    if (next.p.dot(next.v) >= 0.0) return std::nullopt;  // past the closest approach
    s = next;
  }
}

double angle_of(const Orbit& s) {
  const double c = -s.p.dot(s.v) / (s.p.norm() * s.v.norm());
  return std::acos(std::clamp(c, -1.0, 1.0));
}

// The k-th of a fixed sequence of rotations spread over all orientations (k = 0: none).
Mat3 orientation(int k) {
  if (k == 0) return Mat3::Identity();
  const double golden = 0.5 * (1.0 + std::sqrt(5.0));
  const double u = std::fmod(k / golden, 1.0), z = 1.0 - 2.0 * std::fmod(k * 0.7548776662466927, 1.0);
  const double phi = 2.0 * std::numbers::pi * u, s = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double turn = 2.0 * std::numbers::pi * std::fmod(k * 0.5698402909980532, 1.0);
  return Eigen::AngleAxisd(turn, Vec3(s * std::cos(phi), s * std::sin(phi), z)).toRotationMatrix();
}

// A body's spheres turned by `turn` about its centre of mass.
struct TurnedBody {
  std::vector<Vec3> positions;
  RigidBody body;
  TurnedBody(const RigidBody& b, const Mat3& turn) : body(b) {
    positions.reserve(b.positions.size());
    for (const Vec3& x : b.positions) positions.push_back(turn * x);
    body.positions = positions;
  }
};

// Where the bodies first touch when aimed through the nominal contact at (speed, angle).
struct Shot {
  Orbit start;
  std::optional<Orbit> met;
};

class Aim {
 public:
  Aim(const RigidBody& target, const RigidBody& impactor, const ImpactGoal& goal)
      : goal_(goal), touch_(target, impactor) {
    mu_ = goal.G * (target.mass + impactor.mass);
    reach_ = target.bounding_radius + impactor.bounding_radius;
    smallest_ = std::numeric_limits<double>::infinity();
    for (const double r : target.radii) smallest_ = std::min(smallest_, r);
    for (const double r : impactor.radii) smallest_ = std::min(smallest_, r);
  }

  [[nodiscard]] Shot shoot(double speed, double angle) const {
    const Orbit contact{reach_ * Vec3(-std::cos(angle), std::sin(angle), 0.0), Vec3(speed, 0.0, 0.0), 0.0};
    Orbit start = back_to_start(contact, goal_.separation * reach_, mu_, goal_);
    start.t = 0.0;
    return {start, first_contact(start, touch_, reach_, smallest_, mu_)};
  }

  // Corrects the aim by the miss until the contact matches the goal; nothing if it does not settle (the
  // contact jumps between spheres of the rough surfaces across the goal) or the aim is on such a jump.
  [[nodiscard]] std::optional<ImpactStart> solve() const {
    double speed = goal_.speed, angle = goal_.angle;
    for (int iteration = 1; iteration <= 12; ++iteration) {
      const Shot shot = shoot(speed, angle);
      if (!shot.met) {  // they miss: aim closer to head-on
        angle *= 0.5;
        continue;
      }
      const double got_speed = shot.met->v.norm(), got_angle = angle_of(*shot.met);
      if (std::abs(got_speed - goal_.speed) <= 1e-7 * goal_.speed &&
          std::abs(got_angle - goal_.angle) <= 1e-7) {
        if (!steady(speed, angle)) return std::nullopt;
        ImpactStart out;
        out.position = shot.start.p;
        out.velocity = shot.start.v;
        out.time_to_contact = shot.met->t;
        out.contact_distance = shot.met->p.norm();
        out.contact_speed = got_speed;
        out.contact_angle = got_angle;
        out.iterations = iteration;
        return out;
      }
      speed = std::max(speed + goal_.speed - got_speed, 1e-3 * goal_.speed);
      angle = std::clamp(angle + goal_.angle - got_angle, 0.0, 0.5 * std::numbers::pi - 1e-9);
    }
    return std::nullopt;
  }

 private:
  // The run's bodies are not quite rigid: an aim a little off (2e-3 rad) must still meet within a
  // quarter of a degree and 0.1 % of the goal, or a slightly different first touch would miss it by more.
  [[nodiscard]] bool steady(double speed, double angle) const {
    for (const double delta : {-2e-3, 2e-3}) {
      const Shot shot = shoot(speed, std::max(0.0, angle + delta));
      if (!shot.met) return false;
      if (std::abs(angle_of(*shot.met) - goal_.angle) > 0.25 * std::numbers::pi / 180.0) return false;
      if (std::abs(shot.met->v.norm() / goal_.speed - 1.0) > 1e-3) return false;
    }
    return true;
  }

  ImpactGoal goal_;
  TouchTest touch_;
  double mu_ = 0.0, reach_ = 0.0, smallest_ = 0.0;
};

}  // namespace

ImpactStart aim_impact(const RigidBody& target, const RigidBody& impactor, const ImpactGoal& goal) {
  // The piles' orientations are free: where the goal falls on a jump of the rough surfaces, turn them.
  const int attempts = target.may_turn || impactor.may_turn ? 24 : 1;
  for (int k = 0; k < attempts; ++k) {
    const Mat3 turn_t = target.may_turn ? orientation(k) : Mat3::Identity();
    const Mat3 turn_i = impactor.may_turn ? orientation(k + attempts) : Mat3::Identity();
    const TurnedBody t(target, turn_t), i(impactor, turn_i);
    if (std::optional<ImpactStart> out = Aim(t.body, i.body, goal).solve()) {
      out->target_turn = turn_t;
      out->impactor_turn = turn_i;
      return *out;
    }
  }
  throw ConfigError(
      "initial.angle = " + format_double(goal.angle * 180.0 / std::numbers::pi) +
      " degrees: no orbit makes these bodies meet at that angle and initial.speed = " +
      format_double(goal.speed) +
      " m/s within 0.25 degrees (they graze or miss, or their surfaces are too coarse for it); use "
      "a smaller angle or more spheres.");
}

}  // namespace gravel::ic
