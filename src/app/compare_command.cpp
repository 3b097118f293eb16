#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "commands.hpp"
#include "gravel/core/error.hpp"
#include "gravel/io/snapshot.hpp"
#include "gravel/parallel/agree.hpp"

namespace gravel::app {

namespace {

constexpr const char* kHelp = R"(usage: gravel compare A.h5 B.h5 [--tolerance REL]

Compares two snapshots or checkpoints particle by particle (matched by id): positions, velocities,
masses and radii. Prints the largest difference of each, relative to max(|value|, rms of the field).
Exit status 0 if every difference is within REL (default 0: bit for bit identical), 1 otherwise.
Use it to check that a restarted run reproduces an uninterrupted one.
)";

/// Rows sorted by id.
std::vector<std::size_t> order_by_id(const particles::ParticleSet& p) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });
  return order;
}

template <class Value>
double largest_difference(const std::vector<Value>& a, const std::vector<Value>& b,
                          const std::vector<std::size_t>& ia, const std::vector<std::size_t>& ib) {
  const auto norm = [](const Value& v) {
    if constexpr (std::is_same_v<Value, double>)
      return std::abs(v);
    else
      return v.norm();
  };
  double sum_squares = 0.0;
  for (const auto& v : a) sum_squares += norm(v) * norm(v);
  const double rms = std::sqrt(sum_squares / static_cast<double>(std::max<std::size_t>(a.size(), 1)));
  double worst = 0.0;
  for (std::size_t k = 0; k < ia.size(); ++k) {
    const double scale = std::max(norm(a[ia[k]]), rms);
    const double difference = norm(Value(a[ia[k]] - b[ib[k]]));
    if (difference > 0.0) worst = std::max(worst, scale > 0.0 ? difference / scale : INFINITY);
  }
  return worst;
}

}  // namespace

int compare_command(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  const double tolerance = std::stod(args.option("--tolerance").value_or("0"));
  const auto files = args.positional();
  if (files.size() != 2) throw UsageError("gravel compare needs two files (see gravel compare --help).");

  // The whole comparison on rank 0 alone: it needs both files complete, in id order.
  int status = 0;
  parallel::agree(comm, [&] {
    if (!comm.is_root()) return;
    const parallel::Communicator self(MPI_COMM_SELF);
    const auto a = io::read_snapshot(files[0], self).particles;
    const auto b = io::read_snapshot(files[1], self).particles;
    const auto ia = order_by_id(a), ib = order_by_id(b);
    bool same_ids = a.size() == b.size();
    for (std::size_t k = 0; same_ids && k < ia.size(); ++k) same_ids = a.id[ia[k]] == b.id[ib[k]];
    if (!same_ids)
      throw IoError(files[0] + " and " + files[1] + " do not hold the same particle ids (" +
                    std::to_string(a.size()) + " and " + std::to_string(b.size()) + " particles).");
    const double dx = largest_difference(a.position, b.position, ia, ib);
    const double dv = largest_difference(a.velocity, b.velocity, ia, ib);
    const double dm = largest_difference(a.mass, b.mass, ia, ib);
    const double dr = largest_difference(a.radius, b.radius, ia, ib);
    const double worst = std::max({dx, dv, dm, dr});
    std::printf(
        "%zu particles; largest relative difference: position %.3e, velocity %.3e, mass %.3e, "
        "radius %.3e -> %s\n",
        a.size(), dx, dv, dm, dr,
        worst == 0.0         ? "identical"
        : worst <= tolerance ? "within tolerance"
                             : "DIFFERENT");
    if (worst > tolerance) status = 1;
  });
  comm.broadcast(status);
  return status;
}

}  // namespace gravel::app
