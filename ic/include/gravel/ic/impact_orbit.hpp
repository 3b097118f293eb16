// ic: the start of an impact scene — where to put an impactor relative to a target so that the two meet at a
// given speed and angle under their mutual gravity. The centres follow the two-body (Kepler) orbit of point
// masses, as in Leinhardt & Richardson (2000); the bodies are rigid sphere sets turning with their spins, so
// "meet" is the first touch of two of their spheres, not the touch of bounding balls. No MPI, no I/O.
#pragma once

#include <span>

#include "gravel/core/vec3.hpp"

namespace gravel::ic {

/// One body as the orbit sees it: its spheres about its centre of mass (at the origin) at the start, the
/// rigid rotation it turns with, its mass and the radius of the ball about the centre that holds it.
struct RigidBody {
  std::span<const Vec3> positions;  // m, relative to the centre of mass
  std::span<const double> radii;    // m
  Vec3 spin = Vec3::Zero();         // rad/s
  double mass = 0.0;                // kg
  double bounding_radius = 0.0;     // m: max |x| + R
  bool may_turn = false;            // its orientation is free (a generated pile): aim_impact may turn it
};

/// What the scene asks for, at the first contact of the bodies' spheres.
struct ImpactGoal {
  double speed = 0.0;       // m/s: |v_impactor - v_target|
  double angle = 0.0;       // rad: between the relative velocity and the line of centres (0: head-on)
  double separation = 2.0;  // start distance of the centres / (R_target + R_impactor), > 1
  double G = 0.0;
};

/// The impactor's position and velocity relative to the target at the start, in the frame where the
/// impactor comes in along +x with its offset towards +y (orbit in the x-y plane), and what the rigid
/// bodies do at their first contact from there.
struct ImpactStart {
  Vec3 position = Vec3::Zero();   // m
  Vec3 velocity = Vec3::Zero();   // m/s
  double time_to_contact = 0.0;   // s
  double contact_distance = 0.0;  // m, of the centres at first contact
  double contact_speed = 0.0;     // m/s, reached (the goal's to the tolerance)
  double contact_angle = 0.0;     // rad, reached
  int iterations = 0;             // corrections of the aim until the contact matched the goal
  /// The turns about their centres of mass given to the bodies (positions x -> turn x) before the start.
  Mat3 target_turn = Mat3::Identity(), impactor_turn = Mat3::Identity();
};

/// Aims the impactor: the orbit through the nominal contact (distance R_t + R_i, the goal's speed and
/// angle) is followed back to the start separation, the bodies are moved forward along it, turning, until
/// two spheres touch, and the aim is corrected by the difference until the contact's speed and angle match
/// the goal (relative 1e-7, 1e-7 rad). The surfaces are rough (spheres): the first touch jumps from one
/// pair of spheres to another as the aim moves, and the goal may fall on such a jump, or so near one that a
/// body that is not quite rigid would meet elsewhere (an aim 2e-3 rad off must meet within 0.25 degrees and
/// 0.1 %). Then bodies that may turn are given another orientation (a fixed sequence) and the aim repeated.
/// Throws ConfigError (naming initial.speed / initial.angle / initial.separation) when no orbit does it: a
/// bound orbit whose apocentre is inside the start separation, or a grazing angle at which the bodies miss
/// each other.
[[nodiscard]] ImpactStart aim_impact(const RigidBody& target, const RigidBody& impactor,
                                     const ImpactGoal& goal);

}  // namespace gravel::ic
