#include "readers.hpp"

#include "gravel/core/constants.hpp"
#include "gravel/core/strings.hpp"

namespace gravel::config {
namespace {

constexpr const char* kTreeKeys[] = {"theta", "order", "bucket_size"};

Softening read_softening(Section& s, bool plummer_allowed) {
  Softening softening;
  const std::string kernel = s.choice("softening", {"spline", "plummer"}, "spline");
  if (kernel == "plummer") {
    if (!plummer_allowed)
      s.fail("softening",
             "= \"plummer\" is only available with gravity.solver = \"direct\"; the tree uses the "
             "spline with 2h = R_i + R_j, which is exactly Newtonian between separated spheres");
    softening.kernel = Softening::Kernel::plummer;
    softening.plummer_length = s.quantity("plummer_length", units::length, std::nullopt);
    if (!(softening.plummer_length > 0.0))
      s.fail("plummer_length", "must be > 0, got " + with_unit(softening.plummer_length, units::length));
  } else {
    forbid_unless(s, "plummer_length", false, "gravity.softening = \"spline\" (it uses the particle radii)");
  }
  return softening;
}

double read_G(Section& s) {
  const double G = s.quantity("G", units::gravitational_constant, constants::G);
  if (!(G > 0.0)) s.fail("G", "must be > 0, got " + with_unit(G, units::gravitational_constant));
  return G;
}

}  // namespace

void read_gravity(Section& s, Gravity& gravity) {
  const std::string solver = s.choice("solver", {"tree", "direct", "none"}, "tree");
  if (solver == "none") {
    for (const char* key : {"G", "softening", "plummer_length", "theta", "order", "bucket_size"})
      forbid_unless(
          s, key, false,
          "has no effect with gravity.solver = \"none\" (remove it, or choose \"tree\" or \"direct\")");
    gravity = GravityNone{};
    return;
  }
  if (solver == "direct") {
    for (const char* key : kTreeKeys)
      forbid_unless(s, key, false, "only applies to gravity.solver = \"tree\" (direct summation is exact)");
    GravityDirect g;
    g.G = read_G(s);
    g.softening = read_softening(s, true);
    gravity = g;
    return;
  }
  GravityTree g;
  g.G = read_G(s);
  g.softening = read_softening(s, false);
  g.theta = s.number("theta", 0.7);
  if (!(g.theta > 0.0 && g.theta <= 1.0))
    s.fail("theta", "must be in (0, 1] (opening angle; 0.5-0.8 is usual), got " + format_double(g.theta));
  const std::int64_t order = s.integer("order", 4);
  if (order < 1 || order > 4)
    s.fail("order", "must be 1, 2, 3 or 4 (monopole to hexadecapole), got " + std::to_string(order));
  g.order = static_cast<int>(order);
  const std::int64_t bucket = s.integer("bucket_size", 16);
  if (bucket < 1 || bucket > 256) s.fail("bucket_size", "must be in [1, 256], got " + std::to_string(bucket));
  g.bucket_size = static_cast<int>(bucket);
  gravity = g;
}

}  // namespace gravel::config
