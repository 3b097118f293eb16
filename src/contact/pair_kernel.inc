// The pair kernel's body, included once per instruction set (pair_kernel_<isa>.cpp) inside a namespace of
// its own. The same equations as dem::contact_response (PHYSICS.md §2.1-2.6), written as a sequence of
// stages over a block of pairs, each stage a loop over the block's lanes that the compiler vectorises
// (every branch a select). Slots that are off skip their stage.
//
// Two differences from the reference, both at round-off level: the spring transport rotates by cos/sin
// from polynomials (|error| < 1e-16 after range reduction) and carries the old normal onto the new one
// with the unnormalised Rodrigues form c v + k x v + (k.v) k / (1 + c), which needs no square root.

#include <cmath>
#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace {

// Touching pairs per block of the law: 16, so that a block's columns take 10 KB of the L1 (32 would take
// 20), beside the bodies asked for ahead; 32 measures no faster (docs/performance.md).
constexpr int kBlock = 16;

/// Round to nearest for |x| < 2^51 (no libm call, so that it vectorises).
inline double round_nearest(double x) {
  constexpr double shifter = 6755399441055744.0;  // 1.5 * 2^52
  return (x + shifter) - shifter;
}

/// cos and sin of any angle: reduction to [-pi/4, pi/4] by quadrants, then Taylor polynomials (through
/// r^16 and r^15, below 1e-16 on that interval).
inline void cos_sin(double angle, double& c, double& s) {
  constexpr double two_over_pi = 0.63661977236758134308;
  constexpr double half_pi_hi = 1.5707963267948966192;     // double nearest pi/2
  constexpr double half_pi_lo = 6.123233995736766036e-17;  // pi/2 - half_pi_hi
  const double q = round_nearest(angle * two_over_pi);
  const double r = (angle - q * half_pi_hi) - q * half_pi_lo;
  const double r2 = r * r;
  const double sr = r + r * r2 * (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 * (1.0 / 362880 +
                    r2 * (-1.0 / 39916800 + r2 * (1.0 / 6227020800 + r2 * (-1.0 / 1307674368000.0)))))));
  const double cr = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24 + r2 * (-1.0 / 720 + r2 * (1.0 / 40320 + r2 * (-1.0 / 3628800 +
                    r2 * (1.0 / 479001600 + r2 * (-1.0 / 87178291200.0 + r2 * (1.0 / 20922789888000.0))))))));
  const double quadrant = q - 4.0 * round_nearest((q - 1.5) * 0.25);  // q mod 4: 0, 1, 2 or 3
  const bool odd = quadrant == 1.0 || quadrant == 3.0;
  const double sin_sign = quadrant >= 2.0 ? -1.0 : 1.0;
  const double cos_sign = (quadrant == 1.0 || quadrant == 2.0) ? -1.0 : 1.0;
  s = sin_sign * (odd ? cr : sr);
  c = cos_sign * (odd ? sr : cr);
}

/// The fields of one block, one array per quantity.
struct Block {
  // Bodies a and b (predicted velocities and spins; half-step spins).
  alignas(64) double xa[kBlock], ya[kBlock], za[kBlock], xb[kBlock], yb[kBlock], zb[kBlock];
  alignas(64) double vxa[kBlock], vya[kBlock], vza[kBlock], vxb[kBlock], vyb[kBlock], vzb[kBlock];
  alignas(64) double wxa[kBlock], wya[kBlock], wza[kBlock], wxb[kBlock], wyb[kBlock], wzb[kBlock];
  alignas(64) double hxa[kBlock], hya[kBlock], hza[kBlock], hxb[kBlock], hyb[kBlock], hzb[kBlock];
  alignas(64) double ra[kBlock], rb[kBlock], ma[kBlock], mb[kBlock];
  // The pairs' histories, gathered here and scattered back, so that the stages touch only the block.
  alignas(64) double shx[kBlock], shy[kBlock], shz[kBlock], nox[kBlock], noy[kBlock], noz[kBlock];
  alignas(64) double rox[kBlock], roy[kBlock], roz[kBlock], twist[kBlock];
  // Geometry and motion.
  alignas(64) double nx[kBlock], ny[kBlock], nz[kBlock], overlap[kBlock], la[kBlock], lb[kBlock];
  alignas(64) double rstar[kBlock], sqrt_mu[kBlock];
  alignas(64) double ux[kBlock], uy[kBlock], uz[kBlock], utx[kBlock], uty[kBlock], utz[kBlock];
  alignas(64) double fn_size[kBlock];  // |F_N| before cohesion (the friction limits)
  // The friction stages' trial values: force, rolling rate, the spring's size before, the slip scale.
  alignas(64) double ftx[kBlock], fty[kBlock], ftz[kBlock], rrx[kBlock], rry[kBlock], rrz[kBlock];
  alignas(64) double old2[kBlock], scale[kBlock];
  // Transport of the springs: rotation about the mean normal, then old normal onto new.
  alignas(64) double mx[kBlock], my[kBlock], mz[kBlock], cos1[kBlock], sin1[kBlock];
  alignas(64) double kx[kBlock], ky[kBlock], kz[kBlock], c2[kBlock], inv1c[kBlock];
  // Results.
  alignas(64) double fx[kBlock], fy[kBlock], fz[kBlock];
  alignas(64) double tax[kBlock], tay[kBlock], taz[kBlock], tbx[kBlock], tby[kBlock], tbz[kBlock];
  alignas(64) double dissipated[kBlock], stored[kBlock];  // as dem::Response
  alignas(64) double held[kBlock];  // as dem::History::energy
};

/// v <- the two transport rotations of lane l (v a spring vector).
inline void transport(const Block& B, int l, double& vx, double& vy, double& vz) {
  // 1. About the mean normal m by the angle (Rodrigues, unit axis).
  {
    const double c = B.cos1[l], s = B.sin1[l], kx = B.mx[l], ky = B.my[l], kz = B.mz[l];
    const double dot = kx * vx + ky * vy + kz * vz;
    const double cx = ky * vz - kz * vy, cy = kz * vx - kx * vz, cz = kx * vy - ky * vx;
    const double t = (1.0 - c) * dot;
    vx = c * vx + s * cx + t * kx;
    vy = c * vy + s * cy + t * ky;
    vz = c * vz + s * cz + t * kz;
  }
  // 2. The old normal onto the new: axis k = n_old x n (unnormalised), cos c = n.n_old.
  {
    const double c = B.c2[l], kx = B.kx[l], ky = B.ky[l], kz = B.kz[l];
    const double dot = kx * vx + ky * vy + kz * vz;
    const double cx = ky * vz - kz * vy, cy = kz * vx - kx * vz, cz = kx * vy - ky * vx;
    const double t = dot * B.inv1c[l];
    vx = c * vx + cx + t * kx;
    vy = c * vy + cy + t * ky;
    vz = c * vz + cz + t * kz;
  }
}

/// The cohesive force F_c = c (2 beta R*)^2 as a coefficient of R*^2 (zero without cohesion).
inline double cohesion_per_r_star2(const gravel::dem::Law& law) {
  return law.cohesion ? law.cohesion_c * 4.0 * law.beta_c * law.beta_c : 0.0;
}

/// Asks for both cache lines of body i.
inline void prefetch_body(const double* bodies, std::size_t i) {
  __builtin_prefetch(bodies + gravel::contact::kBodyDoubles * i);
  __builtin_prefetch(bodies + gravel::contact::kBodyDoubles * i + 8);
}

/// The partner of a candidate pair is often far in memory: both its lines are asked for this many
/// candidates early, about a DRAM latency ahead of the touch test, which sees only the pairs in contact or
/// awake (nearer is slower, farther no faster: docs/performance.md). The law reads them too.
inline constexpr std::size_t kTouchAhead = 64;

/// Asks for the history record at position p (one or two cache lines).
inline void prefetch_record(const double* records, std::size_t p) {
  const double* h = records + p * gravel::contact::kHistoryDoubles;
  __builtin_prefetch(h);
  __builtin_prefetch(h + gravel::contact::kHistoryDoubles - 1);
}

#if defined(__AVX2__)
/// c[f] = (r[0][f], ..., r[3][f]): four rows of four doubles as four columns (its own inverse).
inline void transpose4(const __m256d* r, __m256d* c) {
  const __m256d t0 = _mm256_unpacklo_pd(r[0], r[1]), t1 = _mm256_unpackhi_pd(r[0], r[1]);
  const __m256d t2 = _mm256_unpacklo_pd(r[2], r[3]), t3 = _mm256_unpackhi_pd(r[2], r[3]);
  c[0] = _mm256_permute2f128_pd(t0, t2, 0x20), c[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
  c[2] = _mm256_permute2f128_pd(t0, t2, 0x31), c[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}

/// pshufb patterns that move the 32-bit lanes set in a 4-bit mask to the front, in order (AVX2 has no
/// compress instruction).
struct CompressTable {
  alignas(16) std::uint8_t pattern[16][16];
};
constexpr CompressTable make_compress_table() {
  CompressTable t{};
  for (int mask = 0; mask < 16; ++mask) {
    int out = 0;
    for (int lane = 0; lane < 4; ++lane) {
      if (((mask >> lane) & 1) == 0) continue;
      for (int byte = 0; byte < 4; ++byte) t.pattern[mask][4 * out + byte] = static_cast<std::uint8_t>(4 * lane + byte);
      ++out;
    }
    for (int byte = 4 * out; byte < 16; ++byte) t.pattern[mask][byte] = 0x80;  // zero
  }
  return t;
}
inline constexpr CompressTable kCompress = make_compress_table();

/// Appends the lanes of `values` set in `mask` (4 bits) to list[n...] (writes 4 entries), n counted up.
inline void compress4(__m128i values, unsigned mask, std::uint32_t* list, int& n) {
  const __m128i pattern = _mm_load_si128(reinterpret_cast<const __m128i*>(kCompress.pattern[mask]));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(list + n), _mm_shuffle_epi8(values, pattern));
  n += __builtin_popcount(mask);
}

/// Four doubles from offset `at` of four records (row j at base + stride * index[j] + at), as columns
/// stored to c0 + l, ..., c3 + l (c2 and c3 may be null: not stored). Always inlined, so that the
/// null tests fold away.
[[gnu::always_inline]] inline void gather4(const double* base, std::size_t stride, const std::uint32_t* index, int at,
                                           int l, double* c0, double* c1, double* c2, double* c3) {
  __m256d row[4], col[4];
  for (int j = 0; j < 4; ++j) row[j] = _mm256_loadu_pd(base + stride * index[j] + at);
  transpose4(row, col);
  _mm256_store_pd(c0 + l, col[0]), _mm256_store_pd(c1 + l, col[1]);
  if (c2 != nullptr) _mm256_store_pd(c2 + l, col[2]);
  if (c3 != nullptr) _mm256_store_pd(c3 + l, col[3]);
}

/// The rows of lanes l..l + 3 of four columns: row[j] = (c0[l + j], c1[l + j], c2[l + j], c3[l + j]).
[[gnu::always_inline]] inline void rows4(const double* c0, const double* c1, const double* c2, const double* c3, int l,
                                         __m256d* row) {
  const __m256d col[4] = {_mm256_load_pd(c0 + l), _mm256_load_pd(c1 + l), _mm256_load_pd(c2 + l),
                          _mm256_load_pd(c3 + l)};
  transpose4(col, row);
}
#endif

/// Lanes [0, count) of the block: the bodies and histories of pairs idx[0..count).
inline void gather(Block& B, const double* __restrict bodies, const double* __restrict records,
                   const std::uint32_t* __restrict slot, const std::uint32_t* __restrict pa,
                   const std::uint32_t* __restrict pb, const std::uint32_t* idx, int count) {
  using namespace gravel::contact;
  int first = 0;
#if defined(__AVX2__)
  // Four lanes at a time, each record read as 4-double rows and turned into columns (vgatherdpd is slow
  // on AMD, and the compiler's scalar gathers insert one element at a time). The AVX-512 build too: eight
  // lanes of whole-line masked loads transposed by permutes, with scalar sums and stores in finish, are
  // slower on an AVX-512 AMD EPYC (docs/performance.md).
  static_assert(kBodyDoubles == 16 && kNormalX == 3 && kRollZ == 8);
  for (; first + 4 <= count; first += 4) {
    std::uint32_t ia[4], ib[4], is[4];
    for (int j = 0; j < 4; ++j) ia[j] = pa[idx[first + j]], ib[j] = pb[idx[first + j]], is[j] = slot[idx[first + j]];
    const int l = first;
    gather4(bodies, kBodyDoubles, ia, 0, l, B.xa, B.ya, B.za, B.ra);
    gather4(bodies, kBodyDoubles, ia, 4, l, B.vxa, B.vya, B.vza, B.ma);
    gather4(bodies, kBodyDoubles, ia, 8, l, B.wxa, B.wya, B.wza, B.hxa);
    gather4(bodies, kBodyDoubles, ia, 12, l, B.hya, B.hza, nullptr, nullptr);
    gather4(bodies, kBodyDoubles, ib, 0, l, B.xb, B.yb, B.zb, B.rb);
    gather4(bodies, kBodyDoubles, ib, 4, l, B.vxb, B.vyb, B.vzb, B.mb);
    gather4(bodies, kBodyDoubles, ib, 8, l, B.wxb, B.wyb, B.wzb, B.hxb);
    gather4(bodies, kBodyDoubles, ib, 12, l, B.hyb, B.hzb, nullptr, nullptr);
    gather4(records, kHistoryDoubles, is, 0, l, B.shx, B.shy, B.shz, B.nox);
    gather4(records, kHistoryDoubles, is, 4, l, B.noy, B.noz, B.rox, B.roy);
    // The last two fields as 2-double rows: four doubles from field 8 would read past the last record.
    __m128d row[4];
    for (int j = 0; j < 4; ++j) row[j] = _mm_loadu_pd(records + kHistoryDoubles * static_cast<std::size_t>(is[j]) + kRollZ);
    _mm256_store_pd(B.roz + first, _mm256_set_m128d(_mm_unpacklo_pd(row[2], row[3]), _mm_unpacklo_pd(row[0], row[1])));
    _mm256_store_pd(B.twist + first, _mm256_set_m128d(_mm_unpackhi_pd(row[2], row[3]), _mm_unpackhi_pd(row[0], row[1])));
  }
#endif
#pragma omp simd
  for (int l = first; l < count; ++l) {
    const int a = kBodyDoubles * pa[idx[l]], b = kBodyDoubles * pb[idx[l]];  // < 2^31: ssdem.cpp limits the bodies
    B.xa[l] = bodies[a], B.ya[l] = bodies[a + 1], B.za[l] = bodies[a + 2], B.ra[l] = bodies[a + 3];
    B.vxa[l] = bodies[a + 4], B.vya[l] = bodies[a + 5], B.vza[l] = bodies[a + 6], B.ma[l] = bodies[a + 7];
    B.wxa[l] = bodies[a + 8], B.wya[l] = bodies[a + 9], B.wza[l] = bodies[a + 10];
    B.hxa[l] = bodies[a + 11], B.hya[l] = bodies[a + 12], B.hza[l] = bodies[a + 13];
    B.xb[l] = bodies[b], B.yb[l] = bodies[b + 1], B.zb[l] = bodies[b + 2], B.rb[l] = bodies[b + 3];
    B.vxb[l] = bodies[b + 4], B.vyb[l] = bodies[b + 5], B.vzb[l] = bodies[b + 6], B.mb[l] = bodies[b + 7];
    B.wxb[l] = bodies[b + 8], B.wyb[l] = bodies[b + 9], B.wzb[l] = bodies[b + 10];
    B.hxb[l] = bodies[b + 11], B.hyb[l] = bodies[b + 12], B.hzb[l] = bodies[b + 13];
  }
#pragma omp simd
  for (int l = first; l < count; ++l) {
    const std::size_t h = static_cast<std::size_t>(slot[idx[l]]) * kHistoryDoubles;
    B.shx[l] = records[h + kShearX], B.shy[l] = records[h + kShearY], B.shz[l] = records[h + kShearZ];
    B.nox[l] = records[h + kNormalX], B.noy[l] = records[h + kNormalY], B.noz[l] = records[h + kNormalZ];
    B.rox[l] = records[h + kRollX], B.roy[l] = records[h + kRollY], B.roz[l] = records[h + kRollZ];
    B.twist[l] = records[h + kTwist];
  }
}

/// The law for all kBlock lanes: forces, torques, energies and the new springs, all in the block. Always
/// the whole block (whole_block pads a short one): its vector loops then have no scalar remainder, whose
/// contractions into FMAs can round otherwise, so a pair's result does not depend on its lane — the bits
/// that domain.reproducible needs from other pair orders.
/// `law` is the caller's own copy (evaluate_pairs, sweep_pairs): the vectoriser must see that no store into
/// the block changes it. cohesion: cohesion_per_r_star2(law).
inline void apply_law(const gravel::dem::Law& law, double dt, double cohesion, Block& B) {
  using gravel::dem::rolling_scaled;
  using gravel::dem::twisting_scaled;
  constexpr int count = kBlock;
  const double k_n = law.k_n, normal_damping = law.normal_damping;
  const double k_t = law.k_t, tangential_damping = law.tangential_damping, mu_s = law.mu_s;
  const bool cundall_strack = law.cundall_strack;
  const double mu_r = law.mu_r, beta_r = law.beta_r, mu_t = law.mu_t, beta_t = law.beta_t;
  // Geometry, surface velocity, normal force and cohesion (§2.1, 2.2, 2.6).
#pragma omp simd
  for (int l = 0; l < count; ++l) {
    const double dx = B.xb[l] - B.xa[l], dy = B.yb[l] - B.ya[l], dz = B.zb[l] - B.za[l];
    const double d2 = dx * dx + dy * dy + dz * dz;
    const double d = std::sqrt(d2), inv = 1.0 / d;
    const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
    const double sum = B.ra[l] + B.rb[l];
    const double ov = sum - d;
    const double la = (B.ra[l] * B.ra[l] - B.rb[l] * B.rb[l] + d2) * (0.5 * inv);
    const double lb = d - la;
    B.nx[l] = nx, B.ny[l] = ny, B.nz[l] = nz, B.overlap[l] = ov, B.la[l] = la, B.lb[l] = lb;
    B.rstar[l] = B.ra[l] * B.rb[l] / sum;
    const double mu = B.ma[l] * B.mb[l] / (B.ma[l] + B.mb[l]);
    B.sqrt_mu[l] = std::sqrt(mu);
    // u = (v_b - v_a) - l_b (w_b x n) - l_a (w_a x n)
    const double wbx = B.wyb[l] * nz - B.wzb[l] * ny, wby = B.wzb[l] * nx - B.wxb[l] * nz, wbz = B.wxb[l] * ny - B.wyb[l] * nx;
    const double wax = B.wya[l] * nz - B.wza[l] * ny, way = B.wza[l] * nx - B.wxa[l] * nz, waz = B.wxa[l] * ny - B.wya[l] * nx;
    const double ux = (B.vxb[l] - B.vxa[l]) - lb * wbx - la * wax;
    const double uy = (B.vyb[l] - B.vya[l]) - lb * wby - la * way;
    const double uz = (B.vzb[l] - B.vza[l]) - lb * wbz - la * waz;
    const double un = ux * nx + uy * ny + uz * nz;
    B.ux[l] = ux, B.uy[l] = uy, B.uz[l] = uz;
    B.utx[l] = ux - un * nx, B.uty[l] = uy - un * ny, B.utz[l] = uz - un * nz;
    const double fn = -k_n * ov + normal_damping * B.sqrt_mu[l] * un;  // along n, unclipped
    B.fn_size[l] = std::abs(fn);
    const double fc = cohesion * B.rstar[l] * B.rstar[l];  // attractive: towards b
    const double stored = 0.5 * k_n * ov * ov - fc * ov;
    const double f_along = fn + fc;
    B.fx[l] = f_along * nx, B.fy[l] = f_along * ny, B.fz[l] = f_along * nz;
    B.dissipated[l] = normal_damping * B.sqrt_mu[l] * un * un * dt;  // the dashpot's work
    B.stored[l] = stored;
  }
  // The torques and the springs' energy start with the tangential stage, which assigns them (zeroing
  // them here and adding there compiles to rep stos); without it, from zero.
  if (!law.tangential) {
    for (int l = 0; l < count; ++l) {
      B.tax[l] = B.tay[l] = B.taz[l] = 0.0;
      B.tbx[l] = B.tby[l] = B.tbz[l] = 0.0;
      B.held[l] = 0.0;
    }
  }

  // The transport rotations, shared by the tangential and the rolling spring (§2.3 steps 1-2).
  if (law.tangential || law.rolling) {
#pragma omp simd
    for (int l = 0; l < count; ++l) {
      const double ox = B.nox[l], oy = B.noy[l], oz = B.noz[l];
      const double nx = B.nx[l], ny = B.ny[l], nz = B.nz[l];
      double mx = ox + nx, my = oy + ny, mz = oz + nz;
      const double mn2 = mx * mx + my * my + mz * mz;
      const double inv_m = mn2 > 0.0 ? 1.0 / std::sqrt(mn2) : 0.0;
      mx *= inv_m, my *= inv_m, mz *= inv_m;
      const double angle = 0.5 * dt * ((B.hxa[l] + B.hxb[l]) * mx + (B.hya[l] + B.hyb[l]) * my + (B.hza[l] + B.hzb[l]) * mz);
      B.mx[l] = mx, B.my[l] = my, B.mz[l] = mz, B.sin1[l] = angle;  // cos and sin in the next loop
      const bool fresh = ox == 0.0 && oy == 0.0 && oz == 0.0;  // a new contact: nothing to carry
      B.kx[l] = oy * nz - oz * ny, B.ky[l] = oz * nx - ox * nz, B.kz[l] = ox * ny - oy * nx;
      const double c2 = ox * nx + oy * ny + oz * nz;
      B.c2[l] = fresh ? 1.0 : c2;
      const double one_plus = 1.0 + c2;
      B.inv1c[l] = one_plus > 1e-12 ? 1.0 / one_plus : 0.0;
    }
    // The polynomials' long chains in a short loop of their own (many lanes in flight).
#pragma omp simd
    for (int l = 0; l < count; ++l) {
      double c, s;
      cos_sin(B.sin1[l], c, s);
      B.cos1[l] = c, B.sin1[l] = s;
    }
  }

  // Tangential spring, dashpot and Coulomb limit (§2.3), its torques (§2.5); then the rolling spring
  // (§2.4). Each in three loops: the trial spring and force; the slipping lanes' scale; the outcome. The
  // square root and division of the scale are on a chain of ~35 cycles: inside one long loop each lane
  // waits for its own (they would be the law's hottest instructions); in a short loop of their own many
  // are in flight. The slip tests compare squares, so a lane that sticks needs neither.
  if (law.tangential) {
#pragma omp simd
    for (int l = 0; l < count; ++l) {
      double sx = B.shx[l], sy = B.shy[l], sz = B.shz[l];
      B.old2[l] = sx * sx + sy * sy + sz * sz;  // kept by the transport (a rotation)
      transport(B, l, sx, sy, sz);
      sx += dt * B.utx[l], sy += dt * B.uty[l], sz += dt * B.utz[l];
      B.shx[l] = sx, B.shy[l] = sy, B.shz[l] = sz;
      const double c_t = tangential_damping * B.sqrt_mu[l];
      B.ftx[l] = k_t * sx + c_t * B.utx[l], B.fty[l] = k_t * sy + c_t * B.uty[l], B.ftz[l] = k_t * sz + c_t * B.utz[l];
    }
    if (cundall_strack) {
      // The force rescaled to the limit (and the spring to match).
#pragma omp simd
      for (int l = 0; l < count; ++l) {
        const double size2 = B.ftx[l] * B.ftx[l] + B.fty[l] * B.fty[l] + B.ftz[l] * B.ftz[l];
        const double limit = mu_s * B.fn_size[l];
        B.scale[l] = size2 > limit * limit ? limit / std::sqrt(size2) : 1.0;
      }
    } else {
      // pkdgrav: the spring lets go; the dashpot alone, capped at the limit: F = scale u_t.
#pragma omp simd
      for (int l = 0; l < count; ++l) {
        const double ut2 = B.utx[l] * B.utx[l] + B.uty[l] * B.uty[l] + B.utz[l] * B.utz[l];
        const double c_t = tangential_damping * B.sqrt_mu[l], limit = mu_s * B.fn_size[l];
        B.scale[l] = c_t * c_t * ut2 > limit * limit ? limit / std::sqrt(ut2) : c_t;
      }
    }
    const double inv_kt = k_t > 0.0 ? 1.0 / k_t : 0.0;
#pragma omp simd
    for (int l = 0; l < count; ++l) {
      const double utx = B.utx[l], uty = B.uty[l], utz = B.utz[l];
      const double c_t = tangential_damping * B.sqrt_mu[l], limit = mu_s * B.fn_size[l], scale = B.scale[l];
      double sx = B.shx[l], sy = B.shy[l], sz = B.shz[l], ftx = B.ftx[l], fty = B.fty[l], ftz = B.ftz[l];
      const bool slip = ftx * ftx + fty * fty + ftz * ftz > limit * limit;
      const bool cs = cundall_strack;
      // Cundall-Strack: the force rescaled to the limit, the spring to match; pkdgrav: the dashpot alone.
      const double slip_fx = cs ? ftx * scale : scale * utx, slip_fy = cs ? fty * scale : scale * uty;
      const double slip_fz = cs ? ftz * scale : scale * utz;
      sx = slip ? (cs ? (slip_fx - c_t * utx) * inv_kt : 0.0) : sx;
      sy = slip ? (cs ? (slip_fy - c_t * uty) * inv_kt : 0.0) : sy;
      sz = slip ? (cs ? (slip_fz - c_t * utz) * inv_kt : 0.0) : sz;
      ftx = slip ? slip_fx : ftx, fty = slip ? slip_fy : fty, ftz = slip ? slip_fz : ftz;
      B.shx[l] = sx, B.shy[l] = sy, B.shz[l] = sz;
      const double new2 = sx * sx + sy * sy + sz * sz;
      B.held[l] = 0.5 * k_t * new2;
      const double slip_loss = (ftx * B.ux[l] + fty * B.uy[l] + ftz * B.uz[l]) * dt + 0.5 * k_t * (B.old2[l] - new2);
      B.dissipated[l] += slip ? slip_loss : c_t * (utx * utx + uty * uty + utz * utz) * dt;
      B.fx[l] += ftx, B.fy[l] += fty, B.fz[l] += ftz;
      const double nx = B.nx[l], ny = B.ny[l], nz = B.nz[l];
      const double cx = ny * ftz - nz * fty, cy = nz * ftx - nx * ftz, cz = nx * fty - ny * ftx;  // n x F_t
      B.tax[l] = B.la[l] * cx, B.tay[l] = B.la[l] * cy, B.taz[l] = B.la[l] * cz;
      B.tbx[l] = B.lb[l] * cx, B.tby[l] = B.lb[l] * cy, B.tbz[l] = B.lb[l] * cz;
    }
  }

  // Rolling resistance: spring-dashpot-slider on the rolling rate (§2.4).
  if (law.rolling) {
#pragma omp simd
    for (int l = 0; l < count; ++l) {
      const double nx = B.nx[l], ny = B.ny[l], nz = B.nz[l];
      const double wrx = B.wxb[l] - B.wxa[l], wry = B.wyb[l] - B.wya[l], wrz = B.wzb[l] - B.wza[l];
      const double twist_rate = wrx * nx + wry * ny + wrz * nz;
      const double corr = (B.lb[l] - B.la[l]) / (2.0 * B.la[l] * B.lb[l]);
      const double ncx = ny * B.uz[l] - nz * B.uy[l], ncy = nz * B.ux[l] - nx * B.uz[l], ncz = nx * B.uy[l] - ny * B.ux[l];
      const double rx = wrx - twist_rate * nx + corr * ncx;
      const double ry = wry - twist_rate * ny + corr * ncy;
      const double rz = wrz - twist_rate * nz + corr * ncz;
      B.rrx[l] = rx, B.rry[l] = ry, B.rrz[l] = rz;
      double thx = B.rox[l], thy = B.roy[l], thz = B.roz[l];
      B.old2[l] = thx * thx + thy * thy + thz * thz;
      transport(B, l, thx, thy, thz);
      B.rox[l] = thx + dt * rx, B.roy[l] = thy + dt * ry, B.roz[l] = thz + dt * rz;
    }
#pragma omp simd
    for (int l = 0; l < count; ++l) {
      const double br = beta_r * B.rstar[l];
      const double k_r = rolling_scaled(k_n, br), limit = mu_r * br * B.fn_size[l];
      const double Mx = k_r * B.rox[l], My = k_r * B.roy[l], Mz = k_r * B.roz[l];  // as the next loop
      const double size2 = Mx * Mx + My * My + Mz * Mz;
      B.scale[l] = size2 > limit * limit ? limit / std::sqrt(size2) : 1.0;
    }
#pragma omp simd
    for (int l = 0; l < count; ++l) {
      const double wrx = B.wxb[l] - B.wxa[l], wry = B.wyb[l] - B.wya[l], wrz = B.wzb[l] - B.wza[l];
      const double rx = B.rrx[l], ry = B.rry[l], rz = B.rrz[l];
      const double br = beta_r * B.rstar[l];
      const double k_r = rolling_scaled(k_n, br);
      const double c_r = rolling_scaled(normal_damping * B.sqrt_mu[l], br);
      double thx = B.rox[l], thy = B.roy[l], thz = B.roz[l];
      double Mx = k_r * thx, My = k_r * thy, Mz = k_r * thz;
      const double limit = mu_r * br * B.fn_size[l];
      const bool slip = Mx * Mx + My * My + Mz * Mz > limit * limit;
      const double scale = B.scale[l];
      Mx = slip ? Mx * scale : Mx + c_r * rx;
      My = slip ? My * scale : My + c_r * ry;
      Mz = slip ? Mz * scale : Mz + c_r * rz;
      thx = slip ? thx - dt * rx : thx;
      thy = slip ? thy - dt * ry : thy;
      thz = slip ? thz - dt * rz : thz;
      B.rox[l] = thx, B.roy[l] = thy, B.roz[l] = thz;
      const double new2 = thx * thx + thy * thy + thz * thz;
      B.held[l] += 0.5 * k_r * new2;
      const double slip_loss = (Mx * wrx + My * wry + Mz * wrz) * dt + 0.5 * k_r * (B.old2[l] - new2);
      B.dissipated[l] += slip ? slip_loss : c_r * (rx * wrx + ry * wry + rz * wrz) * dt;
      B.tax[l] += Mx, B.tay[l] += My, B.taz[l] += Mz;
      B.tbx[l] -= Mx, B.tby[l] -= My, B.tbz[l] -= Mz;
    }
  }

  // Twisting resistance; its limit carries pkdgrav's extra mu_s (§2.4).
  if (law.twisting) {
#pragma omp simd
    for (int l = 0; l < count; ++l) {
      const double nx = B.nx[l], ny = B.ny[l], nz = B.nz[l];
      const double twist_rate = (B.wxb[l] - B.wxa[l]) * nx + (B.wyb[l] - B.wya[l]) * ny + (B.wzb[l] - B.wza[l]) * nz;
      const double bt = beta_t * B.rstar[l];
      const double k_q = twisting_scaled(k_t, bt);
      const double c_q = twisting_scaled(tangential_damping * B.sqrt_mu[l], bt);
      const double theta_old = B.twist[l];
      double theta = theta_old + dt * twist_rate;
      double torque = k_q * theta;
      const double limit = mu_t * mu_s * bt * B.fn_size[l];
      const bool slip = std::abs(torque) > limit;
      torque = slip ? std::copysign(limit, theta) : torque + c_q * twist_rate;
      theta = slip ? theta - dt * twist_rate : theta;
      B.twist[l] = theta;
      B.held[l] += 0.5 * k_q * theta * theta;
      const double slip_loss = torque * twist_rate * dt + 0.5 * k_q * (theta_old * theta_old - theta * theta);
      B.dissipated[l] += slip ? slip_loss : c_q * twist_rate * twist_rate * dt;
      B.tax[l] += torque * nx, B.tay[l] += torque * ny, B.taz[l] += torque * nz;
      B.tbx[l] -= torque * nx, B.tby[l] -= torque * ny, B.tbz[l] -= torque * nz;
    }
  }

}

/// Where the block's results go: out_at[l] (or first + l without out_at) in the per-pair arrays, or added
/// to the loads; the sums into totals; the springs back to their records.
inline void finish(double dt, const Block& B, int count, const std::uint32_t* __restrict pa,
                   const std::uint32_t* __restrict pb, const std::uint32_t* idx, std::size_t first,
                   const std::uint32_t* out_at, double* __restrict records, const std::uint32_t* __restrict slot,
                   const gravel::contact::detail::KernelOutput& out) {
  using namespace gravel::contact;
  const auto at = [&](int l) { return out_at != nullptr ? static_cast<std::size_t>(out_at[l]) : first + static_cast<std::size_t>(l); };
  if (PairTotals* totals = out.totals) {
    // The block's sums (in a fixed order: the same bits for any thread count), then the deepest overlap:
    // the first lane of the largest.
    double dissipated = 0.0, stored = 0.0, worst = 0.0;
#pragma omp simd reduction(+ : dissipated, stored) reduction(max : worst)
    for (int l = 0; l < count; ++l) {
      dissipated += dt > 0.0 ? B.dissipated[l] : 0.0;
      stored += B.stored[l] + B.held[l];
      const double ratio = B.overlap[l] / (B.ra[l] < B.rb[l] ? B.ra[l] : B.rb[l]);
      worst = worst > ratio ? worst : ratio;
    }
    totals->dissipated += dissipated;
    totals->stored += stored;
    if (worst > totals->ratio) {
      for (int l = 0; l < count; ++l) {
        if (B.overlap[l] / (B.ra[l] < B.rb[l] ? B.ra[l] : B.rb[l]) == worst) {
          totals->ratio = worst, totals->deepest = at(l);
          break;
        }
      }
    }
  } else {
    for (int l = 0; l < count; ++l) {
      const std::size_t o = at(l);
      out.dissipated[o] = dt > 0.0 ? B.dissipated[l] : 0.0;
      out.stored[o] = B.stored[l] + B.held[l];
      out.overlap_ratio[o] = B.overlap[l] / (B.ra[l] < B.rb[l] ? B.ra[l] : B.rb[l]);
    }
  }
  // Lane l's force and torques: added to a's or b's loads, or written for the pair.
  const auto add_to_a = [&](Load& a, int l) {
    a.force.x() += B.fx[l], a.force.y() += B.fy[l], a.force.z() += B.fz[l];
    a.torque.x() += B.tax[l], a.torque.y() += B.tay[l], a.torque.z() += B.taz[l];
  };
  const auto add_to_b = [&](Load& b, int l) {
    b.force.x() -= B.fx[l], b.force.y() -= B.fy[l], b.force.z() -= B.fz[l];
    b.torque.x() += B.tbx[l], b.torque.y() += B.tby[l], b.torque.z() += B.tbz[l];
  };
  const auto write_pair = [&](int l) {
    const std::size_t o = at(l) * out.force_stride;
    out.fx[o] = B.fx[l], out.fy[o] = B.fy[l], out.fz[o] = B.fz[l];
    out.tax[o] = B.tax[l], out.tay[o] = B.tay[l], out.taz[o] = B.taz[l];
    out.tbx[o] = B.tbx[l], out.tby[o] = B.tby[l], out.tbz[o] = B.tbz[l];
  };
  unsigned any_shared = 0;
  if (out.loads != nullptr && out.shared != nullptr) {
    for (int l = 0; l < count; ++l) any_shared |= out.shared[idx[l]];
  }
  if (Load* loads = out.loads; any_shared != 0) {
    for (int l = 0; l < count; ++l) {
      const std::uint8_t shared = out.shared[idx[l]];
      if ((shared & 1u) == 0) add_to_a(loads[pa[idx[l]]], l);
      if ((shared & 2u) == 0) add_to_b(loads[pb[idx[l]]], l);
      if (shared == 0) continue;
      if (out.deferred == nullptr) {
        write_pair(l);
        continue;
      }
      const gravel::Vec3 force(B.fx[l], B.fy[l], B.fz[l]);
      if (shared & 1u) out.deferred->push_back({pa[idx[l]], false, {force, gravel::Vec3(B.tax[l], B.tay[l], B.taz[l])}});
      if (shared & 2u) out.deferred->push_back({pb[idx[l]], true, {force, gravel::Vec3(B.tbx[l], B.tby[l], B.tbz[l])}});
    }
  } else if (loads != nullptr) {
    int l = 0;
#if defined(__AVX2__)
    // Four lanes at a time, each side's six sums as a 4- and a 2-double add (a Load is six doubles: force,
    // then torque); lane by lane, a before b, so each body's sums are added in the same order as below.
    static_assert(sizeof(Load) == 6 * sizeof(double));
    const __m256d negate_force = _mm256_setr_pd(-0.0, -0.0, -0.0, 0.0);
    for (; l + 4 <= count; l += 4) {
      __m256d on_a[4], on_b[4], torques[4];  // rows: F_a, T_a.x | F_b, T_b.x | T_a.yz, T_b.yz
      rows4(B.fx, B.fy, B.fz, B.tax, l, on_a);
      rows4(B.fx, B.fy, B.fz, B.tbx, l, on_b);
      rows4(B.tay, B.taz, B.tby, B.tbz, l, torques);
      for (int j = 0; j < 4; ++j) {
        double* a = reinterpret_cast<double*>(loads + pa[idx[l + j]]);
        _mm256_storeu_pd(a, _mm256_add_pd(_mm256_loadu_pd(a), on_a[j]));
        _mm_storeu_pd(a + 4, _mm_add_pd(_mm_loadu_pd(a + 4), _mm256_castpd256_pd128(torques[j])));
        double* b = reinterpret_cast<double*>(loads + pb[idx[l + j]]);
        _mm256_storeu_pd(b, _mm256_add_pd(_mm256_loadu_pd(b), _mm256_xor_pd(on_b[j], negate_force)));
        _mm_storeu_pd(b + 4, _mm_add_pd(_mm_loadu_pd(b + 4), _mm256_extractf128_pd(torques[j], 1)));
      }
    }
#endif
    for (; l < count; ++l) add_to_a(loads[pa[idx[l]]], l), add_to_b(loads[pb[idx[l]]], l);
  } else {
    for (int l = 0; l < count; ++l) write_pair(l);
  }
  int l = 0;
#if defined(__AVX2__)
  // Four lanes at a time: the columns turned back into rows, stored four fields at a time.
  static_assert(kNormalX == 3 && kRollZ == 8 && kTwist == 9 && kHistoryDoubles == 10);
  for (; l + 4 <= count; l += 4) {
    __m256d first[4], second[4];  // fields 0-3 and 4-7 of the four records
    rows4(B.shx, B.shy, B.shz, B.nx, l, first);
    rows4(B.ny, B.nz, B.rox, B.roy, l, second);
    for (int j = 0; j < 4; ++j) {
      double* h = records + static_cast<std::size_t>(slot[idx[l + j]]) * kHistoryDoubles;
      _mm256_storeu_pd(h, first[j]);
      _mm256_storeu_pd(h + 4, second[j]);
      h[kRollZ] = B.roz[l + j], h[kTwist] = B.twist[l + j];  // two left: a 4-double store would reach the next record
    }
  }
#endif
  for (; l < count; ++l) {
    double* h = records + static_cast<std::size_t>(slot[idx[l]]) * kHistoryDoubles;
    h[kShearX] = B.shx[l], h[kShearY] = B.shy[l], h[kShearZ] = B.shz[l];
    h[kNormalX] = B.nx[l], h[kNormalY] = B.ny[l], h[kNormalZ] = B.nz[l];
    h[kRollX] = B.rox[l], h[kRollY] = B.roy[l], h[kRollZ] = B.roz[l];
    h[kTwist] = B.twist[l];
  }
}

/// A block's pair indices, or for a short block (count < kBlock) a copy padded with its last pair: the
/// law runs on whole blocks (apply_law); the padding lanes' results are not used.
inline const std::uint32_t* whole_block(const std::uint32_t* idx, int count, std::uint32_t* padded) {
  if (count == kBlock) return idx;
  for (int l = 0; l < kBlock; ++l) padded[l] = idx[l < count ? l : count - 1];
  return padded;
}

void evaluate_pairs(const gravel::dem::Law& shared_law, double dt, const double* bodies,
                    gravel::contact::ContactArrays& P, const std::uint32_t* touching, std::size_t begin,
                    std::size_t end, const gravel::contact::detail::KernelOutput& out) {
  const gravel::dem::Law law = shared_law;  // this call's own copy (apply_law)
  const double cohesion = cohesion_per_r_star2(law);
  const std::uint32_t* pa = P.a.data();
  const std::uint32_t* pb = P.b.data();
  double* records = P.records.data();
  const std::uint32_t* slot = P.slot.data();
  if (out.totals != nullptr) *out.totals = {0.0, 0.0, 0.0, end};
  Block B;
  for (std::size_t first = begin; first < end; first += kBlock) {
    const int count = static_cast<int>(std::min<std::size_t>(kBlock, end - first));
    const std::uint32_t* idx = touching + first;
    // The next block's records, asked for now: the pairs are reached by index.
    const std::size_t next_end = std::min(end, first + 2 * static_cast<std::size_t>(kBlock));
    for (std::size_t t = first + kBlock; t < next_end; ++t) prefetch_record(records, slot[touching[t]]);
    alignas(64) std::uint32_t padded[kBlock];
    gather(B, bodies, records, slot, pa, pb, whole_block(idx, count, padded), kBlock);
    apply_law(law, dt, cohesion, B);
    finish(dt, B, count, pa, pb, idx, first, nullptr, records, slot, out);
  }
}

/// The candidates [begin, end) that this step's sweep tests, appended to test: those in contact, and those
/// whose wake the travel has reached (ContactArrays::wake; a NaN wake counts as reached). Writes up to 8
/// entries past the last. end - begin < 2^31 (a rank's pairs are far fewer).
inline std::size_t select_candidates(const std::uint32_t* __restrict age, const double* __restrict wake, double travel,
                                     std::size_t begin, std::size_t end, std::uint32_t* __restrict test) {
  std::size_t k = begin;
  int n = 0;
#if defined(__AVX2__)
  const __m256d reach = _mm256_set1_pd(travel);
  for (; k + 8 <= end; k += 8) {
    const __m256i old_age = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(age + k));
    const unsigned idle = static_cast<unsigned>(
        _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(old_age, _mm256_setzero_si256()))));
    const unsigned due =
        static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(_mm256_loadu_pd(wake + k), reach, _CMP_NGT_UQ))) |
        static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(_mm256_loadu_pd(wake + k + 4), reach, _CMP_NGT_UQ))) << 4;
    const unsigned chosen = (~idle | due) & 0xFFu;
    const __m128i k_lo = _mm_add_epi32(_mm_set1_epi32(static_cast<int>(k)), _mm_setr_epi32(0, 1, 2, 3));
    compress4(k_lo, chosen & 15u, test, n);
    compress4(_mm_add_epi32(k_lo, _mm_set1_epi32(4)), chosen >> 4, test, n);
  }
#endif
  for (; k < end; ++k) {
    test[n] = static_cast<std::uint32_t>(k);
    n += static_cast<int>(age[k] != 0 || !(wake[k] > travel));
  }
  return static_cast<std::size_t>(n);
}

/// The wake of a pair found apart at gap (centre distance - radii) when the travel was `travel`: it
/// cannot touch before the travel has grown by the gap. Less a part in 10^9 of the radii, far more than
/// the rounding of the distance.
inline double wake_of(double travel, double distance, double radii) {
  return travel + ((distance - radii) - 1e-9 * radii);
}

/// Tests the candidates test[i], i in [first, first + m) of the n_test: those that touch appended to
/// list[n...] and their ages counted up; the others' ages set to 0 and their wakes marked, and those of
/// them that were touching appended to ended[n_ended...]; the contacts that begin counted in n_started. No
/// branch on the outcome; the lists may be written up to 16 entries past their ends.
inline void touch_candidates(const double* __restrict bodies, const std::uint32_t* __restrict pa,
                             const std::uint32_t* __restrict pb, std::uint32_t* __restrict age, double* __restrict wake,
                             double travel, const std::uint32_t* __restrict test, std::size_t first, int m,
                             std::size_t n_test, std::uint32_t* __restrict list, int& n, std::uint32_t* __restrict ended,
                             int& n_ended, int& n_started) {
  using gravel::contact::kBodyDoubles;
  int i = 0;
#if defined(__AVX2__)
  // 8 candidates at a time (the AVX-512 build too): each body's x, y, z, R as one load, then 4 x 4
  // transposes (gathers, one load per element, measured slower); the lists compressed by table.
  for (; i + 8 <= m; i += 8) {
    const std::uint32_t* k = test + first + i;
    // The bodies of the candidate kTouchAhead on, asked for now (about a DRAM latency ahead).
    const std::size_t ahead = first + i + kTouchAhead;
    if (ahead + 8 <= n_test) {
      for (int j = 0; j < 8; ++j) prefetch_body(bodies, pb[test[ahead + j]]);
      prefetch_body(bodies, pa[test[ahead]]);
    }
    unsigned touching = 0;
    alignas(32) double marks[8];
    for (int half = 0; half < 2; ++half) {
      __m256d c[2][4];  // x, y, z, R of the four a's and the four b's
      for (int side = 0; side < 2; ++side) {
        const std::uint32_t* index = side == 0 ? pa : pb;
        __m256d row[4];
        for (int j = 0; j < 4; ++j)
          row[j] = _mm256_loadu_pd(bodies + kBodyDoubles * static_cast<std::size_t>(index[k[4 * half + j]]));
        transpose4(row, c[side]);
      }
      const __m256d dx = _mm256_sub_pd(c[1][0], c[0][0]), dy = _mm256_sub_pd(c[1][1], c[0][1]);
      const __m256d dz = _mm256_sub_pd(c[1][2], c[0][2]), sum = _mm256_add_pd(c[0][3], c[1][3]);
      const __m256d d2 = _mm256_fmadd_pd(dz, dz, _mm256_fmadd_pd(dy, dy, _mm256_mul_pd(dx, dx)));
      touching |= static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(d2, _mm256_mul_pd(sum, sum), _CMP_LT_OQ)))
                  << (4 * half);
      // wake_of, four at a time (the same operations in the same order as the scalar one).
      const __m256d gap = _mm256_sub_pd(_mm256_sub_pd(_mm256_sqrt_pd(d2), sum), _mm256_mul_pd(_mm256_set1_pd(1e-9), sum));
      _mm256_store_pd(marks + 4 * half, _mm256_add_pd(_mm256_set1_pd(travel), gap));
    }
    unsigned gone = 0;
    for (int j = 0; j < 8; ++j) {
      const std::uint32_t t = (touching >> j) & 1u, old_age = age[k[j]];
      gone |= static_cast<unsigned>(t == 0 && old_age > 0) << j;
      n_started += static_cast<int>(t != 0 && old_age == 0);
      age[k[j]] = t != 0 ? old_age + 1 : 0;
      wake[k[j]] = marks[j];  // a pair in contact is tested whatever its wake
    }
    const __m128i k_lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(k));
    const __m128i k_hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(k + 4));
    compress4(k_lo, touching & 15u, list, n);
    compress4(k_hi, touching >> 4, list, n);
    compress4(k_lo, gone & 15u, ended, n_ended);
    compress4(k_hi, gone >> 4, ended, n_ended);
  }
#endif
  for (; i < m; ++i) {
    const std::uint32_t k = test[first + static_cast<std::size_t>(i)];
    if (first + i + kTouchAhead < n_test) prefetch_body(bodies, pb[test[first + i + kTouchAhead]]);
    const double* A = bodies + kBodyDoubles * static_cast<std::size_t>(pa[k]);
    const double* B = bodies + kBodyDoubles * static_cast<std::size_t>(pb[k]);
    const double dx = B[0] - A[0], dy = B[1] - A[1], dz = B[2] - A[2], sum = A[3] + B[3];
#if defined(__FMA__)
    const double d2 = std::fma(dz, dz, std::fma(dy, dy, dx * dx));  // as the vector loops round it
#else
    const double d2 = dx * dx + dy * dy + dz * dz;
#endif
    const std::uint32_t t = d2 < sum * sum, old_age = age[k];
    list[n] = k;
    n += static_cast<int>(t);
    ended[n_ended] = k;
    n_ended += static_cast<int>(t == 0 && old_age > 0);
    n_started += static_cast<int>(t != 0 && old_age == 0);
    age[k] = t != 0 ? old_age + 1 : 0;
    wake[k] = wake_of(travel, std::sqrt(d2), sum);
  }
}

gravel::contact::SweepResult sweep_pairs(const gravel::dem::Law& shared_law, double dt, const double* bodies,
                                         gravel::contact::ContactArrays& P, std::size_t begin, std::size_t end,
                                         double travel, const std::uint8_t* fast,
                                         std::vector<std::uint32_t>* fast_pairs,
                                         const gravel::contact::detail::KernelOutput& out) {
  using namespace gravel::contact;
  const gravel::dem::Law law = shared_law;  // this call's own copy (apply_law)
  const double cohesion = cohesion_per_r_star2(law);
  const std::uint32_t* __restrict pa = P.a.data();
  const std::uint32_t* __restrict pb = P.b.data();
  std::uint32_t* __restrict age = P.age.data();
  double* __restrict wake = P.wake.data();
  double* records = P.records.data();
  const std::uint32_t* slot = P.slot.data();
  SweepResult result;
  if (out.totals != nullptr) *out.totals = {0.0, 0.0, 0.0, P.size()};
  if (fast != nullptr) {
    for (std::size_t k = begin; k < end; ++k)
      if (fast[pa[k]] | fast[pb[k]]) fast_pairs->push_back(static_cast<std::uint32_t>(k));
  }
  // The candidates to test: a pair apart sleeps until the bodies could have closed its gap.
  thread_local std::vector<std::uint32_t> test;
  test.resize(end - begin + 8);
  const std::size_t n_test = select_candidates(age, wake, travel, begin, end, test.data());
  result.tested = n_test;
  // Spans of them: first which touch (vectorised, no branch: most do, at random), then the touching
  // ones' law in full blocks; a block's leftover lanes wait for the next span.
  constexpr int kSpan = 1024;
  alignas(64) std::uint32_t list[kSpan + kBlock + 16], ended[kSpan + 16];  // + 16: whole-vector stores
  Block B;
  int pending = 0;
  alignas(64) std::uint32_t padded[kBlock];
  auto run_block = [&](const std::uint32_t* idx, int count) {
    gather(B, bodies, records, slot, pa, pb, whole_block(idx, count, padded), kBlock);
    apply_law(law, dt, cohesion, B);
    finish(dt, B, count, pa, pb, idx, 0, idx, records, slot, out);
  };
  for (std::size_t s = 0; s < n_test; s += kSpan) {
    const int m = static_cast<int>(std::min<std::size_t>(kSpan, n_test - s));
    int n = pending, n_ended = 0, n_started = 0;
    touch_candidates(bodies, pa, pb, age, wake, travel, test.data(), s, m, n_test, list, n, ended, n_ended, n_started);
    result.started += static_cast<std::size_t>(n_started);
    for (int e = 0; e < n_ended; ++e) {
      // What the ended contact's friction springs held is dissipated (the limits vanish with the normal
      // force), and the pair starts afresh.
      const double ra = bodies[kBodyDoubles * static_cast<std::size_t>(pa[ended[e]]) + 3];
      const double rb = bodies[kBodyDoubles * static_cast<std::size_t>(pb[ended[e]]) + 3];
      result.ended += gravel::contact::detail::held_energy(law, P.history(ended[e]), ra, rb);
      P.set_history(ended[e], gravel::dem::History{});
    }
    result.touching += static_cast<std::size_t>(n - pending);
    // The law, block by block; the next block's records and b's loads asked for while this one runs (the
    // bodies were asked for by the touch test).
    int first = 0;
    for (int i = 0; i < std::min(n, kBlock); ++i) prefetch_record(records, slot[list[i]]);
    for (; first + kBlock <= n; first += kBlock) {
      for (int i = first + kBlock; i < std::min(n, first + 2 * kBlock); ++i) {
        prefetch_record(records, slot[list[i]]);
        if (out.loads != nullptr) {
          __builtin_prefetch(out.loads + pb[list[i]], 1);
          __builtin_prefetch(reinterpret_cast<const char*>(out.loads + pb[list[i]]) + sizeof(Load) - 1, 1);
        }
      }
      run_block(list + first, kBlock);
    }
    pending = n - first;
    for (int i = 0; i < pending; ++i) list[i] = list[first + i];
  }
  if (pending > 0) run_block(list, pending);
  return result;
}

}  // namespace
