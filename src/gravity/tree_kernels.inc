// gravity (internal): the P2P and M2P kernels of the tree walk, written once against simd::Floats and
// compiled once per instruction set (tree_kernels_<isa>.cpp). Float arithmetic in coordinates relative to
// the group's centre. Vectorised over the targets (a register holds W targets); each source particle or
// cell is broadcast, so the walk only lists references and the kernels read precomputed data.
//
// Included after "simd.hpp" inside namespace gravel::gravity::detail::<isa>.

using namespace simd;  // fma, select, rsqrt, ... (the masks of some ISAs are raw intrinsic types: no ADL)
using V = simd::Floats;
constexpr int W = V::width;
#ifndef M2P_BLOCK
#define M2P_BLOCK 1
#endif

/// Spline-softened pair factors for the lanes in `soft` (overlapping spheres, T = R_i + R_j = 2h, u = r/h;
/// Monaghan & Lattanzio 1985, PHYSICS.md §2.10): replaces b (and g) there.
template <bool Potential>
inline void soften(const typename V::Mask soft, V m, V r2, V rinv, V T, V& b, V& g) {
  const V one(1.0f), two(2.0f);
  const V r = r2 * rinv;
  const V hinv = two * reciprocal(select(soft, T, one));
  const V hinv3 = hinv * hinv * hinv;
  const V u = r * hinv, u2 = u * u, u3 = u2 * u;
  const auto inner = u < one;
  const V b_in = hinv3 * (V(4.0f / 3.0f) - V(1.2f) * u2 + V(0.5f) * u3);
  const V b_out = hinv3 * (V(8.0f / 3.0f) - V(3.0f) * u + V(1.2f) * u2 - V(1.0f / 6.0f) * u3) -
                  V(1.0f / 15.0f) * rinv * rinv * rinv;
  b = select(soft, m * select(inner, b_in, b_out), b);
  if constexpr (Potential) {
    const V g_in = hinv * (V(2.0f / 3.0f) * u2 - V(0.3f) * u2 * u2 + V(0.1f) * u2 * u3 - V(1.4f));
    const V g_out = hinv * (V(4.0f / 3.0f) * u2 - u3 + V(0.3f) * u2 * u2 - V(1.0f / 30.0f) * u2 * u3 - V(1.6f) +
                            V(1.0f / 15.0f) * reciprocal(select(soft, u, one)));
    g = select(soft, m * select(inner, g_in, g_out), g);
  }
}

/// P2P for NV registers of targets starting at target t0, over every particle of every listed leaf.
template <int NV, bool Potential>
void p2p_block(GroupTargets& t, int t0, const SourceParticles& s, std::span<const LeafRef> leaves) {
  const V zero(0.0f);
  V tx[NV], ty[NV], tz[NV], tr[NV], ax[NV], ay[NV], az[NV], phi[NV];
  Indices ti[NV];
  for (int v = 0; v < NV; ++v) {
    tx[v] = V::load(&t.x[t0 + v * W]), ty[v] = V::load(&t.y[t0 + v * W]), tz[v] = V::load(&t.z[t0 + v * W]);
    tr[v] = V::load(&t.radius[t0 + v * W]);
    ti[v] = Indices::load(&t.index[t0 + v * W]);
    ax[v] = ay[v] = az[v] = phi[v] = zero;
  }
  for (const LeafRef& leaf : leaves) {
    const float* lx = s.x + leaf.first;
    const float* ly = s.y + leaf.first;
    const float* lz = s.z + leaf.first;
    const float* lm = s.mass + leaf.first;
    const float* lr = s.radius + leaf.first;
    for (std::uint32_t j = 0; j < leaf.count; ++j) {
      const V sx(leaf.ox + lx[j]), sy(leaf.oy + ly[j]), sz(leaf.oz + lz[j]), m(lm[j]), rs(lr[j]);
      const Indices self = Indices::broadcast(static_cast<std::int32_t>(leaf.first + j));
      for (int v = 0; v < NV; ++v) {
        const V dx = sx - tx[v], dy = sy - ty[v], dz = sz - tz[v];
        const V r2 = fma(dx, dx, fma(dy, dy, dz * dz));
        const auto nonzero = r2 > zero;  // coincident pairs (the self pair too): no Newtonian term
        const V rinv = select(nonzero, rsqrt(r2), zero);
        V b = m * rinv * rinv * rinv;
        V g = zero - m * rinv;
        const V T = tr[v] + rs;
        // Overlapping spheres, including distinct coincident ones (r = 0, T > 0): their force vanishes
        // (dx = 0) but their softened potential does not. A particle's pair with itself is no pair at all.
        const auto soft = mask_and_not(r2 < T * T, equal(ti[v], self));
        if (any(soft)) soften<Potential>(soft, m, r2, rinv, T, b, g);
        ax[v] = fma(b, dx, ax[v]);
        ay[v] = fma(b, dy, ay[v]);
        az[v] = fma(b, dz, az[v]);
        if constexpr (Potential) phi[v] += g;
      }
    }
  }
  for (int v = 0; v < NV; ++v) {
    (V::load(&t.ax[t0 + v * W]) + ax[v]).store(&t.ax[t0 + v * W]);
    (V::load(&t.ay[t0 + v * W]) + ay[v]).store(&t.ay[t0 + v * W]);
    (V::load(&t.az[t0 + v * W]) + az[v]).store(&t.az[t0 + v * W]);
    if constexpr (Potential) (V::load(&t.phi[t0 + v * W]) + phi[v]).store(&t.phi[t0 + v * W]);
  }
}

template <bool Potential>
void p2p_kernel(GroupTargets& t, const SourceParticles& s, std::span<const LeafRef> leaves) {
  // Up to 4 registers of targets per pass over the sources (the sources are read once per pass).
  for (int t0 = 0; t0 < t.padded;) {
    const int left = (t.padded - t0) / W;
    switch (left >= 4 ? 4 : left) {
      case 4: p2p_block<4, Potential>(t, t0, s, leaves); t0 += 4 * W; break;
      case 3: p2p_block<3, Potential>(t, t0, s, leaves); t0 += 3 * W; break;
      case 2: p2p_block<2, Potential>(t, t0, s, leaves); t0 += 2 * W; break;
      default: p2p_block<1, Potential>(t, t0, s, leaves); t0 += W; break;
    }
  }
}

/// M2P, orders 1..4 (tree/multipoles.hpp): with u = x / r, rho = b / r, d_n = (-1)^n (2n-1)!!,
///   a = (m / r^2) [u (-1 + sum_n rho^n d_{n+1} Q_n(u)) + sum_n rho^n d_n grad Q_n(u)],
///   phi = -(m / r) (1 + sum_n rho^n d_n Q_n(u)).
/// NV registers of targets at a time: independent work for the out-of-order core, and every cell's
/// coefficients broadcast once for all of them.
template <int Order, bool Potential, int NV>
void m2p_block(GroupTargets& t, int t0, std::span<const CellRef> cells) {
  const V zero(0.0f), one(1.0f);
  V tx[NV], ty[NV], tz[NV], ax[NV], ay[NV], az[NV], phi[NV];
  for (int v = 0; v < NV; ++v) {
    tx[v] = V::load(&t.x[t0 + v * W]), ty[v] = V::load(&t.y[t0 + v * W]), tz[v] = V::load(&t.z[t0 + v * W]);
    ax[v] = ay[v] = az[v] = phi[v] = zero;
  }
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const CellRef& c = cells[k];
    if (k + 4 < cells.size()) {  // the coefficients are scattered through the tree: fetch ahead
      const char* next = reinterpret_cast<const char*>(cells[k + 4].g);
      for (int line = 0; line < 4; ++line) __builtin_prefetch(next + 64 * line);
    }
    const V cx(c.x), cy(c.y), cz(c.z), m(c.mass), b(c.size);
    for (int v = 0; v < NV; ++v) {
      const V x = tx[v] - cx, y = ty[v] - cy, z = tz[v] - cz;  // field point minus centre of mass
      const V rinv = rsqrt(fma(x, x, fma(y, y, z * z)));        // r > r_open > 0 for an accepted cell
      const V ux = x * rinv, uy = y * rinv, uz = z * rinv;
      V s = zero - one;  // coefficient of u
      V ex = zero, ey = zero, ez = zero;
      V p = one;         // minus the potential, in units of m / r
      if constexpr (Order >= 2) {
        V grad[3][3], value[3];
        terms::field<Order>(c.g, ux, uy, uz, grad, value);
        const V rho = b * rinv;
        const V rho2 = rho * rho;
        const V w2 = rho2 * V(3.0f);  // d_2 = 3, d_3 = -15
        s = fma(rho2 * V(-15.0f), value[0], s);
        ex = w2 * grad[0][0], ey = w2 * grad[0][1], ez = w2 * grad[0][2];
        p = fma(w2, value[0], p);
        if constexpr (Order >= 3) {  // d_3 = -15, d_4 = 105
          const V rho3 = rho2 * rho;
          const V w3 = rho3 * V(-15.0f);
          s = fma(rho3 * V(105.0f), value[1], s);
          ex = fma(w3, grad[1][0], ex), ey = fma(w3, grad[1][1], ey), ez = fma(w3, grad[1][2], ez);
          p = fma(w3, value[1], p);
          if constexpr (Order >= 4) {  // d_4 = 105, d_5 = -945
            const V rho4 = rho2 * rho2;
            const V w4 = rho4 * V(105.0f);
            s = fma(rho4 * V(-945.0f), value[2], s);
            ex = fma(w4, grad[2][0], ex), ey = fma(w4, grad[2][1], ey), ez = fma(w4, grad[2][2], ez);
            p = fma(w4, value[2], p);
          }
        }
      }
      const V mono = m * rinv * rinv;
      ax[v] = fma(mono, fma(ux, s, ex), ax[v]);
      ay[v] = fma(mono, fma(uy, s, ey), ay[v]);
      az[v] = fma(mono, fma(uz, s, ez), az[v]);
      if constexpr (Potential) phi[v] = fma(zero - m * rinv, p, phi[v]);
    }
  }
  for (int v = 0; v < NV; ++v) {
    (V::load(&t.ax[t0 + v * W]) + ax[v]).store(&t.ax[t0 + v * W]);
    (V::load(&t.ay[t0 + v * W]) + ay[v]).store(&t.ay[t0 + v * W]);
    (V::load(&t.az[t0 + v * W]) + az[v]).store(&t.az[t0 + v * W]);
    if constexpr (Potential) (V::load(&t.phi[t0 + v * W]) + phi[v]).store(&t.phi[t0 + v * W]);
  }
}

template <int Order, bool Potential>
void m2p_kernel(GroupTargets& t, std::span<const CellRef> cells) {
  constexpr int block = M2P_BLOCK;
  int t0 = 0;
  for (; t0 + block * W <= t.padded; t0 += block * W) m2p_block<Order, Potential, block>(t, t0, cells);
  for (; t0 < t.padded; t0 += W) m2p_block<Order, Potential, 1>(t, t0, cells);
}

void p2p(GroupTargets& t, const SourceParticles& s, std::span<const LeafRef> leaves, bool potential) {
  potential ? p2p_kernel<true>(t, s, leaves) : p2p_kernel<false>(t, s, leaves);
}

void m2p(GroupTargets& t, std::span<const CellRef> cells, int order, bool potential) {
  const auto run = [&]<int Order>() {
    potential ? m2p_kernel<Order, true>(t, cells) : m2p_kernel<Order, false>(t, cells);
  };
  switch (order) {
    case 1: run.template operator()<1>(); break;
    case 2: run.template operator()<2>(); break;
    case 3: run.template operator()<3>(); break;
    default: run.template operator()<4>(); break;
  }
}

const Kernels& table() {
  static const Kernels k{simd::isa_name, W, &p2p, &m2p};
  return k;
}
