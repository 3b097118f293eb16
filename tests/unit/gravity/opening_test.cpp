// gravity: the opening criterion (PHYSICS.md §4.1) on hand-built cells and boxes. A cell is accepted for a
// box exactly when its opening sphere (com, r_open) misses the box and the softening reach
// b_max + R_cell + R_box is cleared, so no pair of spheres from the two can overlap.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "gravel/core/rng.hpp"
#include "gravel/gravity/opening.hpp"

using namespace gravel;

namespace {

/// A cell and the opening radius gravity gives it.
struct Opening {
  tree::Cell cell;
  double r_open = 0.0;
};

Opening cell_at(const Vec3& com, double b_max, double theta, double max_radius = 0.0) {
  Opening o;
  o.cell.com = com;
  o.cell.b_max = b_max;
  o.cell.max_radius = max_radius;
  o.cell.box.extend(com - Vec3::Constant(b_max / std::sqrt(3.0)));
  o.cell.box.extend(com + Vec3::Constant(b_max / std::sqrt(3.0)));
  o.r_open = gravity::opening_radius(b_max, theta);
  return o;
}

bool is_accepted(const Opening& o, const tree::Box& box, double box_max_radius) {
  return gravity::accept(o.cell, o.r_open, box, box_max_radius);
}

tree::Box unit_box() {
  tree::Box b;
  b.extend(Vec3(0, 0, 0));
  b.extend(Vec3(1, 1, 1));
  return b;
}

/// Distance from x to the box by clamping each coordinate (written independently of Box).
double distance_to_box(const tree::Box& b, const Vec3& x) {
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double nearest = std::min(std::max(x[k], b.lo[k]), b.hi[k]);
    d2 += (x[k] - nearest) * (x[k] - nearest);
  }
  return std::sqrt(d2);
}

}  // namespace

TEST(OpeningRadius, PkdgravFormula) {
  // 2 / (sqrt(3) theta): 1.6496 at theta 0.7, 2.3094 at 0.5; b_max itself from theta = 2/sqrt(3) on.
  EXPECT_NEAR(gravity::opening_radius(1.0, 0.7), 2.0 / (std::sqrt(3.0) * 0.7), 1e-15);
  EXPECT_NEAR(gravity::opening_radius(3.0, 0.5), 3.0 * 2.309401076758503, 1e-13);
  EXPECT_DOUBLE_EQ(gravity::opening_radius(2.0, 2.0 / std::sqrt(3.0)), 2.0);
  EXPECT_DOUBLE_EQ(gravity::opening_radius(2.0, 1.0), 4.0 / std::sqrt(3.0));
  EXPECT_DOUBLE_EQ(gravity::opening_radius(2.0, 1.5), 2.0);
  EXPECT_EQ(gravity::opening_radius(0.0, 0.7), 0.0);
}

TEST(Accept, FarCellIsAcceptedNearCellIsOpened) {
  const tree::Box box = unit_box();
  // com 3 to the left of the box face x = 0 (nearest point (0, 0.5, 0.5)).
  const Vec3 com(-3.0, 0.5, 0.5);
  EXPECT_TRUE(is_accepted(cell_at(com, 1.0, 0.7), box, 0.0));   // r_open 1.65 < 3
  EXPECT_FALSE(is_accepted(cell_at(com, 2.0, 0.7), box, 0.0));  // r_open 3.30 > 3
  EXPECT_TRUE(is_accepted(cell_at(com, 2.0, 1.0), box, 0.0));   // r_open 2.31 < 3
  EXPECT_FALSE(is_accepted(cell_at(com, 1.5, 0.5), box, 0.0));  // r_open 3.46 > 3
}

TEST(Accept, SphereTouchingTheBoxIsOpened) {
  const tree::Box box = unit_box();
  Opening c = cell_at(Vec3(-3.0, 0.5, 0.5), 1.0, 0.7);
  c.r_open = 3.0;  // touches the face
  EXPECT_FALSE(is_accepted(c, box, 0.0));
  c.r_open = 2.999;
  EXPECT_TRUE(is_accepted(c, box, 0.0));
}

// The nearest point of the box is a corner or an edge, not a face: the sphere test uses the true distance.
TEST(Accept, DistanceToEdgesAndCorners) {
  const tree::Box box = unit_box();
  // Beyond the corner (1, 1, 1) along the diagonal: distance 2 sqrt(3) = 3.4641.
  const Vec3 corner_side(3, 3, 3);
  Opening c = cell_at(corner_side, 1.0, 0.7);
  c.r_open = 3.46;
  EXPECT_TRUE(is_accepted(c, box, 0.0));
  c.r_open = 3.47;
  EXPECT_FALSE(is_accepted(c, box, 0.0));
  // Beside the edge x = 1, y = 1: distance sqrt(8) = 2.828 (a face test would say 2).
  const Vec3 edge_side(3, 3, 0.5);
  c = cell_at(edge_side, 1.0, 0.7);
  c.r_open = 2.5;
  EXPECT_TRUE(is_accepted(c, box, 0.0));
  c.r_open = 2.85;
  EXPECT_FALSE(is_accepted(c, box, 0.0));
}

TEST(Accept, CellInsideOrOverlappingTheBoxIsOpened) {
  const tree::Box box = unit_box();
  EXPECT_FALSE(is_accepted(cell_at(Vec3(0.5, 0.5, 0.5), 1e-6, 0.7), box, 0.0));  // com inside
  EXPECT_FALSE(is_accepted(cell_at(Vec3(1.0, 0.5, 0.5), 1e-6, 0.7), box, 0.0));  // com on the face
  EXPECT_FALSE(is_accepted(cell_at(Vec3(1.0, 0.5, 0.5), 0.0, 0.7), box, 0.0));   // point cell on the face
}

// Sphere missed, but the particles' spheres could still overlap: the softening reach must be cleared too.
TEST(Accept, SofteningReachMustBeCleared) {
  const tree::Box box = unit_box();
  const Vec3 com(-3.0, 0.5, 0.5);  // distance 3
  const double b = 1.0;            // r_open = 1.65 at theta 0.7
  EXPECT_TRUE(is_accepted(cell_at(com, b, 0.7, 0.0), box, 0.0));
  EXPECT_TRUE(is_accepted(cell_at(com, b, 0.7, 0.9), box, 1.0));   // reach 2.9 < 3
  EXPECT_FALSE(is_accepted(cell_at(com, b, 0.7, 1.1), box, 1.0));  // reach 3.1 > 3: the cell's spheres
  EXPECT_FALSE(is_accepted(cell_at(com, b, 0.7, 0.0), box, 2.5));  // reach 3.5 > 3: the box's spheres
  EXPECT_FALSE(is_accepted(cell_at(com, b, 0.7, 1.0), box, 1.0));  // reach 3.0 = 3: touching
  // A point-like cell (b_max = 0, r_open = 0) is held back by the radii alone.
  EXPECT_TRUE(is_accepted(cell_at(com, 0.0, 0.7, 1.0), box, 1.9));
  EXPECT_FALSE(is_accepted(cell_at(com, 0.0, 0.7, 1.0), box, 2.1));
}

// Random cells and boxes against the definition, written out independently.
TEST(Accept, MatchesDefinitionOnRandomCells) {
  Rng rng(12);
  int accepted = 0, opened_by_sphere = 0, opened_by_softening = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    tree::Box box;
    const Vec3 a(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    box.extend(a);
    box.extend(a + Vec3(rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 1)));
    const double theta = rng.uniform(0.2, 1.2);
    const Vec3 com(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    const Opening c =
        cell_at(com, rng.uniform(0, 1.5), theta, rng.uniform() < 0.5 ? 0.0 : rng.uniform(0, 0.8));
    const double box_radius = rng.uniform() < 0.5 ? 0.0 : rng.uniform(0, 0.8);
    const double d = distance_to_box(box, com);
    const double reach = c.cell.b_max + c.cell.max_radius + box_radius;
    // Skip the measure-zero boundary, where rounding decides.
    if (std::abs(d - c.r_open) < 1e-9 || std::abs(d - reach) < 1e-9) continue;
    const bool sphere_misses = d > c.r_open;
    const bool reach_cleared = d > reach;
    const bool expected = sphere_misses && reach_cleared;
    ASSERT_EQ(is_accepted(c, box, box_radius), expected)
        << "d = " << d << ", r_open = " << c.r_open << ", reach = " << reach;
    accepted += expected;
    opened_by_sphere += !sphere_misses;
    opened_by_softening += sphere_misses && !reach_cleared;
  }
  std::printf("random cells: %d accepted, %d opened by the sphere, %d by the softening reach (of %d)\n",
              accepted, opened_by_sphere, opened_by_softening, n);
  // All three outcomes were exercised.
  EXPECT_GT(accepted, n / 20);
  EXPECT_GT(opened_by_sphere, n / 20);
  EXPECT_GT(opened_by_softening, n / 500);
}
