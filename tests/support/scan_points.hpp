// Helpers shared by the scan tests: synthetic point sets and their text form.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "scan/scan.hpp"

namespace scan_test {

using furrow::scan::Point3;

// n points on a sphere by the golden-angle spiral (even spacing), with outward normals.
inline void fibonacci_sphere(size_t n, Point3 centre, double radius, std::vector<Point3>& points,
                             std::vector<Point3>* normals = nullptr) {
  points.clear();
  if (normals) normals->clear();
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (size_t i = 0; i < n; ++i) {
    const double y = 1 - 2 * (double(i) + 0.5) / double(n);
    const double r = std::sqrt(1 - y * y);
    const double a = golden * double(i);
    const Point3 u{r * std::cos(a), y, r * std::sin(a)};
    points.push_back(centre + u * radius);
    if (normals) normals->push_back(u);
  }
}


inline std::string xyz_text(const std::vector<Point3>& points, const std::vector<Point3>* normals = nullptr) {
  std::string s;
  char line[200];
  for (size_t i = 0; i < points.size(); ++i) {
    if (normals)
      std::snprintf(line, sizeof line, "%.17g %.17g %.17g %.17g %.17g %.17g\n", points[i].x, points[i].y, points[i].z,
                    (*normals)[i].x, (*normals)[i].y, (*normals)[i].z);
    else
      std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", points[i].x, points[i].y, points[i].z);
    s += line;
  }
  return s;
}

}  // namespace scan_test
