// The octree: radius and k-nearest queries against brute force (clusters and exact duplicates
// included), identical points, and an ordering that keeps neighbours close in index.
#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "scan/scan.hpp"
#include "tests/support/scan_points.hpp"
#include "tests/support/splitmix64.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::scan;
using furrow_test::SplitMix64;

namespace {

std::vector<Point3> test_cloud(uint64_t seed) {
  SplitMix64 rng{seed};
  std::vector<Point3> p;
  for (int i = 0; i < 1500; ++i) p.push_back({rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
  // A dense cluster and exact duplicates: uneven depth and leaves that cannot split.
  for (int i = 0; i < 800; ++i) p.push_back({rng.uniform(0.3, 0.31), rng.uniform(0.3, 0.31), rng.uniform(0.3, 0.31)});
  for (int i = 0; i < 50; ++i) p.push_back({0.5, -0.5, 0.25});
  return p;
}

void test_octree_radius_matches_brute_force(void**) {
  const std::vector<Point3> p = test_cloud(11);
  Octree tree;
  tree.build(p, 8);
  assert_int_equal(tree.size(), p.size());
  SplitMix64 rng{12};
  std::vector<uint32_t> found;
  for (int q = 0; q < 300; ++q) {
    const Point3 c = q % 3 == 0 ? p[rng.next() % p.size()]
                                : Point3{rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)};
    const double r = q % 5 == 0 ? 0.005 : rng.uniform(0.01, 0.6);
    tree.radius_search(c, r, found);
    std::set<uint32_t> got(found.begin(), found.end());
    assert_int_equal(got.size(), found.size());  // no point reported twice
    std::set<uint32_t> want;
    for (uint32_t i = 0; i < p.size(); ++i)
      if (distance2(p[i], c) <= r * r) want.insert(i);
    assert_true(got == want);
  }
}

void test_octree_nearest_matches_brute_force(void**) {
  const std::vector<Point3> p = test_cloud(21);
  Octree tree;
  tree.build(p, 12);
  SplitMix64 rng{22};
  std::vector<uint32_t> idx;
  std::vector<double> d2;
  for (int q = 0; q < 300; ++q) {
    const Point3 c{rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5)};
    const size_t k = size_t(1 + q % 40);
    tree.nearest(c, k, idx, d2);
    assert_int_equal(idx.size(), k);
    std::vector<double> all(p.size());
    for (size_t i = 0; i < p.size(); ++i) all[i] = distance2(p[i], c);
    std::vector<double> sorted = all;
    std::sort(sorted.begin(), sorted.end());
    for (size_t i = 0; i < k; ++i) {
      assert_true(d2[i] == sorted[i]);        // the k smallest distances, nearest first
      assert_true(all[idx[i]] == d2[i]);      // and the indices they belong to
    }
    double one = 0;
    const size_t n1 = tree.nearest_one(c, &one);
    assert_true(one == sorted[0] && all[n1] == sorted[0]);
  }
  // More neighbours than points: all of them.
  Octree small;
  small.build({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  small.nearest({0, 0, 0}, 10, idx, d2);
  assert_int_equal(idx.size(), 3);
  Octree empty;
  empty.build({});
  assert_true(empty.nearest_one({0, 0, 0}) == SIZE_MAX);
}

void test_octree_identical_points(void**) {
  std::vector<Point3> p(1000, Point3{0.25, 0.5, -1});
  Octree tree;
  tree.build(p, 4);
  std::vector<uint32_t> found;
  tree.radius_search({0.25, 0.5, -1}, 0, found);
  assert_int_equal(found.size(), 1000);
  tree.radius_search({0.3, 0.5, -1}, 0.01, found);
  assert_int_equal(found.size(), 0);
}

// The octree order keeps neighbours close in index: the mean index gap between neighbouring
// points is far smaller than in a shuffled order (what makes the fit's matrix banded).
void test_octree_order_is_local(void**) {
  SplitMix64 rng{31};
  std::vector<Point3> p;
  scan_test::fibonacci_sphere(4000, {0, 0, 0}, 1, p);
  for (size_t i = p.size() - 1; i > 0; --i) std::swap(p[i], p[rng.next() % (i + 1)]);
  Octree tree;
  tree.build(p);
  std::vector<uint32_t> position(p.size());
  std::vector<uint32_t> seen(p.size(), 0);
  for (uint32_t i = 0; i < p.size(); ++i) {
    position[tree.order()[i]] = i;
    ++seen[tree.order()[i]];
  }
  for (uint32_t s : seen) assert_int_equal(s, 1);  // a permutation
  double gap_input = 0, gap_octree = 0;
  size_t pairs = 0;
  std::vector<uint32_t> found;
  for (uint32_t i = 0; i < p.size(); ++i) {
    tree.radius_search(p[i], 0.15, found);
    for (uint32_t j : found) {
      gap_input += std::fabs(double(i) - double(j));
      gap_octree += std::fabs(double(position[i]) - double(position[j]));
      ++pairs;
    }
  }
  assert_true(pairs > 10 * p.size());
  assert_true(gap_octree < 0.1 * gap_input);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_octree_radius_matches_brute_force),
      cmocka_unit_test(test_octree_nearest_matches_brute_force),
      cmocka_unit_test(test_octree_identical_points),
      cmocka_unit_test(test_octree_order_is_local),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
