// The contacts' share of the balancer's cost (Ssdem::add_work): each body carries half of each of its
// candidate pairs, a lone body nothing, and the work lands on the body's row after someone else (a tree
// build) reorders the particles without telling the contacts.
#include <gtest/gtest.h>

#include <map>

#include "contact_scenes.hpp"
#include "gravel/contact/ssdem.hpp"
#include "gravel/core/rng.hpp"

namespace gravel::contact {
namespace {

std::map<std::uint64_t, double> work_by_id(const particles::ParticleSet& p) {
  std::map<std::uint64_t, double> w;
  for (std::size_t i = 0; i < p.size(); ++i) w[p.id[i]] = p.work[i];
  return w;
}

TEST(ContactWork, HalfOfEachCandidatePairOnEachSideFollowingAReorder) {
  particles::ParticleSet p = test::pressed_cluster(2000, 1000, 11, 0.985);
  const std::uint64_t lone = p.id.back();
  p.position.back() = Vec3(1e7, 0.0, 0.0);  // far from everything: no candidates
  const parallel::Communicator self{MPI_COMM_SELF};
  const config::Ssdem law = test::all_slots_law();
  Ssdem s(law, spring_scales(law, p, self));
  s.rebuild(p, s.scales().max_dt, {}, self);
  p.require(particles::Field::work);
  s.add_work(p);
  const std::map<std::uint64_t, double> first = work_by_id(p);

  // The candidate pairs of each body, counted from the list by ids.
  std::map<std::uint64_t, int> pairs;
  const ContactArrays& P = s.pairs().contacts();
  for (std::size_t k = 0; k < P.size(); ++k) ++pairs[s.bodies().id[P.a[k]]], ++pairs[s.bodies().id[P.b[k]]];
  ASSERT_GT(P.size(), p.size());  // a pressed cluster: several candidates per body
  const std::uint64_t some = P.size() > 0 ? s.bodies().id[P.a[0]] : 0;
  const double per_side = first.at(some) / pairs.at(some);
  ASSERT_GT(per_side, 0.0);
  double total = 0.0;
  for (const auto& [id, w] : first) {
    EXPECT_DOUBLE_EQ(w, per_side * (pairs.contains(id) ? pairs.at(id) : 0)) << "particle " << id;
    total += w;
  }
  EXPECT_EQ(first.at(lone), 0.0);
  EXPECT_DOUBLE_EQ(total, 2.0 * per_side * static_cast<double>(P.size()));

  // Someone else shuffles the rows; the work, added on top of what is there, follows the ids.
  Rng rng(3);
  std::vector<std::uint32_t> order(p.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  for (std::size_t i = order.size() - 1; i > 0; --i)
    std::swap(order[i],
              order[static_cast<std::size_t>(rng.uniform() * static_cast<double>(i + 1)) % (i + 1)]);
  p.permute(order);
  for (double& w : p.work) w = 1.0;
  s.add_work(p);
  for (const auto& [id, w] : work_by_id(p)) EXPECT_DOUBLE_EQ(w, 1.0 + first.at(id)) << "particle " << id;
}

}  // namespace
}  // namespace gravel::contact
