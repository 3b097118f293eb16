// contact: immovable partners for validation scenes — infinite plane walls and fixed spheres (infinite
// mass) — with their own candidate list; a scene without them never builds or loops over one.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gravel/config/config.hpp"
#include "gravel/contact/bodies.hpp"
#include "gravel/contact/pair_list.hpp"
#include "gravel/dem/pair_force.hpp"

namespace gravel::contact {

/// A body near a boundary: its index, the boundary (walls first, then fixed spheres) and the history.
struct BoundaryContact {
  std::uint32_t body = 0;
  std::uint32_t boundary = 0;
  dem::History history;
};

class Boundaries {
 public:
  Boundaries(std::vector<config::Wall> walls, std::vector<config::FixedSphere> fixed);

  [[nodiscard]] bool empty() const { return count() == 0; }
  [[nodiscard]] std::size_t count() const { return walls_.size() + fixed_.size(); }

  /// The candidates: local bodies within R + margin of a wall, or within R + R_fixed + margin of a fixed
  /// sphere; histories from `carried` (entries with id_b = boundary_id(k)).
  void rebuild(const Bodies& bodies, std::span<const double> margin, std::span<const Entry> carried);
  [[nodiscard]] std::span<BoundaryContact> contacts() { return contacts_; }
  [[nodiscard]] std::span<const BoundaryContact> contacts() const { return contacts_; }
  [[nodiscard]] std::vector<Entry> touching(const Bodies& bodies) const;

  /// Geometry and motion of body b against boundary k, or false if they do not touch. The boundary plays
  /// j: it neither moves nor turns; the reduced mass is the body's and R* its radius for a wall.
  [[nodiscard]] bool contact(const BodyState& b, std::uint32_t k, dem::Geometry& g, dem::Motion& m) const;
  /// Smallest radius of the partner (for the overlap guard): the body's for a wall.
  [[nodiscard]] double partner_radius(const BodyState& b, std::uint32_t k) const;

 private:
  std::vector<config::Wall> walls_;
  std::vector<config::FixedSphere> fixed_;
  std::vector<BoundaryContact> contacts_;
};

}  // namespace gravel::contact
