// Helpers shared by the scan tests: deterministic random numbers, synthetic point sets, and
// temporary folders and files.
#pragma once

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "scan/scan.hpp"
#include "test_files.hpp"

namespace scan_test {

using furrow::scan::Point3;

struct SplitMix64 {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * double(next() >> 11) * 0x1.0p-53; }
};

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

using furrow_test::make_temp_dir;
using furrow_test::dir_entries;
using furrow_test::remove_tree;
using furrow_test::write_bytes;
using furrow_test::write_text;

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
