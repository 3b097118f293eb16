#include "gravel/contact/boundaries.hpp"

#include <algorithm>
#include <map>

namespace gravel::contact {
namespace {

Vec3 vec(const double (&v)[3]) {
  return Vec3(v[0], v[1], v[2]);
}

}  // namespace

Boundaries::Boundaries(std::vector<config::Wall> walls, std::vector<config::FixedSphere> fixed)
    : walls_(std::move(walls)), fixed_(std::move(fixed)) {}

void Boundaries::rebuild(const Bodies& bodies, std::span<const double> margin,
                         std::span<const Entry> carried) {
  contacts_.clear();
  if (empty()) return;
  std::map<std::pair<std::uint64_t, std::uint64_t>, dem::History> previous;
  for (const Entry& e : carried) previous.emplace(std::make_pair(e.id_a, e.id_b), e.history);
  for (std::uint32_t i = 0; i < bodies.n_local; ++i) {
    const BodyState& s = bodies.state[i];
    for (std::uint32_t k = 0; k < count(); ++k) {
      double gap;
      if (k < walls_.size()) {
        gap = (s.position - vec(walls_[k].point)).dot(vec(walls_[k].normal)) - s.radius;
      } else {
        const auto& f = fixed_[k - walls_.size()];
        gap = (s.position - vec(f.position)).norm() - s.radius - f.radius;
      }
      if (gap > margin[i]) continue;
      BoundaryContact c{i, k, {}};
      if (auto it = previous.find({bodies.id[i], boundary_id(k)}); it != previous.end())
        c.history = it->second;
      contacts_.push_back(c);
    }
  }
}

std::vector<Entry> Boundaries::touching(const Bodies& bodies) const {
  std::vector<Entry> out;
  for (const BoundaryContact& c : contacts_)
    if (c.history.age > 0) out.push_back(Entry{bodies.id[c.body], boundary_id(c.boundary), c.history});
  return out;
}

bool Boundaries::contact(const BodyState& b, std::uint32_t k, dem::Geometry& g, dem::Motion& m) const {
  if (k < walls_.size()) {
    const Vec3 normal = vec(walls_[k].normal);
    const double distance = (b.position - vec(walls_[k].point)).dot(normal);
    const double overlap = b.radius - distance;
    if (!(overlap > 0.0)) return false;
    g.n = -normal;
    g.overlap = overlap;
    g.lever_i = distance;
    g.lever_j = 0.0;
    g.reduced_radius = b.radius;
    g.roll_correction = 0.5 / distance;  // (l_j - l_i) / (2 l_i l_j) as l_j -> infinity
  } else {
    const auto& f = fixed_[k - walls_.size()];
    const Vec3 d = vec(f.position) - b.position;
    const double dist = d.norm();
    const double overlap = b.radius + f.radius - dist;
    if (!(overlap > 0.0)) return false;
    g.n = d / dist;
    g.overlap = overlap;
    g.lever_i = (b.radius * b.radius - f.radius * f.radius + dist * dist) / (2.0 * dist);
    g.lever_j = dist - g.lever_i;
    g.reduced_radius = b.radius * f.radius / (b.radius + f.radius);
    g.roll_correction = (g.lever_j - g.lever_i) / (2.0 * g.lever_i * g.lever_j);
  }
  m.relative_velocity = -b.velocity - g.lever_i * b.spin.cross(g.n);
  m.spin_i = b.spin;
  m.spin_j = Vec3::Zero();
  m.half_spin_i = b.half_spin;
  m.half_spin_j = Vec3::Zero();
  m.reduced_mass = b.mass;
  return true;
}

double Boundaries::partner_radius(const BodyState& b, std::uint32_t k) const {
  if (k < walls_.size()) return b.radius;
  return std::min(b.radius, fixed_[k - walls_.size()].radius);
}

}  // namespace gravel::contact
