// Scan building blocks: the Wendland function (values, derivative, positive definiteness), the
// octree (radius and k-nearest queries against brute force, ordering), normal estimation and
// orientation against analytic normals.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <set>
#include <vector>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "scan/scan.hpp"
#include "tests/scan_testutil.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::scan;
using scan_test::SplitMix64;

namespace {

void test_wendland_values(void**) {
  // phi(r) = (1 - r)^4 (4 r + 1), written out at a few exact points.
  assert_true(wendland(0) == 1);
  assert_true(std::fabs(wendland(0.5) - 0.0625 * 3) < 1e-15);
  assert_true(std::fabs(wendland(0.25) - 0.31640625 * 2) < 1e-15);
  assert_true(std::fabs(wendland(0.75) - 0.00390625 * 4) < 1e-15);
  assert_true(wendland(1) == 0);
  assert_true(wendland(1.5) == 0);
  assert_true(wendland(1e9) == 0);
  // Decreasing on [0, 1], never negative.
  double last = 2;
  for (int i = 0; i <= 1000; ++i) {
    const double v = wendland(i / 1000.0);
    assert_true(v >= 0 && v <= last);
    last = v;
  }
}

void test_wendland_derivative(void**) {
  assert_true(wendland_derivative(0) == 0);
  assert_true(wendland_derivative(1) == 0);
  assert_true(wendland_derivative(2) == 0);
  // Against central differences, including near both ends of the support.
  for (int i = 1; i < 1000; ++i) {
    const double r = i / 1000.0;
    const double h = 1e-6;
    const double numeric = (wendland(r + h) - wendland(r - h)) / (2 * h);
    assert_true(std::fabs(numeric - wendland_derivative(r)) < 1e-7);
  }
  // C2 at the origin and at the edge of the support: the derivative goes to zero at both.
  assert_true(std::fabs(wendland_derivative(1e-6)) < 1e-4);
  assert_true(std::fabs(wendland_derivative(1 - 1e-4)) < 1e-9);
}

// Wendland's phi_3,1 is positive definite in R^3: the interpolation matrix of any distinct points
// factors with positive pivots.
void test_wendland_matrix_is_positive_definite(void**) {
  SplitMix64 rng{7};
  std::vector<Point3> p(400);
  for (Point3& q : p) q = {rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 1)};
  // A few close pairs make it badly conditioned but still definite.
  for (int i = 0; i < 20; ++i) p[size_t(i) + 100] = p[size_t(i)] + Point3{1e-3, 0, 0};
  const double support = 0.35;
  std::vector<Eigen::Triplet<double>> t;
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = 0; j < p.size(); ++j) {
      const double v = wendland(norm(p[i] - p[j]) / support);
      if (v != 0) t.emplace_back(int(i), int(j), v);
    }
  Eigen::SparseMatrix<double> a(int(p.size()), int(p.size()));
  a.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(a);
  assert_int_equal(ldlt.info(), Eigen::Success);
  assert_true(ldlt.vectorD().minCoeff() > 0);
}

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

void torus_points(size_t nu, size_t nv, std::vector<Point3>& p, std::vector<Point3>& n) {
  const double R = 1, r = 0.35;
  for (size_t i = 0; i < nu; ++i)
    for (size_t j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * (double(i) + 0.5 * double(j % 2)) / double(nu), v = 2 * M_PI * double(j) / double(nv);
      const Point3 ring{std::cos(u), 0, std::sin(u)};
      const Point3 out = ring * std::cos(v) + Point3{0, std::sin(v), 0};
      p.push_back(ring * R + out * r);
      n.push_back(out);
    }
}

void test_normals_estimated_and_oriented(void**) {
  // A torus is not star-shaped from its centre: orientation must really propagate.
  std::vector<Point3> p, truth;
  torus_points(90, 30, p, truth);
  Octree tree;
  tree.build(p);
  std::vector<Point3> n;
  estimate_normals(p, tree, 12, n, 2);
  for (size_t i = 0; i < p.size(); ++i) assert_true(std::fabs(dot(n[i], truth[i])) > 0.98);
  orient_normals(p, tree, 12, n);
  for (size_t i = 0; i < p.size(); ++i) assert_true(dot(n[i], truth[i]) > 0.98);

  // An open, unevenly sampled patch (half a sphere) is oriented outward too.
  std::vector<Point3> hemi, hemi_truth, all, all_truth;
  scan_test::fibonacci_sphere(3000, {0.2, 0.1, 0}, 2, all, &all_truth);
  for (size_t i = 0; i < all.size(); ++i)
    if (all_truth[i].y > -0.2) {
      hemi.push_back(all[i]);
      hemi_truth.push_back(all_truth[i]);
    }
  tree.build(hemi);
  estimate_normals(hemi, tree, 12, n, 1);
  orient_normals(hemi, tree, 12, n);
  for (size_t i = 0; i < hemi.size(); ++i) assert_true(dot(n[i], hemi_truth[i]) > 0.97);
}

// Points on both faces of a thin disc (like a rabbit's ear) are each other's nearest
// neighbours, and their normals are just as parallel as along a face: orientation must go
// round the rim, not straight through the disc.
void test_normals_on_a_thin_disc(void**) {
  // A disc of radius R with a rounded rim of radius c, 6000 points: the faces 0.08 apart, the
  // spacing about 0.035, so a point's nearest neighbours reach the other face.
  const double R = 1, c = 0.04;
  const double face_area = M_PI * R * R, rim_area = 2 * M_PI * (M_PI * R * c + 2 * c * c);
  SplitMix64 rng{41};
  std::vector<Point3> p, truth;
  while (p.size() < 6000) {
    if (rng.uniform(0, 2 * face_area + rim_area) < 2 * face_area) {
      const double r = R * std::sqrt(rng.uniform(0, 1)), a = rng.uniform(0, 2 * M_PI);
      const double side = p.size() % 2 ? 1 : -1;
      p.push_back({r * std::cos(a), r * std::sin(a), side * c});
      truth.push_back({0, 0, side});
    } else {
      const double u = rng.uniform(0, 2 * M_PI), v = rng.uniform(-M_PI / 2, M_PI / 2);
      if (rng.uniform(0, R + c) > R + c * std::cos(v)) continue;  // area element (R + c cos v)
      const Point3 n{std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v)};
      p.push_back(Point3{R * std::cos(u), R * std::sin(u), 0} + n * c);
      truth.push_back(n);
    }
  }
  Octree tree;
  tree.build(p);
  std::vector<Point3> normals;
  estimate_normals(p, tree, normal_neighbours, normals, 2);
  orient_normals(p, tree, orientation_neighbours, normals);
  // A normal more than 120 degrees off is flipped (a PCA normal up to 90 degrees off, where the
  // rim is sharper than the sampling, is an estimation error, not an orientation one).
  size_t flipped = 0, faces = 0, faces_flipped = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    flipped += dot(normals[i], truth[i]) < -0.5;
    if (std::fabs(truth[i].z) == 1) {
      ++faces;
      faces_flipped += dot(normals[i], truth[i]) < 0;
    }
  }
  std::printf("thin disc: %zu of %zu normals flipped, %zu of %zu on the faces point inward\n", flipped, p.size(),
              faces_flipped, faces);
  assert_true(flipped <= p.size() / 100);
}

void test_given_normals_turned_outward(void**) {
  std::vector<Point3> p, n;
  scan_test::fibonacci_sphere(500, {1, 2, 3}, 0.5, p, &n);
  std::vector<Point3> inward = n;
  for (Point3& v : inward) v = -v;
  assert_true(make_normals_outward(p, inward));
  for (size_t i = 0; i < p.size(); ++i) assert_true(dot(inward[i], n[i]) > 0.999);
  std::vector<Point3> outward = n;
  assert_false(make_normals_outward(p, outward));
  assert_true(outward == n);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_wendland_values),
      cmocka_unit_test(test_wendland_derivative),
      cmocka_unit_test(test_wendland_matrix_is_positive_definite),
      cmocka_unit_test(test_octree_radius_matches_brute_force),
      cmocka_unit_test(test_octree_nearest_matches_brute_force),
      cmocka_unit_test(test_octree_identical_points),
      cmocka_unit_test(test_octree_order_is_local),
      cmocka_unit_test(test_normals_estimated_and_oriented),
      cmocka_unit_test(test_normals_on_a_thin_disc),
      cmocka_unit_test(test_given_normals_turned_outward),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
