// gravity: the SIMD kernels of the tree walk (AVX-512, AVX2, SSE2), each given the same hand-built
// interaction lists, against a double-precision evaluation of the same lists (spline-softened pairs from
// softening.hpp, cell expansions from gravity::evaluate_reference) and against each other. Kernel sets this
// CPU cannot run are skipped.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "gravel/core/rng.hpp"
#include "gravel/gravity/cell_moments.hpp"
#include "gravel/gravity/interaction_list.hpp"
#include "gravel/gravity/multipoles.hpp"
#include "gravel/gravity/softening.hpp"
#include "gravel/tree/tree.hpp"
#include "test_scenes.hpp"

using namespace gravel;
using gravity::detail::CellRef;
using gravity::detail::GroupTargets;
using gravity::detail::Kernels;
using gravity::detail::LeafRef;
using gravity::detail::SourceParticles;

namespace {

struct KernelSet {
  const char* name;
  bool supported;
  const Kernels& (*get)();
};

std::vector<KernelSet> kernel_sets() {
  __builtin_cpu_init();
  return {
      {"avx512", __builtin_cpu_supports("avx512f") != 0, &gravity::detail::kernels_avx512},
      {"avx2", __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"),
       &gravity::detail::kernels_avx2},
      {"sse2", __builtin_cpu_supports("sse2") != 0, &gravity::detail::kernels_sse2},
  };
}

/// A group of targets and the sources it interacts with, laid out as the walk lays them out: source
/// positions relative to their leaf centre, leaf centres relative to the group's centre. The first leaf
/// is the group itself (so the self pairs, r = 0, are in the list, as in the walk).
struct Scene {
  std::vector<float> x, y, z, mass, radius;  // all source particles, leaf by leaf
  std::vector<LeafRef> leaves;
  GroupTargets targets;

  Scene(int n_targets, int n_leaves, std::uint64_t seed) {
    Rng rng(seed);
    const auto add_leaf = [&](float ox, float oy, float oz, int count, float size, float r_max) {
      leaves.push_back({ox, oy, oz, static_cast<std::uint32_t>(x.size()), static_cast<std::uint32_t>(count)});
      for (int j = 0; j < count; ++j) {
        x.push_back(static_cast<float>(rng.uniform(-size, size)));
        y.push_back(static_cast<float>(rng.uniform(-size, size)));
        z.push_back(static_cast<float>(rng.uniform(-size, size)));
        mass.push_back(static_cast<float>(rng.uniform(0.5, 1.5)));
        radius.push_back(static_cast<float>(rng.uniform(0.0, r_max)));
      }
    };
    // The group: targets in a box of half-size 1 about the group centre, radii up to 0.3 (many overlaps).
    add_leaf(0.01f, -0.02f, 0.015f, n_targets, 1.0f, 0.3f);
    // Neighbour leaves, some touching the group (softened pairs), some farther out.
    for (int l = 1; l < n_leaves; ++l) {
      const double d = l < 3 ? 1.5 : rng.uniform(2.0, 8.0);
      Vec3 u(rng.normal(), rng.normal(), rng.normal());
      u = d * u.normalized();
      add_leaf(static_cast<float>(u.x()), static_cast<float>(u.y()), static_cast<float>(u.z()),
               1 + static_cast<int>(rng.next() % 16), 0.5f, 0.3f);
    }
    targets.reset(n_targets);
    const LeafRef& g = leaves[0];
    for (int i = 0; i < n_targets; ++i) {
      targets.x[i] = g.ox + x[g.first + i], targets.y[i] = g.oy + y[g.first + i],
      targets.z[i] = g.oz + z[g.first + i];
      targets.radius[i] = radius[g.first + i];
      targets.index[i] = static_cast<std::int32_t>(g.first + i);  // so the kernels know each self pair
    }
    targets.pad();
  }
  [[nodiscard]] SourceParticles sources() const {
    return {x.data(), y.data(), z.data(), mass.data(), radius.data()};
  }
};

/// Accepted cells: real multipole coefficients from the cells of a small tree, placed at 2..10 b_max from
/// the group (as if accepted).
struct Cells {
  particles::ParticleSet p;
  tree::Tree tree;
  gravity::CellMoments moments;
  std::vector<CellRef> refs;

  Cells(int order, int n_cells, std::uint64_t seed)
      : p(testing_support::random_ball(4000, 1.0, 1.0, 0.0, seed)) {
    for (std::size_t i = 0; i < p.size(); ++i) p.mass[i] *= 1.0 + 0.5 * std::sin(37.0 * i);
    tree.build(p, 8);
    moments.compute(tree, p, order, 0.7);
    Rng rng(seed + 1);
    for (std::size_t c = 0; c < tree.cells().size() && static_cast<int>(refs.size()) < n_cells; c += 7) {
      const tree::Cell& cell = tree.cells()[c];
      if (cell.count < 5 || !(cell.b_max > 0.0)) continue;
      // The group spans |x| < 1.75; the cell's centre at 2.5..10 of its own size, and beyond the group.
      const double size = 0.4 + 0.6 * rng.uniform();
      Vec3 u(rng.normal(), rng.normal(), rng.normal());
      u = (2.0 + size * rng.uniform(2.5, 10.0)) * u.normalized();
      refs.push_back({static_cast<float>(u.x()), static_cast<float>(u.y()), static_cast<float>(u.z()),
                      static_cast<float>(cell.mass), static_cast<float>(size), moments.multipoles(c)});
    }
  }
};

struct Result {
  std::vector<Vec3> a;
  std::vector<double> phi;
  int softened_pairs = 0;  // (reference only) pairs inside the spline's support
};

Result read(const GroupTargets& t) {
  Result r;
  for (int i = 0; i < t.n; ++i) {
    r.a.emplace_back(t.ax[i], t.ay[i], t.az[i]);
    r.phi.push_back(t.phi[i]);
  }
  return r;
}

/// The double-precision answer for the same lists (the same float inputs, every operation in double).
Result reference(const Scene& s, const std::vector<CellRef>& cells, int order) {
  Result r;
  const GroupTargets& t = s.targets;
  for (int i = 0; i < t.n; ++i) {
    double a[3] = {0, 0, 0}, phi = 0;
    const double tx = t.x[i], ty = t.y[i], tz = t.z[i];
    for (const LeafRef& l : s.leaves)
      for (std::uint32_t j = l.first; j < l.first + l.count; ++j) {
        // The source position as the kernel forms it (one float addition), then double.
        const double sx = static_cast<float>(l.ox + s.x[j]), sy = static_cast<float>(l.oy + s.y[j]),
                     sz = static_cast<float>(l.oz + s.z[j]);
        const double dx = sx - tx, dy = sy - ty, dz = sz - tz;
        const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
        if (d == 0.0) continue;  // the self pair
        const double T = double(t.radius[i]) + double(s.radius[j]);
        r.softened_pairs += d < T;
        const auto f = gravity::spline_factors(d, T);
        a[0] += s.mass[j] * f.b * dx, a[1] += s.mass[j] * f.b * dy, a[2] += s.mass[j] * f.b * dz;
        phi += s.mass[j] * f.g;
      }
    for (const CellRef& c : cells) {
      const double x[3] = {tx - double(c.x), ty - double(c.y), tz - double(c.z)};
      double ac[3], pc;
      gravity::evaluate_reference(c.g, c.mass, c.size, order, x, ac, pc);
      for (int k = 0; k < 3; ++k) a[k] += ac[k];
      phi += pc;
    }
    r.a.emplace_back(a[0], a[1], a[2]);
    r.phi.push_back(phi);
  }
  return r;
}

/// Largest and rms relative difference over the targets (acceleration and potential).
struct Difference {
  double a = 0.0, phi = 0.0, a_rms = 0.0;
  void merge(const Difference& o) {
    a = std::max(a, o.a), phi = std::max(phi, o.phi), a_rms = std::max(a_rms, o.a_rms);
  }
};
Difference compare(const Result& x, const Result& ref) {
  Difference d;
  double sum2 = 0.0;
  for (std::size_t i = 0; i < ref.a.size(); ++i) {
    const double rel = (x.a[i] - ref.a[i]).norm() / ref.a[i].norm();
    sum2 += rel * rel;
    d.a = std::max(d.a, rel);
    d.phi = std::max(d.phi, std::abs(x.phi[i] - ref.phi[i]) / std::abs(ref.phi[i]));
  }
  d.a_rms = std::sqrt(sum2 / static_cast<double>(ref.a.size()));
  return d;
}

/// Float kernels (rsqrt / rcp estimates + one Newton step, float sums) against double: ~1e-6 relative.
void expect_float_accuracy(const Difference& d, const std::string& what) {
  EXPECT_LT(d.a_rms, 1e-6) << what;
  EXPECT_LT(d.a, 5e-6) << what;
  EXPECT_LT(d.phi, 2e-6) << what;
}

Result run(const Kernels& k, const Scene& s, const std::vector<CellRef>& cells, int order, bool potential) {
  GroupTargets t = s.targets;
  k.p2p(t, s.sources(), s.leaves, potential);
  if (!cells.empty()) k.m2p(t, cells, order, potential);
  return read(t);
}

}  // namespace

TEST(TreeKernels, EachKernelSetMatchesTheDoubleReference) {
  int tested = 0;
  for (const KernelSet& set : kernel_sets()) {
    if (!set.supported) {
      std::printf("%s: not supported by this CPU, skipped\n", set.name);
      continue;
    }
    const Kernels& k = set.get();
    EXPECT_STREQ(k.isa, set.name);
    ++tested;
    for (int order = 1; order <= 4; ++order) {
      Difference worst;
      int softened = 0;
      for (int n_targets : {1, 7, 16, 45, 100}) {
        const Scene scene(n_targets, 12, 100 + n_targets);
        const Cells cells(order, 40, 7 + n_targets);
        const Result ref = reference(scene, cells.refs, order);
        softened += ref.softened_pairs;
        worst.merge(compare(run(k, scene, cells.refs, order, true), ref));
      }
      std::printf(
          "%s, order %d (%d softened pairs): relative difference from double: acceleration max %.2e "
          "rms %.2e, potential max %.2e\n",
          set.name, order, softened, worst.a, worst.a_rms, worst.phi);
      expect_float_accuracy(worst, std::string(set.name) + " order " + std::to_string(order));
    }
  }
  EXPECT_GT(tested, 0);
}

// P2P alone, with every pair overlapping (all softened, both branches of the spline) or none.
TEST(TreeKernels, SoftenedPairsMatchTheSpline) {
  for (const KernelSet& set : kernel_sets()) {
    if (!set.supported) continue;
    for (float scale : {0.0f, 1.0f, 3.0f}) {  // radii x scale: no overlaps, some, all
      Scene scene(45, 6, 3);
      for (auto& r : scene.radius) r *= scale;
      for (int i = 0; i < scene.targets.n; ++i) scene.targets.radius[i] *= scale;
      scene.targets.pad();
      const Result ref = reference(scene, {}, 4);
      const Difference d = compare(run(set.get(), scene, {}, 4, true), ref);
      std::printf(
          "%s, radii x %.0f (%d of %zu pairs softened): acceleration max %.2e rms %.2e, potential max "
          "%.2e\n",
          set.name, scale, ref.softened_pairs, scene.x.size() * 45, d.a, d.a_rms, d.phi);
      expect_float_accuracy(d, set.name);
    }
  }
}

TEST(TreeKernels, KernelSetsAgreeWithEachOther) {
  std::vector<std::pair<const char*, Result>> results;
  const Scene scene(61, 14, 42);
  const Cells cells(4, 60, 43);
  for (const KernelSet& set : kernel_sets())
    if (set.supported) results.emplace_back(set.name, run(set.get(), scene, cells.refs, 4, true));
  for (std::size_t k = 1; k < results.size(); ++k) {
    const Difference d = compare(results[k].second, results[0].second);
    std::printf("%s vs %s: acceleration max %.2e rms %.2e, potential max %.2e\n", results[k].first,
                results[0].first, d.a, d.a_rms, d.phi);
    expect_float_accuracy(d, results[k].first);
  }
}

// Without potentials the accelerations are the same and phi is left alone; the kernels add to what the
// targets already hold.
TEST(TreeKernels, PotentialFlagAndAccumulation) {
  for (const KernelSet& set : kernel_sets()) {
    if (!set.supported) continue;
    const Kernels& k = set.get();
    const Scene scene(30, 8, 5);
    const Cells cells(3, 20, 6);
    const Result with = run(k, scene, cells.refs, 3, true);
    const Result without = run(k, scene, cells.refs, 3, false);
    for (std::size_t i = 0; i < with.a.size(); ++i) {
      EXPECT_LE((with.a[i] - without.a[i]).norm(), 1e-6 * with.a[i].norm()) << set.name;
      EXPECT_EQ(without.phi[i], 0.0) << set.name;
    }
    GroupTargets t = scene.targets;
    for (int pass = 0; pass < 2; ++pass) {
      k.p2p(t, scene.sources(), scene.leaves, true);
      k.m2p(t, cells.refs, 3, true);
    }
    const Result twice = read(t);
    for (std::size_t i = 0; i < with.a.size(); ++i) {
      EXPECT_LE((twice.a[i] - 2.0 * with.a[i]).norm(), 1e-6 * with.a[i].norm()) << set.name;
      EXPECT_NEAR(twice.phi[i], 2.0 * with.phi[i], 1e-6 * std::abs(with.phi[i])) << set.name;
    }
  }
}

// The run-time choice is the best this CPU has (unless GRAVEL_SIMD forces one).
TEST(TreeKernels, DispatchPicksTheBestSupportedSet) {
  const char* forced = std::getenv("GRAVEL_SIMD");
  const char* expected = "sse2";
  for (const KernelSet& set : kernel_sets())
    if (set.supported) {
      expected = set.name;
      break;
    }
  if (forced) expected = forced;
  EXPECT_STREQ(gravity::detail::best_kernels().isa, expected);
}
