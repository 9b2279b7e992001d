// Normal estimation and orientation against analytic normals: a torus (not star-shaped from its
// centre), an open hemisphere, a thin disc whose faces are each other's neighbours, and given
// normals turned outward.
#include <cmath>
#include <cstdio>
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

void test_normals_estimated_and_oriented(void**) {
  // A torus is not star-shaped from its centre: orientation must really propagate.
  std::vector<Point3> p, truth;
  scan_test::torus_points(90, 30, 1, 0.35, p, &truth);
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
      cmocka_unit_test(test_normals_estimated_and_oriented),
      cmocka_unit_test(test_normals_on_a_thin_disc),
      cmocka_unit_test(test_given_normals_turned_outward),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
