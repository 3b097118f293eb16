// tree: the structure after build() — partition, depth-first order, geometry (box, centre of mass, b_max),
// the parallel subtrees and the permutation of every particle column — checked by brute force over the
// particles, on uniform, Plummer and clumpy sets and on degenerate inputs (issue 3: no hang, bounded depth).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "gravel/core/rng.hpp"
#include "gravel/ic/clumpy.hpp"
#include "gravel/ic/plummer.hpp"
#include "gravel/ic/uniform_sphere.hpp"
#include "gravel/tree/tree.hpp"
#include "test_scenes.hpp"

using namespace gravel;

namespace {

/// Unequal masses and radii, ids that are not row numbers, rows shuffled, and every optional column filled
/// with random values, so that a column left behind by the permutation shows up.
void decorate(particles::ParticleSet& p, std::uint64_t seed) {
  p.require({particles::Field::spin, particles::Field::spin_rate, particles::Field::color,
             particles::Field::potential});
  Rng rng(seed);
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    p.id[i] = 1000 + 3 * i;  // unique, not the index
    p.mass[i] *= 0.5 + rng.uniform();
    p.radius[i] = rng.uniform(0.0, 1e-3);
    p.velocity[i] = Vec3(rng.normal(), rng.normal(), rng.normal());
    p.acceleration[i] = Vec3(rng.normal(), rng.normal(), rng.normal());
    p.spin[i] = Vec3(rng.normal(), rng.normal(), rng.normal());
    p.spin_rate[i] = Vec3(rng.normal(), rng.normal(), rng.normal());
    p.color[i] = static_cast<std::int32_t>(rng.next() % 1000);
    p.potential[i] = rng.normal();
  }
  // Shuffle the rows so the input is in no spatial order (and ids are not sorted by index).
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.next() % i]);
  p.permute(order);
}

particles::ParticleSet uniform_set(std::int64_t n, std::uint64_t seed = 3) {
  config::UniformSphere s;
  s.n = n;
  s.total_mass = 1.0e12;
  s.radius = 100.0;
  s.particle_radius = 0.1;
  auto p = ic::uniform_sphere(s, seed, ic::whole(static_cast<std::uint64_t>(n)));
  decorate(p, seed);
  return p;
}

particles::ParticleSet plummer_set(std::int64_t n, std::uint64_t seed = 5) {
  config::Plummer s;
  s.n = n;
  s.total_mass = 1.0e12;
  s.scale_radius = 10.0;
  s.particle_radius = 0.01;
  auto p = ic::plummer(s, 6.674e-11, seed, ic::whole(static_cast<std::uint64_t>(n)));
  decorate(p, seed);
  return p;
}

particles::ParticleSet clumpy_set(std::int64_t n, std::uint64_t seed = 9) {
  ic::ClumpyCloud c;
  c.n = n;
  c.total_mass = 1.0e12;
  c.radius = 1.0e3;
  c.n_clumps = std::max<std::int64_t>(1, n / 400);
  c.particle_radius = 0.01;
  auto p = ic::clumpy_cloud(c, seed, ic::whole(static_cast<std::uint64_t>(n)));
  decorate(p, seed);
  return p;
}

/// Number of cells in the subtree of c (by following child links, not the stored order).
std::size_t subtree_size(const std::vector<tree::Cell>& cells, std::int32_t c) {
  if (cells[c].is_leaf()) return 1;
  return 1 + subtree_size(cells, cells[c].left) + subtree_size(cells, cells[c].right);
}

int max_depth(const std::vector<tree::Cell>& cells, std::int32_t c) {
  if (cells[c].is_leaf()) return 0;
  return 1 + std::max(max_depth(cells, cells[c].left), max_depth(cells, cells[c].right));
}

struct CheckOptions {
  bool spatial_splits = true;  // every split at the midpoint of the parent's longest side
};

/// Every structural and geometric invariant of a built tree, against brute-force sums over the particles.
/// `input` is the set before build(), `p` after.
void check_invariants(const tree::Tree& t, const particles::ParticleSet& input,
                      const particles::ParticleSet& p, int bucket_size, CheckOptions options = {}) {
  const std::size_t n = p.size();
  ASSERT_EQ(n, input.size());
  const auto& cells = t.cells();
  if (n == 0) {
    EXPECT_TRUE(t.empty());
    EXPECT_TRUE(t.leaves().empty());
    return;
  }
  ASSERT_FALSE(t.empty());
  EXPECT_EQ(t.root().first, 0u);
  EXPECT_EQ(t.root().count, n);
  EXPECT_EQ(subtree_size(cells, 0), cells.size()) << "cells not reachable from the root";
  EXPECT_EQ(max_depth(cells, 0), t.depth());

  std::vector<int> covered(n, 0);
  std::vector<std::uint32_t> leaves;
  int bad_cells = 0;  // stop reporting after a few, but count them all
  const auto report = [&](bool ok, std::size_t c, const char* what) {
    if (!ok && ++bad_cells <= 10) ADD_FAILURE() << "cell " << c << ": " << what;
  };
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const tree::Cell& cell = cells[c];
    report(cell.count > 0, c, "empty");
    report(cell.first + cell.count <= n, c, "range beyond the particles");
    if (cell.is_leaf()) {
      leaves.push_back(static_cast<std::uint32_t>(c));
      report(cell.count <= static_cast<std::uint32_t>(bucket_size), c, "leaf larger than bucket_size");
      for (std::uint32_t j = cell.first; j < cell.first + cell.count && j < n; ++j) ++covered[j];
    } else {
      // Depth-first order: the left child right after its parent, the right child after the left subtree.
      report(cell.left == static_cast<std::int32_t>(c) + 1, c, "left child does not follow its parent");
      report(static_cast<std::size_t>(cell.right) == c + 1 + subtree_size(cells, cell.left), c,
             "right child does not follow the left subtree");
      const tree::Cell& l = cells[cell.left];
      const tree::Cell& r = cells[cell.right];
      report(l.first == cell.first && r.first == l.first + l.count && l.count + r.count == cell.count, c,
             "children do not partition the parent's range");
      report(l.count > 0 && r.count > 0, c, "empty child");
      if (options.spatial_splits) {
        // Split at the midpoint of the longest side of the parent's tight box (the partition is done on
        // float copies of the positions: allow float rounding).
        int axis = 0;
        const Vec3 e = cell.box.extent();
        for (int d = 1; d < 3; ++d)
          if (e[d] > e[axis]) axis = d;
        const double mid = cell.box.lo[axis] + 0.5 * e[axis];
        const double tol = 1e-6 * (std::abs(cell.box.lo[axis]) + std::abs(cell.box.hi[axis]));
        report(l.box.hi[axis] <= mid + tol && r.box.lo[axis] >= mid - tol, c,
               "not split at the midpoint of the longest side");
      }
    }

    // Geometry against sums over the cell's particles.
    tree::Box box;
    double mass = 0.0, max_radius = 0.0;
    long double wx = 0, wy = 0, wz = 0;
    for (std::uint32_t j = cell.first; j < cell.first + cell.count && j < n; ++j) {
      box.extend(p.position[j]);
      mass += p.mass[j];
      wx += static_cast<long double>(p.mass[j]) * p.position[j].x();
      wy += static_cast<long double>(p.mass[j]) * p.position[j].y();
      wz += static_cast<long double>(p.mass[j]) * p.position[j].z();
      max_radius = std::max(max_radius, p.radius[j]);
    }
    report(cell.box.lo == box.lo && cell.box.hi == box.hi, c, "box is not the tight bounding box");
    report(std::abs(cell.mass - mass) <= 1e-12 * mass, c, "mass differs from the sum");
    report(cell.max_radius == max_radius, c, "max_radius differs from the largest radius");
    const double scale = box.max_distance(Vec3::Zero()) + box.extent().norm();
    if (mass > 0.0) {
      const Vec3 com(double(wx / mass), double(wy / mass), double(wz / mass));
      report((cell.com - com).norm() <= 1e-12 * scale, c, "centre of mass differs from the direct sum");
    } else {
      report((cell.com - box.centre()).norm() <= 1e-12 * scale, c, "massless cell not centred on its box");
    }
    double b = 0.0;
    for (std::uint32_t j = cell.first; j < cell.first + cell.count && j < n; ++j)
      b = std::max(b, (p.position[j] - cell.com).norm());
    const double slack = 1e-12 * scale;
    report(cell.b_max >= b - slack, c, "b_max below a particle's distance from the centre of mass");
    report(cell.b_max <= cell.box.max_distance(cell.com) + slack, c, "b_max beyond the farthest box corner");
    if (cell.is_leaf())
      report(std::abs(cell.b_max - b) <= slack, c, "leaf b_max is not the largest distance");
  }
  if (bad_cells > 10) ADD_FAILURE() << bad_cells << " bad cells in all";
  for (std::size_t j = 0; j < n; ++j)
    if (covered[j] != 1) {
      ADD_FAILURE() << "particle " << j << " is in " << covered[j] << " leaves";
      break;
    }
  // leaves(): every leaf, in the order of their particles, their ranges consecutive.
  // subtree_roots(): disjoint subtrees that hold every leaf (each particle under exactly one root).
  std::vector<int> under_root(n, 0);
  for (const std::uint32_t r : t.subtree_roots()) {
    ASSERT_LT(r, cells.size());
    for (std::uint32_t j = cells[r].first; j < cells[r].first + cells[r].count; ++j) ++under_root[j];
  }
  EXPECT_EQ(std::count(under_root.begin(), under_root.end(), 1), static_cast<std::ptrdiff_t>(n))
      << "the parallel subtrees do not partition the particles";
  std::sort(leaves.begin(), leaves.end(), [&](auto a, auto b) { return cells[a].first < cells[b].first; });
  EXPECT_EQ(t.leaves(), leaves);
  std::uint32_t next = 0;
  for (auto l : t.leaves()) {
    EXPECT_EQ(cells[l].first, next);
    next = cells[l].first + cells[l].count;
  }

  // The permutation: every column moved together, checked by id against the input.
  std::map<std::uint64_t, std::size_t> row_of_id;
  for (std::size_t i = 0; i < n; ++i) row_of_id[input.id[i]] = i;
  ASSERT_EQ(row_of_id.size(), n) << "ids in the input are not unique";
  ASSERT_EQ(t.original_index().size(), n);
  std::vector<int> seen(n, 0);
  int mismatches = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto it = row_of_id.find(p.id[i]);
    if (it == row_of_id.end()) {
      ADD_FAILURE() << "id " << p.id[i] << " not in the input";
      return;
    }
    const std::size_t k = it->second;
    ++seen[k];
    const bool same = t.original_index()[i] == k && p.mass[i] == input.mass[k] &&
                      p.radius[i] == input.radius[k] && p.position[i] == input.position[k] &&
                      p.velocity[i] == input.velocity[k] && p.acceleration[i] == input.acceleration[k] &&
                      (!input.has(particles::Field::spin) ||
                       (p.spin[i] == input.spin[k] && p.spin_rate[i] == input.spin_rate[k] &&
                        p.color[i] == input.color[k] && p.potential[i] == input.potential[k]));
    if (!same && ++mismatches <= 5)
      ADD_FAILURE() << "row " << i << " (id " << p.id[i] << ") not moved as a whole";
  }
  for (std::size_t k = 0; k < n; ++k)
    if (seen[k] != 1) {
      ADD_FAILURE() << "input row " << k << " appears " << seen[k] << " times";
      break;
    }
}

/// Builds and checks; returns the tree.
tree::Tree build_and_check(particles::ParticleSet& p, int bucket_size, CheckOptions options = {}) {
  const particles::ParticleSet input = p;
  tree::Tree t;
  t.build(p, bucket_size);
  check_invariants(t, input, p, bucket_size, options);
  return t;
}

double log2_of(std::size_t n) {
  return n > 1 ? std::log2(static_cast<double>(n)) : 0.0;
}

}  // namespace

TEST(TreeBuild, InvariantsOnUniformSphere) {
  for (int bucket : {1, 8, 16}) {
    auto p = uniform_set(20000);
    const int bucket_size = bucket;
    const auto t = build_and_check(p, bucket_size);
    std::printf("uniform N = 20000, bucket %d: %zu cells, %zu leaves, depth %d\n", bucket, t.cells().size(),
                t.leaves().size(), t.depth());
  }
}

TEST(TreeBuild, InvariantsOnPlummerSphere) {
  auto p = plummer_set(20000);
  const int bucket_size = 16;
  const auto t = build_and_check(p, bucket_size);
  std::printf("Plummer N = 20000: %zu cells, depth %d\n", t.cells().size(), t.depth());
}

TEST(TreeBuild, InvariantsOnClumpyCloud) {
  auto p = clumpy_set(30000);
  const int bucket_size = 12;
  const auto t = build_and_check(p, bucket_size);
  std::printf("clumpy N = 30000: %zu cells, depth %d\n", t.cells().size(), t.depth());
}

// Large enough that the top of the tree is built serially and many subtrees in parallel, then stitched.
TEST(TreeBuild, InvariantsOnLargeSetBuiltInParallel) {
  auto p = uniform_set(150000, 21);
  const int bucket_size = 16;
  build_and_check(p, bucket_size);
}

// The particle order has one owner: a rebuild of particles already in tree order, unmoved, keeps them in
// place and gives the same cells, so a second module may build on the first one's order without moving it.
TEST(TreeBuild, RebuildInTreeOrderIsTheIdentity) {
  auto p = clumpy_set(40000, 13);
  tree::Tree first, second;
  first.build(p, 16);
  const particles::ParticleSet ordered = p;
  second.build(p, 16);
  for (std::uint32_t i = 0; i < p.size(); ++i) ASSERT_EQ(second.original_index()[i], i) << "row " << i;
  ASSERT_EQ(second.cells().size(), first.cells().size());
  for (std::size_t c = 0; c < first.cells().size(); ++c) {
    const tree::Cell &a = first.cells()[c], &b = second.cells()[c];
    ASSERT_TRUE(a.first == b.first && a.count == b.count && a.left == b.left && a.com == b.com &&
                a.b_max == b.b_max)
        << "cell " << c;
  }
  EXPECT_EQ(p.position, ordered.position);
}

// Rebuilding an already ordered set gives valid trees again (positions changed in between: a time step).
TEST(TreeBuild, RebuildAfterMovingParticles) {
  auto p = plummer_set(5000);
  tree::Tree t;
  const int bucket_size = 16;
  t.build(p, bucket_size);
  for (std::size_t i = 0; i < p.size(); ++i) p.position[i] += 0.3 * p.velocity[i];
  const particles::ParticleSet input = p;
  t.build(p, bucket_size);
  check_invariants(t, input, p, bucket_size);
}

// Particles without mass (tracers): centres of mass of massless cells are their box centres.
TEST(TreeBuild, MasslessParticles) {
  auto p = uniform_set(4000);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.position[i].x() > 0.0) p.mass[i] = 0.0;
  const int bucket_size = 8;
  build_and_check(p, bucket_size);
}

// ---- degenerate inputs (issue 3 acceptance: no hang, bounded depth) -------------------------------------

namespace {

particles::ParticleSet points(const std::vector<Vec3>& x, double mass = 1.0) {
  particles::ParticleSet p;
  p.resize(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    p.id[i] = i;
    p.mass[i] = mass;
    p.position[i] = x[i];
  }
  return p;
}

void expect_bounded(const tree::Tree& t, std::size_t n, const char* what) {
  const double bound = 64.0 + log2_of(n);
  std::printf("%s: N = %zu, depth %d (bound %.0f), %zu cells\n", what, n, t.depth(), bound, t.cells().size());
  EXPECT_LE(t.depth(), bound) << what;
}

}  // namespace

TEST(TreeDegenerate, EmptySet) {
  particles::ParticleSet p;
  const int bucket_size = 16;
  tree::Tree t;
  t.build(p, bucket_size);
  EXPECT_TRUE(t.empty());
  EXPECT_TRUE(t.leaves().empty());
  EXPECT_TRUE(t.original_index().empty());
  int visited = 0;
  t.for_each_within(p.position, Vec3::Zero(), 1e300, [&](std::uint32_t) { ++visited; });
  EXPECT_EQ(visited, 0);
}

TEST(TreeDegenerate, OneAndTwoParticles) {
  const int bucket_size = 1;
  {
    auto p = points({Vec3(1, 2, 3)}, 5.0);
    const auto t = build_and_check(p, bucket_size);
    ASSERT_EQ(t.cells().size(), 1u);
    EXPECT_EQ(t.root().b_max, 0.0);
    EXPECT_EQ(t.root().com, Vec3(1, 2, 3));
    EXPECT_EQ(t.root().mass, 5.0);
  }
  {
    auto p = points({Vec3(0, 0, 0), Vec3(0, 4, 0)});
    p.mass[1] = 3.0;
    const auto t = build_and_check(p, bucket_size);
    ASSERT_EQ(t.cells().size(), 3u);
    EXPECT_NEAR(t.root().com.y(), 3.0, 1e-15);
    EXPECT_NEAR(t.root().b_max, 3.0, 1e-15);  // the lighter particle, 3 from the centre of mass
  }
}

TEST(TreeDegenerate, TwoCoincidentParticles) {
  auto p = points({Vec3(1, 1, 1), Vec3(1, 1, 1)});
  const int bucket_size = 1;
  const auto t = build_and_check(p, bucket_size, {.spatial_splits = false});
  EXPECT_EQ(t.cells().size(), 3u);
  EXPECT_EQ(t.root().b_max, 0.0);
}

TEST(TreeDegenerate, AllParticlesAtOnePoint) {
  for (int bucket : {1, 16}) {
    auto p = points(std::vector<Vec3>(5000, Vec3(0.25, -1.0, 7.0)));
    const int bucket_size = bucket;
    const auto t = build_and_check(p, bucket_size, {.spatial_splits = false});
    expect_bounded(t, p.size(), "all at one point");
    EXPECT_EQ(t.root().b_max, 0.0);
    for (const auto& c : t.cells()) EXPECT_EQ(c.b_max, 0.0);
  }
}

TEST(TreeDegenerate, CoincidentPairs) {
  auto base = testing_support::random_ball(1000, 1.0, 1.0, 0.0, 4);
  std::vector<Vec3> x;
  for (const auto& v : base.position) x.insert(x.end(), {v, v});  // every point twice
  x.insert(x.end(), 40, Vec3(0.1, 0.1, 0.1));                     // and one point 40 times
  auto p = points(x);
  const int bucket_size = 2;
  const auto t = build_and_check(p, bucket_size, {.spatial_splits = false});
  expect_bounded(t, p.size(), "coincident pairs");
}

TEST(TreeDegenerate, AllOnALine) {
  Rng rng(8);
  std::vector<Vec3> x(20000);
  for (auto& v : x) {
    const double s = rng.uniform(-1.0, 1.0);
    v = Vec3(3.0 * s + 1.0, -2.0 * s, 0.5 * s);  // a tilted line: no axis is special
  }
  auto p = points(x);
  const int bucket_size = 16;
  const auto t = build_and_check(p, bucket_size);
  expect_bounded(t, p.size(), "a line");
}

TEST(TreeDegenerate, HugeMassRatio) {
  auto p = testing_support::random_ball(5000, 1.0, 1.0, 0.0, 5);
  p.mass[17] = 1.0e12;
  const int bucket_size = 16;
  const auto t = build_and_check(p, bucket_size);
  expect_bounded(t, p.size(), "mass ratio 1e12");
  // The centre of mass sits essentially on the heavy particle.
  EXPECT_LT((t.root().com - p.position[std::find(p.id.begin(), p.id.end(), 17u) - p.id.begin()]).norm(),
            1e-8);
}

TEST(TreeDegenerate, OneParticleFarOut) {
  auto p = testing_support::random_ball(5000, 1.0, 1.0, 0.0, 6);
  p.position[0] = Vec3(1.0e6, -3.0e5, 2.0e5);
  const int bucket_size = 16;
  const auto t = build_and_check(p, bucket_size);
  expect_bounded(t, p.size(), "one particle 1e6 further out");
}

// Float-indistinguishable positions (the partition compares float copies): a tiny cluster far from the
// origin, every particle within a few float ulps of the others.
TEST(TreeDegenerate, ClusterBelowFloatResolution) {
  auto p = testing_support::random_ball(3000, 1.0e-3, 1.0, 0.0, 7);
  for (auto& x : p.position) x += Vec3(1.0e6, 1.0e6, -1.0e6);  // float ulp there: 0.06
  const int bucket_size = 16;
  const auto t = build_and_check(p, bucket_size, {.spatial_splits = false});
  expect_bounded(t, p.size(), "cluster below float resolution");
}

// The tree of a cluster depends on the particles' relative positions only: the same rubble pile (1 km)
// at the origin and at 1 AU gives leaves of the same size.
TEST(TreeBuild, ClusterFarFromTheOriginGivesTheSameTree) {
  auto p = testing_support::random_ball(20000, 1.0e3, 1.0, 1.0, 10);
  auto far = p;
  for (auto& x : far.position) x += Vec3(1.5e11, 4.5e10, 0.0);
  const int bucket_size = 16;
  const auto mean_leaf_b_max = [&](particles::ParticleSet& q) {
    tree::Tree t;
    t.build(q, bucket_size);
    double sum = 0.0;
    for (auto l : t.leaves()) sum += t.cells()[l].b_max;
    return sum / static_cast<double>(t.leaves().size());
  };
  const double here = mean_leaf_b_max(p), there = mean_leaf_b_max(far);
  std::printf("1 km cluster, mean leaf b_max: %.1f m at the origin, %.1f m at 1 AU\n", here, there);
  EXPECT_LE(there, 1.2 * here);
}

// Adversarial for midpoint splits: geometric sequences x_k = 2^-k along each axis separate only two points
// per level. The build splits by count below a fixed spatial depth (96 in build.cpp), so the depth stays
// bounded (the 64 + log2 N of the degenerate cases above does not hold here).
TEST(TreeDegenerate, GeometricSequenceDepthStaysBounded) {
  std::vector<Vec3> x;
  for (int k = 0; k < 140; ++k)
    for (int axis = 0; axis < 3; ++axis) {
      Vec3 v = Vec3::Zero();
      v[axis] = std::ldexp(1.0, -k);
      x.push_back(v);
    }
  auto p = points(x);
  const int bucket_size = 4;
  const auto t = build_and_check(p, bucket_size, {.spatial_splits = false});
  std::printf("geometric sequences: N = %zu, depth %d\n", p.size(), t.depth());
  EXPECT_LE(t.depth(), 96 + std::ceil(log2_of(p.size())) + 1);
  // The ball query's fixed-size stack copes with this depth.
  std::size_t found = 0;
  t.for_each_within(p.position, Vec3::Zero(), 1e-300, [&](std::uint32_t) { ++found; });
  EXPECT_EQ(found, 0u);
  found = 0;
  t.for_each_within(p.position, Vec3(0.75, 0, 0), 0.25, [&](std::uint32_t) { ++found; });
  EXPECT_EQ(found, 2u);  // (1, 0, 0) and (0.5, 0, 0)
}
