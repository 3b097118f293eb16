// handoff: the shape of an SPH core against solids whose volume and inside are known exactly: a cube and a
// sphere with a spherical bite, filled with points of a jittered lattice at the SPH spacing.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/handoff/shape.hpp"
#include "gravel/ic/hcp.hpp"

namespace gravel::handoff {
namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double hcp_fraction = 0.74048048969306104;  // pi / (3 sqrt 2)

/// Volume of the intersection of balls of radii R and r whose centres are D apart, |R - r| < D < R + r
/// (the two spherical caps of the lens).
double lens_volume(double R, double r, double D) {
  return pi * (R + r - D) * (R + r - D) *
         (D * D + 2 * D * r - 3 * r * r + 2 * D * R + 6 * r * R - 3 * R * R) / (12 * D);
}

/// A solid with an exact inside test and a lower bound on the distance of a point to its surface.
struct Solid {
  std::function<bool(const Vec3&)> inside;
  std::function<double(const Vec3&)> surface_distance_bound;
  double volume;
  Vec3 lo, hi;
};

/// Ball of radius R at the origin minus the ball of radius b centred at (D, 0, 0).
Solid bitten_sphere(double R, double b, double D) {
  const Vec3 bite(D, 0, 0);
  return {[=](const Vec3& x) { return x.norm() < R && (x - bite).norm() > b; },
          [=](const Vec3& x) { return std::min(std::fabs(x.norm() - R), std::fabs((x - bite).norm() - b)); },
          4.0 / 3.0 * pi * R * R * R - lens_volume(R, b, D), Vec3::Constant(-R), Vec3::Constant(R)};
}

Solid cube(double L) {
  return {[=](const Vec3& x) { return (x.array() > 0.0).all() && (x.array() < L).all(); },
          [=](const Vec3& x) {
            return std::min(x.cwiseAbs().minCoeff(), (x - Vec3::Constant(L)).cwiseAbs().minCoeff());
          },
          L * L * L, Vec3::Zero(), Vec3::Constant(L)};
}

/// Points of the cubic lattice of spacing d (cell centres), each moved by up to 0.15 d per axis, kept
/// where they fall inside the solid: what an SPH body of particle volume d^3 looks like.
std::vector<Vec3> fill(const Solid& solid, double d, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3> points;
  const Vec3 n = ((solid.hi - solid.lo) / d).array().ceil().matrix();
  for (int i = 0; i < n.x(); ++i)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k) {
        const Vec3 x =
            solid.lo + d * Vec3(i + 0.5 + rng.uniform(-0.15, 0.15), j + 0.5 + rng.uniform(-0.15, 0.15),
                                k + 0.5 + rng.uniform(-0.15, 0.15));
        if (solid.inside(x)) points.push_back(x);
      }
  return points;
}

/// Random points in the solid's box grown by `pad`, with the exact answer, only where the point is at
/// least `margin` from the surface.
struct Probe {
  std::vector<Vec3> points;
  std::vector<std::uint8_t> inside;
};
Probe probe(const Solid& solid, std::size_t n, double pad, double margin, std::uint64_t seed) {
  Rng rng(seed);
  Probe p;
  while (p.points.size() < n) {
    Vec3 x;
    for (int a = 0; a < 3; ++a) x[a] = rng.uniform(solid.lo[a] - pad, solid.hi[a] + pad);
    if (solid.surface_distance_bound(x) < margin) continue;
    p.points.push_back(x);
    p.inside.push_back(solid.inside(x) ? 1 : 0);
  }
  return p;
}

std::size_t disagreements(const Shape& shape, const Probe& p) {
  std::vector<std::uint8_t> got(p.points.size());
  shape.contains(p.points, got);
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < got.size(); ++i) wrong += got[i] != p.inside[i];
  return wrong;
}

constexpr double d = 1000.0;  // m: SPH spacing (a 20-km body of ~3e4 particles)

TEST(LensVolume, InternalTangencyGivesTheSmallBall) {
  // D = R - r: the small ball lies inside the big one, the "lens" is the small ball.
  EXPECT_NEAR(lens_volume(2.0, 0.5, 1.5), 4.0 / 3.0 * pi * 0.125, 1e-14);
  // Equal balls one radius apart: 5/12 pi r^3.
  EXPECT_NEAR(lens_volume(1.0, 1.0, 1.0), 5.0 / 12.0 * pi, 1e-14);
}

TEST(Shape, CubeVolumeWithinThreePercent) {
  const Solid solid = cube(25 * d);
  const auto points = fill(solid, d, 1);
  ShapeParams params;
  params.spacing = d;
  const Shape fixed = Shape::build(points, params);                // offset d / 2
  params.volume = static_cast<double>(points.size()) * d * d * d;  // the SPH volume, sum of m / rho
  const Shape matched = Shape::build(points, params);
  // The regularized alpha shape of a convex point set is its convex hull: the cube through the outermost
  // points, about half a spacing in from every face.
  const double hull = std::pow(24.0 * d, 3);
  std::printf(
      "cube, %zu points: wrap volume error %+.2f %% (offset d/2), %+.2f %% (offset %.3f d from the SPH "
      "volume); alpha-shape volume %+.2f %% of the cube, %+.2f %% of the (L - d)^3 hull; alpha %.2f d "
      "(optimal %.2f d); %zu faces; alpha shape %.2f s, wrap %.2f s\n",
      points.size(), 100 * (fixed.volume() / solid.volume - 1), 100 * (matched.volume() / solid.volume - 1),
      matched.surface_offset() / d, 100 * (fixed.alpha_shape_volume() / solid.volume - 1),
      100 * (fixed.alpha_shape_volume() / hull - 1), fixed.alpha_radius() / d,
      fixed.optimal_alpha_radius() / d, fixed.n_faces(), fixed.alpha_seconds(), fixed.surface_seconds());
  EXPECT_LT(std::fabs(matched.volume() / solid.volume - 1.0), 0.03);
  EXPECT_LT(std::fabs(fixed.volume() / solid.volume - 1.0), 0.03);
  EXPECT_LT(std::fabs(fixed.alpha_shape_volume() / hull - 1.0), 0.03);
  EXPECT_DOUBLE_EQ(fixed.surface_offset(), 0.5 * d);
  EXPECT_EQ(fixed.n_components(), 1);
  EXPECT_TRUE(fixed.closed_manifold());
  EXPECT_DOUBLE_EQ(fixed.alpha_radius(), std::max(2.0 * d, fixed.optimal_alpha_radius()));
}

class BittenSphere : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    solid_ = new Solid(bitten_sphere(18 * d, 9 * d, 16 * d));
    points_ = new std::vector<Vec3>(fill(*solid_, d, 2));
    ShapeParams params;
    params.spacing = d;
    fixed_ = new Shape(Shape::build(*points_, params));
    params.volume = static_cast<double>(points_->size()) * d * d * d;  // the SPH volume, sum of m / rho
    wrap_ = new Shape(Shape::build(*points_, params));
    params.volume = 0;
    params.surface = ShapeSurface::alpha_shape;
    alpha_ = new Shape(Shape::build(*points_, params));
  }
  static void TearDownTestSuite() {
    delete alpha_;
    delete wrap_;
    delete fixed_;
    delete points_;
    delete solid_;
  }
  static Solid* solid_;
  static std::vector<Vec3>* points_;
  static Shape* fixed_;  // alpha wrap, offset d / 2
  static Shape* wrap_;   // alpha wrap, offset from the SPH volume
  static Shape* alpha_;  // the alpha shape itself
};
Solid* BittenSphere::solid_ = nullptr;
std::vector<Vec3>* BittenSphere::points_ = nullptr;
Shape* BittenSphere::fixed_ = nullptr;
Shape* BittenSphere::wrap_ = nullptr;
Shape* BittenSphere::alpha_ = nullptr;

TEST_F(BittenSphere, VolumeWithinThreePercent) {
  const double exact = solid_->volume;
  std::printf(
      "bitten sphere, %zu points (N d^3 / V = %.4f): wrap %+.2f %% (offset d/2, %zu faces, %.2f s), "
      "%+.2f %% (offset %.3f d from the SPH volume, %.2f s), alpha shape %+.2f %% (%s manifold, %zu faces);"
      " alpha %.2f d (optimal %.2f d); alpha shape %.2f s\n",
      points_->size(), points_->size() * d * d * d / exact, 100 * (fixed_->volume() / exact - 1),
      fixed_->n_faces(), fixed_->surface_seconds(), 100 * (wrap_->volume() / exact - 1),
      wrap_->surface_offset() / d, wrap_->surface_seconds(), 100 * (alpha_->volume() / exact - 1),
      alpha_->closed_manifold() ? "closed," : "not", alpha_->n_faces(), wrap_->alpha_radius() / d,
      wrap_->optimal_alpha_radius() / d, wrap_->alpha_seconds());
  EXPECT_LT(std::fabs(wrap_->volume() / exact - 1.0), 0.03);
  // Half a spacing is right for a flat face of a lattice; on a curved surface the outermost particles
  // are nearer the surface on average and d/2 overshoots by a few per cent at this resolution.
  EXPECT_LT(std::fabs(fixed_->volume() / exact - 1.0), 0.05);
  EXPECT_EQ(wrap_->n_components(), 1);
  EXPECT_TRUE(wrap_->closed_manifold());
  EXPECT_TRUE(fixed_->closed_manifold());
  // The alpha shape itself passes through the outermost particles, inside the surface: smaller than the
  // body, but by less than a spacing all round.
  EXPECT_LT(alpha_->volume(), exact);
  const double area = 4 * pi * std::pow(18 * d, 2);
  EXPECT_GT(alpha_->volume(), exact - area * d);
  EXPECT_EQ(alpha_->volume(), alpha_->alpha_shape_volume());
  EXPECT_EQ(alpha_->surface_offset(), 0.0);
}

TEST_F(BittenSphere, PointInShapeAgreesWithTheSolidAwayFromTheSurface) {
  // The alpha ball (2 d) cannot reach into the concave rim of the bite: stay 2.5 d from every surface.
  const Probe p = probe(*solid_, 100000, 3 * d, 2.5 * d, 3);
  Stopwatch clock;
  EXPECT_EQ(disagreements(*wrap_, p), 0u);
  const double wrap_seconds = clock.seconds();
  clock.reset();
  EXPECT_EQ(disagreements(*alpha_, p), 0u);
  std::printf("1e5 point-in-shape tests: wrap (AABB tree) %.3f s, alpha complex (locate) %.3f s\n",
              wrap_seconds, clock.seconds());
  // Single queries agree with the batch.
  for (std::size_t i = 0; i < 1000; ++i) EXPECT_EQ(wrap_->contains(p.points[i]), p.inside[i] != 0);
  // The particles themselves are inside both.
  std::vector<std::uint8_t> in(points_->size());
  wrap_->contains(*points_, in);
  EXPECT_EQ(std::count(in.begin(), in.end(), 0), 0);
}

TEST_F(BittenSphere, CarvedHcpLatticeHasTheHcpPackingFraction) {
  // HCP of spheres of radius d / 4 over the box, kept where the centre is inside the shape.
  ic::HcpLattice lattice;
  lattice.radius = 0.25 * d;
  particles::ParticleSet all =
      ic::hcp_fill(lattice, wrap_->lo(), wrap_->hi(), [](const Vec3&, double) { return true; });
  std::vector<std::uint8_t> inside(all.size());
  Stopwatch clock;
  wrap_->contains(all.position, inside);
  const double seconds = clock.seconds();
  std::vector<std::uint8_t> remove(inside.size());
  for (std::size_t i = 0; i < inside.size(); ++i) remove[i] = !inside[i];
  all.erase_if(remove);
  const double sphere = 4.0 / 3.0 * pi * std::pow(lattice.radius, 3);
  // Interior: a ball of radius 6 d about (-6 d, 0, 0), 13 d from the bite and 6 d from the outer surface.
  const Vec3 centre(-6 * d, 0, 0);
  const double rho = 6 * d;
  std::size_t n_interior = 0;
  for (const Vec3& x : all.position) n_interior += (x - centre).norm() < rho;
  const double interior = n_interior * sphere / (4.0 / 3.0 * pi * rho * rho * rho);
  const double overall = all.size() * sphere / wrap_->volume();
  const double vs_exact = all.size() * sphere / solid_->volume;
  std::printf(
      "HCP carve: %zu spheres (%.3f s for %zu inside tests); packing fraction interior %.4f, over the "
      "shape %.4f, over the exact solid %.4f (HCP %.4f)\n",
      all.size(), seconds, inside.size(), interior, overall, vs_exact, hcp_fraction);
  EXPECT_NEAR(interior / hcp_fraction, 1.0, 0.02);
  EXPECT_NEAR(overall / hcp_fraction, 1.0, 0.02);
  EXPECT_NEAR(vs_exact / hcp_fraction, 1.0, 0.03);
}

/// Reads an OFF file back: vertices and triangles; volume by signed tetrahedra about the origin.
double off_volume(const std::string& path, std::size_t& n_vertices, std::size_t& n_faces) {
  std::ifstream in(path);
  std::string magic;
  std::size_t n_edges = 0;
  in >> magic >> n_vertices >> n_faces >> n_edges;
  EXPECT_EQ(magic, "OFF");
  std::vector<Vec3> v(n_vertices);
  for (auto& x : v) in >> x.x() >> x.y() >> x.z();
  double volume = 0;
  for (std::size_t f = 0; f < n_faces; ++f) {
    int n = 0;
    std::size_t a = 0, b = 0, c = 0;
    in >> n >> a >> b >> c;
    EXPECT_EQ(n, 3);
    volume += v[a].dot(v[b].cross(v[c])) / 6.0;
  }
  EXPECT_TRUE(static_cast<bool>(in));
  return volume;
}

TEST_F(BittenSphere, WritesOffAndPlyAtomically) {
  const auto dir = std::filesystem::temp_directory_path() / ("gravel_shape_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string off = (dir / "core.off").string(), ply = (dir / "core.ply").string();
  wrap_->write_shape(off);
  wrap_->write_shape(ply);
  std::size_t nv = 0, nf = 0;
  const double volume = off_volume(off, nv, nf);
  EXPECT_EQ(nv, wrap_->n_vertices());
  EXPECT_EQ(nf, wrap_->n_faces());
  EXPECT_NEAR(volume / wrap_->volume(), 1.0, 1e-12);
  // PLY: header then 24 bytes per vertex and 13 per triangle.
  std::ifstream in(ply, std::ios::binary);
  std::string line, header;
  while (std::getline(in, line) && line != "end_header") header += line + "\n";
  EXPECT_NE(header.find("element vertex " + std::to_string(nv)), std::string::npos);
  EXPECT_NE(header.find("element face " + std::to_string(nf)), std::string::npos);
  const auto body = std::filesystem::file_size(ply) - static_cast<std::uintmax_t>(in.tellg());
  EXPECT_EQ(body, 24 * nv + 13 * nf);
  EXPECT_THROW(wrap_->write_shape((dir / "core.stl").string()), IoError);
  // The alpha shape's own boundary, oriented outwards: its mesh volume is the sum of its INTERIOR cells.
  const std::string alpha_off = (dir / "alpha.off").string();
  alpha_->write_shape(alpha_off);
  ASSERT_TRUE(alpha_->closed_manifold());
  EXPECT_NEAR(off_volume(alpha_off, nv, nf) / alpha_->alpha_shape_volume(), 1.0, 1e-12);
  EXPECT_EQ(nf, alpha_->n_faces());
  std::size_t n_files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++n_files;
  EXPECT_EQ(n_files, 3u);  // no temporary left behind
  std::filesystem::remove_all(dir);
}

TEST(Shape, RejectsBadInput) {
  const std::vector<Vec3> flat = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0), Vec3(2, 1, 0)};
  ShapeParams params;
  params.spacing = 1.0;
  EXPECT_THROW(static_cast<void>(Shape::build(flat, params)), PhysicsError);
  EXPECT_THROW(static_cast<void>(Shape::build(std::vector<Vec3>(flat.begin(), flat.begin() + 3), params)),
               PhysicsError);
  params.spacing = 0.0;
  EXPECT_THROW(static_cast<void>(Shape::build(flat, params)), ConfigError);
  params.spacing = 1.0;
  params.alpha_multiple = -1.0;
  EXPECT_THROW(static_cast<void>(Shape::build(flat, params)), ConfigError);
}

TEST(Shape, AlphaIsRaisedToTheOptimalOne) {
  // Two blobs 6 spacings apart: alpha = 1 d would leave two components; the optimal alpha joins them.
  const Solid a = cube(8 * d);
  std::vector<Vec3> points = fill(a, d, 7);
  const std::size_t n = points.size();
  for (std::size_t i = 0; i < n; ++i) points.push_back(points[i] + Vec3(14 * d, 0, 0));
  ShapeParams params;
  params.spacing = d;
  params.alpha_multiple = 1.0;
  params.surface = ShapeSurface::alpha_shape;
  const Shape shape = Shape::build(points, params);
  EXPECT_EQ(shape.n_components(), 1);
  EXPECT_GT(shape.optimal_alpha_radius(), 2.5 * d);  // the gap between the outermost points is ~7 d
  EXPECT_EQ(shape.alpha_radius(), shape.optimal_alpha_radius());
  // The one-pass union-find gives CGAL's own find_optimal_alpha(1).
  params.cgal_optimal_alpha = true;
  EXPECT_EQ(Shape::build(points, params).optimal_alpha_radius(), shape.optimal_alpha_radius());
}

TEST(Shape, OptimalAlphaIsCgalsForARandomCloud) {
  // Uniform random points in a ball (no lattice): many distinct alphas, a ragged surface.
  Rng rng(12);
  std::vector<Vec3> points;
  while (points.size() < 4000) {
    const Vec3 x(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    if (x.norm() < 1) points.push_back(x);
  }
  ShapeParams params;
  params.spacing = 0.1;
  params.alpha_multiple = 0.1;  // below the optimum, so the optimum is used
  params.surface = ShapeSurface::alpha_shape;
  const Shape fast = Shape::build(points, params);
  params.cgal_optimal_alpha = true;
  const Shape cgal = Shape::build(points, params);
  EXPECT_EQ(fast.optimal_alpha_radius(), cgal.optimal_alpha_radius());
  EXPECT_EQ(fast.alpha_radius(), fast.optimal_alpha_radius());
  EXPECT_EQ(fast.n_components(), 1);
  EXPECT_EQ(fast.volume(), cgal.volume());
}

/// The bits of a double, for exact comparisons that also tell +0 from -0 and print in hex.
std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// gravel promises the same result for the same input. Shape::build promises more: the result depends on
// the point SET only (it sorts the points first), so a permuted copy (e.g. the same SPH core gathered
// from a different number of ranks) gives the same bits too. Built twice in one process, with the heap in
// a different state the second time: the alpha shape's facet iterator and alpha_wrap_3's mesh extraction
// follow cell ADDRESSES, which once made the offset (and the volume) of the SPH-volume wrap differ by
// ~0.2 % from build to build. Run the binary several times and compare the printed bits across processes.
TEST(Shape, BuildIsReproducibleAndIndependentOfThePointOrder) {
  const Solid solid = cube(25 * d);
  const auto points = fill(solid, d, 1);
  std::vector<Vec3> permuted = points;
  Rng rng(5);
  for (std::size_t i = permuted.size() - 1; i > 0; --i)  // Fisher-Yates
    std::swap(permuted[i],
              permuted[static_cast<std::size_t>(rng.uniform() * static_cast<double>(i + 1)) % (i + 1)]);
  ASSERT_NE(permuted, points);
  const Probe p =
      probe(solid, 20000, 2 * d, 0.0, 6);  // also right at the surface: the exact answer is unused
  const auto dir = std::filesystem::temp_directory_path() / ("gravel_repro_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const ShapeSurface surface : {ShapeSurface::alpha_wrap, ShapeSurface::alpha_shape}) {
    ShapeParams params;
    params.spacing = d;
    params.surface = surface;
    // The wrap fitted to the SPH volume: the secant step on the wrap's own volume and area amplifies any
    // last-bit difference into a different second wrap, so it is the sensitive case.
    if (surface == ShapeSurface::alpha_wrap) params.volume = static_cast<double>(points.size()) * d * d * d;
    const char* name = surface == ShapeSurface::alpha_wrap ? "alpha_wrap" : "alpha_shape";
    const Shape first = Shape::build(points, params);
    std::vector<std::vector<char>> ballast;  // move the second build's allocations elsewhere in the heap
    for (std::size_t i = 0; i < 3000; ++i) ballast.emplace_back(16 + 40 * (i % 97));
    const Shape again = Shape::build(points, params);
    const Shape shuffled = Shape::build(permuted, params);
    std::vector<std::uint8_t> in_first(p.points.size()), in_again(p.points.size()),
        in_shuffled(p.points.size());
    first.contains(p.points, in_first);
    again.contains(p.points, in_again);
    shuffled.contains(p.points, in_shuffled);
    std::printf(
        "reproducibility, cube, %s: volume %a = %.17g m^3 (%+.4f %%), alpha-shape volume %a, offset %a, "
        "%zu faces, %zu of %zu probes inside\n",
        name, first.volume(), first.volume(), 100 * (first.volume() / solid.volume - 1),
        first.alpha_shape_volume(), first.surface_offset(), first.n_faces(),
        static_cast<std::size_t>(std::count(in_first.begin(), in_first.end(), 1)), in_first.size());
    for (const Shape* other : {&again, &shuffled}) {
      const char* what = other == &again ? "again" : "shuffled";
      EXPECT_EQ(bits(other->volume()), bits(first.volume())) << name << ' ' << what;
      EXPECT_EQ(bits(other->alpha_shape_volume()), bits(first.alpha_shape_volume())) << name << ' ' << what;
      EXPECT_EQ(bits(other->surface_offset()), bits(first.surface_offset())) << name << ' ' << what;
      EXPECT_EQ(bits(other->alpha_radius()), bits(first.alpha_radius())) << name << ' ' << what;
      EXPECT_EQ(bits(other->optimal_alpha_radius()), bits(first.optimal_alpha_radius()))
          << name << ' ' << what;
      EXPECT_EQ(other->n_vertices(), first.n_vertices()) << name << ' ' << what;
      EXPECT_EQ(other->n_faces(), first.n_faces()) << name << ' ' << what;
      EXPECT_EQ(other->lo(), first.lo()) << name << ' ' << what;
      EXPECT_EQ(other->hi(), first.hi()) << name << ' ' << what;
    }
    EXPECT_TRUE(in_again == in_first) << name;
    EXPECT_TRUE(in_shuffled == in_first) << name;
    // The written mesh is the same file, byte for byte.
    const std::string a = (dir / (std::string(name) + "_first.off")).string();
    const std::string b = (dir / (std::string(name) + "_shuffled.off")).string();
    first.write_shape(a);
    shuffled.write_shape(b);
    EXPECT_TRUE(read_file(a) == read_file(b)) << name;
  }
  std::filesystem::remove_all(dir);
}

// Manual: ./handoff_unit --gtest_also_run_disabled_tests --gtest_filter='*Large*'
TEST(Shape, DISABLED_LargeBittenSphere400k) {
  const Solid solid = bitten_sphere(47 * d, 23 * d, 42 * d);
  const auto points = fill(solid, d, 9);
  const double sph_volume = static_cast<double>(points.size()) * d * d * d;
  const Probe p = probe(solid, 200000, 3 * d, 2.5 * d, 10);
  for (const ShapeSurface surface : {ShapeSurface::alpha_wrap, ShapeSurface::alpha_shape}) {
    ShapeParams params;
    params.spacing = d;
    params.surface = surface;
    params.volume = surface == ShapeSurface::alpha_wrap ? sph_volume : 0.0;
    const Shape shape = Shape::build(points, params);
    Stopwatch clock;
    const std::size_t wrong = disagreements(shape, p);
    std::printf(
        "%s, %zu points: alpha shape %.2f s, surface %.2f s (offset %.3f d), 2e5 inside tests %.2f s (%zu "
        "wrong); volume "
        "%+.2f %% (alpha shape %+.2f %%), %zu faces, %s manifold, %d component(s), alpha %.2f d "
        "(optimal %.2f d)\n",
        surface == ShapeSurface::alpha_wrap ? "alpha_wrap" : "alpha_shape", points.size(),
        shape.alpha_seconds(), shape.surface_seconds(), shape.surface_offset() / d, clock.seconds(), wrong,
        100 * (shape.volume() / solid.volume - 1), 100 * (shape.alpha_shape_volume() / solid.volume - 1),
        shape.n_faces(), shape.closed_manifold() ? "closed" : "not", shape.n_components(),
        shape.alpha_radius() / d, shape.optimal_alpha_radius() / d);
    EXPECT_EQ(wrong, 0u);
  }
}

}  // namespace
}  // namespace gravel::handoff
