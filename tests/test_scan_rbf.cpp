// The Wendland function phi_3,1 the fit is built from: its values at exact points, its
// derivative against central differences, and positive definiteness in R^3 (the interpolation
// matrix of distinct points factors with positive pivots).
#include <cmath>
#include <vector>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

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

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_wendland_values),
      cmocka_unit_test(test_wendland_derivative),
      cmocka_unit_test(test_wendland_matrix_is_positive_definite),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
