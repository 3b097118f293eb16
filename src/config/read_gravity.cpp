#include "readers.hpp"

namespace gravel::config {
namespace {

constexpr const Table& K = keys::gravity;

Softening read_softening(Section& s, bool plummer_allowed) {
  Softening softening;
  softening.kernel = Softening::kernel_of(s.choice(K["softening"]));
  if (softening.kernel == Softening::Kernel::plummer) {
    if (!plummer_allowed)
      s.fail("softening",
             "= \"plummer\" is only available with gravity.solver = \"direct\"; the tree uses the "
             "spline with 2h = R_i + R_j, which is exactly Newtonian between separated spheres");
    softening.plummer_length = s.quantity(K["plummer_length"]);
  } else {
    forbid_unless(s, "plummer_length", false, "gravity.softening = \"spline\" (it uses the particle radii)");
  }
  return softening;
}

}  // namespace

void read_gravity(Section& s, Gravity& gravity) {
  const std::string solver = s.choice(K["solver"]);
  if (solver == "none") {
    for (const KeySpec& key : K.keys)
      if (key.name != "solver" && key.name != "uniform")
        forbid_unless(
            s, key.name, false,
            "has no effect with gravity.solver = \"none\" (remove it, or choose \"tree\" or \"direct\")");
    gravity = GravityNone{};
    return;
  }
  if (solver == "direct") {
    for (const char* key : {"theta", "order", "bucket_size"})
      forbid_unless(s, key, false, "only applies to gravity.solver = \"tree\" (direct summation is exact)");
    GravityDirect g;
    g.G = s.quantity(K["G"]);
    g.softening = read_softening(s, true);
    gravity = g;
    return;
  }
  GravityTree g;
  g.G = s.quantity(K["G"]);
  g.softening = read_softening(s, false);
  g.theta = s.number(K["theta"]);
  g.order = static_cast<int>(s.integer(K["order"]));
  g.bucket_size = static_cast<int>(s.integer(K["bucket_size"]));
  gravity = g;
}

}  // namespace gravel::config
