// gravity (kernel interface): what the tree walk hands to the kernels for one group of target particles —
// the opened leaves (P2P) and the accepted cells (M2P), as references to precomputed float data — and the
// kernels' entry points, one set per instruction set. Public only so that bench/ (`gravel bench kernels`)
// and the kernel tests can drive the kernels alone; physics modules use tree_gravity.hpp, never this.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace gravel::gravity::detail {

/// Target columns are padded to a multiple of this (the widest SIMD type: 16 floats).
inline constexpr std::size_t kPad = 16;

/// The particles of one group, in float relative to the group's centre, and their accumulated field
/// (without the factor G).
struct GroupTargets {
  std::vector<float> x, y, z, radius, ax, ay, az, phi;
  std::vector<std::int32_t> index;  // the particle's index among the sources: its pair with itself is skipped
  int n = 0;
  int padded = 0;

  void reset(int count) {
    n = count;
    padded = static_cast<int>((static_cast<std::size_t>(count) + kPad - 1) / kPad * kPad);
    for (auto* v : {&x, &y, &z, &radius, &ax, &ay, &az, &phi})
      v->assign(static_cast<std::size_t>(padded), 0.0f);
    index.assign(static_cast<std::size_t>(padded), -1);
  }
  /// Fills the padding with copies of the first target. Their results are thrown away; copies (rather
  /// than points far away) keep every lane's arithmetic in the normal float range: denormal numbers in a
  /// padded lane would cost microcode assists of ~100 cycles per instruction.
  void pad() {
    for (int i = n; i < padded; ++i)
      x[i] = x[0], y[i] = y[0], z[i] = z[0], radius[i] = radius[0], index[i] = index[0];
  }
};

/// Every particle's position relative to the centre of its leaf (float), mass and radius, in tree order:
/// a source leaf is its float offset plus these, so no per-group copies of source particles are made.
struct SourceParticles {
  const float* x;
  const float* y;
  const float* z;
  const float* mass;
  const float* radius;
};

/// An opened leaf: its centre relative to the group's centre, and its particle range (indices among the
/// sources, comparable with GroupTargets::index).
struct LeafRef {
  float ox, oy, oz;
  std::uint32_t first, count;
};

/// An accepted cell: centre of mass relative to the group's centre, mass, size b (b_max), and its kernel
/// coefficients (CellMoments::multipoles).
struct CellRef {
  float x, y, z, mass, size;
  const float* g;
};

/// One instruction set's kernels. They add to targets.ax/ay/az (and phi with `potential`).
struct Kernels {
  const char* isa;
  int width;  // floats per SIMD register
  void (*p2p)(GroupTargets& targets, const SourceParticles& sources, std::span<const LeafRef> leaves,
              bool potential);
  void (*m2p)(GroupTargets& targets, std::span<const CellRef> cells, int order, bool potential);
};

const Kernels& kernels_avx512();
const Kernels& kernels_avx2();
const Kernels& kernels_sse2();

/// The best kernels this CPU runs (AVX-512, else AVX2 + FMA, else SSE2), or those named by the
/// environment variable GRAVEL_SIMD ("avx512", "avx2", "sse2"), e.g. to test each against the reference.
const Kernels& best_kernels();

}  // namespace gravel::gravity::detail
