// gravity: a cell's multipole expansion (orders 1..4) against the exact direct sum of its particles.
//  - The truncation error falls with the order and with distance like (b/r)^(order+1).
//  - It stays within the analytic bound for positive masses within b of the centre of mass: with
//    rho = b/r, |a - a_p| <= (M/r^2) sum_{n>p} (n+1) rho^n and |phi - phi_p| <= (M/r) sum_{n>p} rho^n
//    (Legendre: |P_n| <= 1 and |grad(r^-(n+1) P_n)| <= (n+1)/r^(n+2); the dipole term vanishes about the
//    centre of mass, so order 1 is exact to n = 1).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "gravel/core/rng.hpp"
#include "gravel/gravity/cell_moments.hpp"
#include "gravel/gravity/multipoles.hpp"
#include "gravel/ic/clumpy.hpp"
#include "gravel/tree/tree.hpp"
#include "test_scenes.hpp"

using namespace gravel;

namespace {

/// A small lopsided cluster: an ellipsoid with a satellite clump and unequal masses, so every moment
/// up to the hexadecapole is present.
particles::ParticleSet lopsided_cluster(std::size_t n, std::uint64_t seed) {
  particles::ParticleSet p;
  p.resize(n);
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 x;
    do {
      x = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    } while (x.squaredNorm() > 1.0);
    x = Vec3(2.0 * x.x(), 1.0 * x.y() + 0.3 * x.x(), 0.6 * x.z());
    if (i % 5 == 0) x = 0.3 * x + Vec3(1.2, 0.9, -0.4);
    p.id[i] = i;
    p.position[i] = x + Vec3(10.0, -3.0, 2.0);  // not at the origin
    p.mass[i] = 0.2 + rng.uniform();
  }
  return p;
}

struct FieldAt {
  Vec3 a;
  double phi;
};

/// Exact field per unit G at x from particles [first, first + count), in long double.
FieldAt exact_field(const particles::ParticleSet& p, std::uint32_t first, std::uint32_t count,
                    const Vec3& x) {
  long double a[3] = {0, 0, 0}, phi = 0;
  for (std::uint32_t j = first; j < first + count; ++j) {
    const Vec3 d = p.position[j] - x;
    const long double r = d.norm();
    const long double f = p.mass[j] / (r * r * r);
    for (int k = 0; k < 3; ++k) a[k] += f * d[k];
    phi -= p.mass[j] / r;
  }
  return {Vec3(double(a[0]), double(a[1]), double(a[2])), double(phi)};
}

/// A clumpy cloud of unit mass in a ball of 100 m.
particles::ParticleSet clumpy(std::int64_t n, std::int64_t n_clumps, std::uint64_t seed) {
  ic::ClumpyCloud c;
  c.n = n;
  c.total_mass = 1.0;
  c.radius = 100.0;
  c.n_clumps = n_clumps;
  return ic::clumpy_cloud(c, seed, ic::whole(static_cast<std::uint64_t>(n)));
}

/// A tree with the multipoles tree gravity gives its cells.
struct MomentTree {
  tree::Tree tree;
  gravity::CellMoments moments;
  int order = 0;
  void build(particles::ParticleSet& p, int bucket_size, int multipole_order) {
    order = multipole_order;
    tree.build(p, bucket_size);
    moments.compute(tree, p, order, 0.7);
  }
  [[nodiscard]] const std::vector<tree::Cell>& cells() const { return tree.cells(); }
  [[nodiscard]] const tree::Cell& root() const { return tree.root(); }
};

/// The expansion of cell c at x.
FieldAt expansion(const MomentTree& t, std::size_t c, const Vec3& x) {
  const tree::Cell& cell = t.cells()[c];
  const Vec3 s = x - cell.com;
  double a[3], phi;
  gravity::evaluate_reference(t.moments.multipoles(c), cell.mass, cell.b_max, t.order, s.data(), a, phi);
  return {Vec3(a[0], a[1], a[2]), phi};
}

Vec3 random_direction(Rng& rng) {
  Vec3 u;
  do {
    u = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  } while (u.squaredNorm() > 1.0 || u.squaredNorm() < 1e-4);
  return u.normalized();
}

/// sum_{n >= k} (n + 1) rho^n and sum_{n >= k} rho^n.
double force_tail(double rho, int k) {
  return std::pow(rho, k) * ((k + 1) / (1 - rho) + rho / ((1 - rho) * (1 - rho)));
}
double potential_tail(double rho, int k) {
  return std::pow(rho, k) / (1 - rho);
}

/// Least-squares slope of log(y) against log(x).
double log_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace

// The root of a tree over a small cluster, at 2..20 b_max: rms relative error over directions, per order.
TEST(Multipoles, ErrorFallsWithOrderLikeRhoToTheOrderPlusOne) {
  const std::vector<double> distances = {2, 2.5, 3.2, 4, 5, 6.3, 8, 10, 12.6, 16, 20};  // in b_max
  double previous_slope = 0.0;
  std::vector<double> previous_error;
  for (int order = 1; order <= 4; ++order) {
    auto p = lopsided_cluster(400, 3);
    MomentTree t;
    t.build(p, 16, order);  // an inner root: its moments come from shifted children
    const tree::Cell& root = t.root();
    Rng rng(77);
    std::vector<Vec3> directions(200);
    for (auto& u : directions) u = random_direction(rng);
    std::vector<double> force_error, potential_error;
    for (double d : distances) {
      double sa = 0, sp = 0;
      for (const Vec3& u : directions) {
        const Vec3 x = root.com + d * root.b_max * u;
        const FieldAt exact = exact_field(p, 0, root.count, x);
        const FieldAt approx = expansion(t, 0, x);
        sa += (approx.a - exact.a).squaredNorm() / exact.a.squaredNorm();
        sp += std::pow((approx.phi - exact.phi) / exact.phi, 2);
      }
      force_error.push_back(std::sqrt(sa / directions.size()));
      potential_error.push_back(std::sqrt(sp / directions.size()));
    }
    const double slope = log_slope(distances, force_error);
    const double phi_slope = log_slope(distances, potential_error);
    std::printf(
        "order %d: rms relative force error %.2e at 2 b_max, %.2e at 5, %.2e at 20; slope %.2f "
        "(expected %d); potential slope %.2f\n",
        order, force_error[0], force_error[4], force_error.back(), slope, -(order + 1), phi_slope);
    // The slope of log error vs log r is -(order + 1) (float coefficients: a floor far below these errors).
    EXPECT_NEAR(slope, -(order + 1), 0.5) << "order " << order;
    EXPECT_NEAR(phi_slope, -(order + 1), 0.5) << "order " << order;
    if (order > 1) {
      EXPECT_LT(slope, previous_slope - 0.5) << "order " << order << " not steeper than order " << order - 1;
      for (std::size_t k = 0; k < distances.size(); ++k)
        EXPECT_LT(force_error[k], previous_error[k])
            << "order " << order << " at " << distances[k] << " b_max";
    }
    previous_slope = slope;
    previous_error = force_error;
  }
}

// The root as a single leaf (moments summed over particles) and as an inner cell (moments shifted up from
// the children) is the same cell: the same expansion to float rounding of the coefficients.
TEST(Multipoles, ShiftedMomentsEqualDirectMoments) {
  for (int order = 2; order <= 4; ++order) {
    auto p1 = lopsided_cluster(300, 9), p2 = p1;
    MomentTree leaf, inner;
    leaf.build(p1, 1000, order);
    inner.build(p2, 4, order);
    ASSERT_TRUE(leaf.root().is_leaf());
    ASSERT_FALSE(inner.root().is_leaf());
    // b_max of an inner cell is only an upper bound: compare fields, not coefficients.
    Rng rng(4);
    double worst = 0.0;
    for (int k = 0; k < 100; ++k) {
      const Vec3 x = leaf.root().com + 3.0 * leaf.root().b_max * random_direction(rng);
      const FieldAt a = expansion(leaf, 0, x), b = expansion(inner, 0, x);
      const FieldAt exact = exact_field(p1, 0, leaf.root().count, x);
      worst = std::max(worst, (a.a - b.a).norm() / exact.a.norm());
    }
    std::printf("order %d: leaf vs shifted moments (b_max %.6f vs %.6f), largest relative difference %.2e\n",
                order, leaf.root().b_max, inner.root().b_max, worst);
    EXPECT_LT(worst, 2e-6);
  }
}

// Every cell of a clumpy tree, at several distances down to 1.25 b_max, within the analytic bound.
TEST(Multipoles, EveryCellWithinTheAnalyticBound) {
  auto p = clumpy(6000, 12, 17);
  Rng mass_rng(3);
  for (auto& m : p.mass) m *= 0.1 + mass_rng.uniform();  // unequal masses
  for (int order = 1; order <= 4; ++order) {
    MomentTree t;
    t.build(p, 8, order);
    Rng rng(order);
    double worst_force = 0.0, worst_potential = 0.0;  // error / bound
    int checked = 0;
    for (std::size_t ci = 0; ci < t.cells().size(); ++ci) {
      const tree::Cell& cell = t.cells()[ci];
      if (cell.count < 2 || !(cell.b_max > 0.0)) continue;
      for (double d : {1.25, 2.0, 4.0}) {
        const Vec3 x = cell.com + d * cell.b_max * random_direction(rng);
        const FieldAt exact = exact_field(p, cell.first, cell.count, x);
        const FieldAt approx = expansion(t, ci, x);
        const double r = d * cell.b_max, rho = 1.0 / d;
        // Allowance for the float coefficients: 1e-6 of the monopole.
        const double force_bound = cell.mass / (r * r) * (force_tail(rho, order + 1) + 1e-6);
        const double potential_bound = cell.mass / r * (potential_tail(rho, order + 1) + 1e-6);
        worst_force = std::max(worst_force, (approx.a - exact.a).norm() / force_bound);
        worst_potential = std::max(worst_potential, std::abs(approx.phi - exact.phi) / potential_bound);
        ++checked;
      }
    }
    std::printf("order %d: %d cell evaluations, largest error / bound: force %.3f, potential %.3f\n", order,
                checked, worst_force, worst_potential);
    EXPECT_LE(worst_force, 1.0) << "order " << order;
    EXPECT_LE(worst_potential, 1.0) << "order " << order;
  }
}

// Monopole of a cell whose particles all sit at one point (b_max = 0): exactly a point mass.
TEST(Multipoles, PointCellIsAPointMass) {
  particles::ParticleSet p;
  p.resize(40);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.id[i] = i;
    p.mass[i] = 1.0 + i;
    p.position[i] = Vec3(1, 2, 3);
  }
  MomentTree t;
  t.build(p, 8, 4);
  const Vec3 x(4, 6, 3);  // 5 away
  const FieldAt f = expansion(t, 0, x);
  const double M = 40 * 41 / 2.0;
  EXPECT_NEAR((f.a - Vec3(-3, -4, 0) * M / 125.0).norm(), 0.0, 1e-12 * M);
  EXPECT_NEAR(f.phi, -M / 5.0, 1e-12 * M);
}

// Every cell's opening radius is pkdgrav's max(b_max, 2 b_max / (sqrt(3) theta)), written out here; from
// theta = 2/sqrt(3) on it is b_max itself. 20,000 particles: the tree's parallel subtrees and the cells
// above them both get theirs.
TEST(CellMoments, OpeningRadiusOfEveryCell) {
  auto p = clumpy(20000, 20, 5);
  tree::Tree t;
  t.build(p, 8);
  ASSERT_GT(t.subtree_roots().size(), 1u);
  for (double theta : {0.5, 0.7, 1.2}) {
    gravity::CellMoments m;
    m.compute(t, p, 4, theta);
    int wrong = 0;
    for (std::size_t k = 0; k < t.cells().size(); ++k) {
      const double b = t.cells()[k].b_max;
      const double expected = std::max(b, 2.0 * b / (std::sqrt(3.0) * theta));
      if (!(std::abs(m.r_open(k) - expected) <= 1e-14 * expected)) ++wrong;
      if (theta > 2.0 / std::sqrt(3.0) && m.r_open(k) != b) ++wrong;
    }
    EXPECT_EQ(wrong, 0) << "theta " << theta << ": cells with a wrong opening radius";
  }
}
