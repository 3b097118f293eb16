// tree: the build gives the same bits on any number of threads, so that runs restart bit-identically
// whatever OMP_NUM_THREADS: the cells (order, ranges, geometry) and the permutation, on sets large enough
// that the top splits run on all threads (partition.hpp: kParallelSplit) and many subtrees in parallel.
#include <gtest/gtest.h>
#include <omp.h>

#include <bit>
#include <cstdint>
#include <vector>

#include "gravel/tree/tree.hpp"
#include "test_scenes.hpp"

using namespace gravel;

namespace {

struct Built {
  std::vector<tree::Cell> cells;
  std::vector<std::uint32_t> order;
};

Built build_on(int threads, particles::ParticleSet p, int bucket_size) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  tree::Tree t;
  t.build(p, bucket_size);
  omp_set_num_threads(saved);
  return {t.cells(), t.original_index()};
}

bool same_bits(const Vec3& a, const Vec3& b) {
  for (int d = 0; d < 3; ++d)
    if (std::bit_cast<std::uint64_t>(a[d]) != std::bit_cast<std::uint64_t>(b[d])) return false;
  return true;
}

bool same_bits(const tree::Cell& a, const tree::Cell& b) {
  const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  return a.first == b.first && a.count == b.count && a.left == b.left && a.right == b.right &&
         same_bits(a.box.lo, b.box.lo) && same_bits(a.box.hi, b.box.hi) && same_bits(a.com, b.com) &&
         bits(a.mass) == bits(b.mass) && bits(a.b_max) == bits(b.b_max) &&
         bits(a.max_radius) == bits(b.max_radius);
}

void expect_same_on_any_thread_count(const particles::ParticleSet& p, int bucket_size, const char* what) {
  const Built one = build_on(1, p, bucket_size);
  for (const int threads : {2, 3}) {
    const Built other = build_on(threads, p, bucket_size);
    EXPECT_EQ(one.order, other.order) << what << ", " << threads << " threads";
    ASSERT_EQ(one.cells.size(), other.cells.size()) << what << ", " << threads << " threads";
    std::size_t differ = 0;
    for (std::size_t c = 0; c < one.cells.size(); ++c) differ += !same_bits(one.cells[c], other.cells[c]);
    EXPECT_EQ(differ, 0u) << what << ": cells that differ on " << threads << " threads";
  }
}

}  // namespace

TEST(TreeThreadCount, OneTwoAndThreeThreadsBuildTheSameTree) {
  const auto ball = testing_support::random_ball(300000, 100.0, 1.0, 0.01, 31);
  expect_same_on_any_thread_count(ball, 16, "ball");
  expect_same_on_any_thread_count(ball, 1, "ball, bucket 1");
}

// A rubble pile 1 au from the origin: the top splits re-express their float coordinates (build.cpp).
TEST(TreeThreadCount, FarClusterBuildsTheSameTree) {
  auto far = testing_support::random_ball(200000, 1.0e3, 1.0, 1.0, 32);
  for (auto& x : far.position) x += Vec3(1.5e11, 4.5e10, 0.0);
  expect_same_on_any_thread_count(far, 16, "far cluster");
}
