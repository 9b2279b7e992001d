// Helpers shared by the scan tests: synthetic point sets and their text form.
#pragma once

#include <algorithm>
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


// A torus around the y axis (ring radius R, tube radius r): nu points round the ring by nv
// round the tube, every other ring of the tube turned by half a step; with outward normals.
inline void torus_points(size_t nu, size_t nv, double R, double r, std::vector<Point3>& points,
                         std::vector<Point3>* normals = nullptr) {
  for (size_t i = 0; i < nu; ++i)
    for (size_t j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * (double(i) + 0.5 * double(j % 2)) / double(nu), v = 2 * M_PI * double(j) / double(nv);
      const Point3 ring{std::cos(u), 0, std::sin(u)};
      points.push_back(ring * (R + r * std::cos(v)) + Point3{0, r * std::sin(v), 0});
      if (normals) normals->push_back(ring * std::cos(v) + Point3{0, std::sin(v), 0});
    }
}

// A unit sphere sampled by n_body points with a thin tube along +x (radius tube_radius, from
// x = 0.9 to 1.9, capped) sampled every tube_spacing: a sparse body with a fine part.
inline void sphere_with_tube(size_t n_body, double tube_radius, double tube_spacing, std::vector<Point3>& points) {
  std::vector<Point3> body;
  fibonacci_sphere(n_body, {0, 0, 0}, 1, body);
  points.clear();
  for (const Point3& p : body)
    if (p.x <= 0 || std::hypot(p.y, p.z) >= 1.5 * tube_radius) points.push_back(p);
  const size_t around = std::max<size_t>(6, size_t(2 * M_PI * tube_radius / tube_spacing));
  const size_t along = size_t(1.0 / tube_spacing);
  for (size_t j = 0; j <= along; ++j)
    for (size_t k = 0; k < around; ++k) {
      const double a = 2 * M_PI * (double(k) + 0.5 * double(j % 2)) / double(around);
      points.push_back({0.9 + double(j) / double(along), tube_radius * std::cos(a), tube_radius * std::sin(a)});
    }
  for (int ring = 1; ring < 4; ++ring) {
    const double r = tube_radius * ring / 4;
    const size_t m = std::max<size_t>(3, size_t(2 * M_PI * r / tube_spacing));
    for (size_t k = 0; k < m; ++k)
      points.push_back({1.9, r * std::cos(2 * M_PI * double(k) / double(m)), r * std::sin(2 * M_PI * double(k) / double(m))});
  }
  points.push_back({1.9, 0, 0});
}

// Reads a point file; false (with the error printed) when it does not read.
inline bool read_or_report(const std::string& path, furrow::scan::PointCloud& cloud) {
  std::string error;
  if (furrow::scan::read_point_file(path, cloud, error)) return true;
  std::fprintf(stderr, "unexpected error: %s\n", error.c_str());
  return false;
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
