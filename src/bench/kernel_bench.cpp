#include "kernel_bench.hpp"

#include <algorithm>
#include <cmath>

#include "gravel/core/rng.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/gravity/interaction_list.hpp"
#include "gravel/gravity/multipoles.hpp"

namespace gravel::bench {

namespace detail {  // p2p_double.cpp
void p2p_double(const double* tx, const double* ty, const double* tz, std::size_t n_targets, const double* sx,
                const double* sy, const double* sz, const double* sm, std::size_t n_sources, double* ax,
                double* ay, double* az);
}

namespace {

using namespace gravity::detail;
using detail::p2p_double;

struct Scene {
  GroupTargets targets;
  std::vector<float> x, y, z, m, r;  // sources, relative to their leaf centre (the leaf is at the origin)
  std::vector<LeafRef> leaves;
  std::vector<float> g;
  std::vector<CellRef> cells;
};

Scene make_scene() {
  Scene s;
  Rng rng(7);
  constexpr int n_targets = 64, n_sources = 640, n_cells = 200;
  s.targets.reset(n_targets);
  for (int i = 0; i < n_targets; ++i) {
    s.targets.x[i] = float(rng.uniform(-0.5, 0.5)), s.targets.y[i] = float(rng.uniform(-0.5, 0.5));
    s.targets.z[i] = float(rng.uniform(-0.5, 0.5));
  }
  for (int j = 0; j < n_sources; ++j) {
    s.x.push_back(float(rng.uniform(-4, 4))), s.y.push_back(float(rng.uniform(-4, 4)));
    s.z.push_back(float(rng.uniform(-4, 4))), s.m.push_back(float(rng.uniform(0.5, 1.5)));
    s.r.push_back(0.0f);
  }
  for (int l = 0; l < n_sources / 16; ++l) s.leaves.push_back({0.0f, 0.0f, 0.0f, std::uint32_t(16 * l), 16});
  // Cells: random clusters' real moments, at distances 3..10 cell sizes.
  s.g.resize(static_cast<std::size_t>(gravity::terms::n_gradient_coefficients) * n_cells);
  for (int c = 0; c < n_cells; ++c) {
    gravity::RawMoments raw{};
    double mass = 0.0, b = 0.0;
    for (int k = 0; k < 16; ++k) {
      const double d[3] = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
      gravity::add_particle(raw, 1.0, d);
      mass += 1.0;
      b = std::max(b, std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
    }
    gravity::kernel_coefficients(raw, 4, mass, b, &s.g[c * gravity::terms::n_gradient_coefficients]);
    const double dist = rng.uniform(3.0, 10.0) * b;
    s.cells.push_back({float(dist), float(rng.uniform(-b, b)), float(rng.uniform(-b, b)), float(mass),
                       float(b), &s.g[c * gravity::terms::n_gradient_coefficients]});
  }
  return s;
}

/// Calls run() repeatedly for about `seconds`; returns calls per second.
template <class F>
double rate(F&& run, double seconds) {
  Stopwatch clock;
  long calls = 0;
  while (clock.seconds() < seconds || calls < 3) {
    run();
    ++calls;
  }
  return double(calls) / clock.seconds();
}

}  // namespace

KernelBenchmark benchmark_kernels(double seconds) {
  Scene s = make_scene();
  const SourceParticles sources{s.x.data(), s.y.data(), s.z.data(), s.m.data(), s.r.data()};
  KernelBenchmark out;
  out.best_isa = best_kernels().isa;
  const double p2p_pairs = 64.0 * double(s.x.size());
  const double m2p_pairs = 64.0 * double(s.cells.size());
  std::vector<const Kernels*> sets = {&kernels_sse2()};
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) sets.push_back(&kernels_avx2());
  if (__builtin_cpu_supports("avx512f")) sets.push_back(&kernels_avx512());
  for (const Kernels* k : sets) {
    out.rates.push_back(
        {"p2p", k->isa, p2p_pairs * rate([&] { k->p2p(s.targets, sources, s.leaves, false); }, seconds)});
    for (int order = 1; order <= 4; ++order)
      out.rates.push_back({"m2p order " + std::to_string(order), k->isa,
                           m2p_pairs * rate([&] { k->m2p(s.targets, s.cells, order, false); }, seconds)});
  }
  // The same P2P in double with an exact square root: the price of the precision.
  std::vector<double> tx(64), ty(64), tz(64), sx(s.x.begin(), s.x.end()), sy(s.y.begin(), s.y.end()),
      sz(s.z.begin(), s.z.end()), sm(s.m.begin(), s.m.end()), ax(64), ay(64), az(64);
  for (int i = 0; i < 64; ++i) tx[i] = s.targets.x[i], ty[i] = s.targets.y[i], tz[i] = s.targets.z[i];
  out.rates.push_back(
      {"p2p double", __builtin_cpu_supports("avx512f") ? "avx512 (compiler-vectorised)" : "scalar",
       p2p_pairs * rate(
                       [&] {
                         p2p_double(tx.data(), ty.data(), tz.data(), 64, sx.data(), sy.data(), sz.data(),
                                    sm.data(), sx.size(), ax.data(), ay.data(), az.data());
                       },
                       seconds)});

  // Accuracy of the float kernels: one pass against double references on the same inputs.
  const Kernels& best = best_kernels();
  s.targets.reset(64);
  for (int i = 0; i < 64; ++i)
    s.targets.x[i] = float(tx[i]), s.targets.y[i] = float(ty[i]), s.targets.z[i] = float(tz[i]);
  std::fill(ax.begin(), ax.end(), 0.0), std::fill(ay.begin(), ay.end(), 0.0),
      std::fill(az.begin(), az.end(), 0.0);
  best.p2p(s.targets, sources, s.leaves, false);
  p2p_double(tx.data(), ty.data(), tz.data(), 64, sx.data(), sy.data(), sz.data(), sm.data(), sx.size(),
             ax.data(), ay.data(), az.data());
  for (int i = 0; i < 64; ++i) {
    const double d = std::hypot(s.targets.ax[i] - ax[i], s.targets.ay[i] - ay[i], s.targets.az[i] - az[i]);
    out.p2p_float_vs_double = std::max(out.p2p_float_vs_double, d / std::hypot(ax[i], ay[i], az[i]));
  }
  s.targets.reset(64);
  for (int i = 0; i < 64; ++i)
    s.targets.x[i] = float(tx[i]), s.targets.y[i] = float(ty[i]), s.targets.z[i] = float(tz[i]);
  best.m2p(s.targets, s.cells, 4, false);
  for (int i = 0; i < 64; ++i) {
    double a[3] = {0, 0, 0};
    for (const CellRef& c : s.cells) {
      const double x[3] = {tx[i] - c.x, ty[i] - c.y, tz[i] - c.z};
      double ac[3], phi;
      gravity::evaluate_reference(c.g, c.mass, c.size, 4, x, ac, phi);
      for (int k = 0; k < 3; ++k) a[k] += ac[k];
    }
    const double d = std::hypot(s.targets.ax[i] - a[0], s.targets.ay[i] - a[1], s.targets.az[i] - a[2]);
    out.m2p_float_vs_double = std::max(out.m2p_float_vs_double, d / std::hypot(a[0], a[1], a[2]));
  }
  return out;
}

}  // namespace gravel::bench
