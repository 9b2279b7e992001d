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

inline std::string make_temp_dir(const char* tag) {
  std::string pattern = std::string("/tmp/furrow-") + tag + "-XXXXXX";
  const char* d = mkdtemp(pattern.data());
  return d ? std::string(d) : std::string();
}

inline std::vector<std::string> dir_entries(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d))
      if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) names.push_back(e->d_name);
    closedir(d);
  }
  return names;
}

inline void remove_tree(const std::string& dir) {
  for (const std::string& n : dir_entries(dir)) {
    const std::string p = dir + "/" + n;
    struct stat st {};
    if (lstat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) remove_tree(p);
    else unlink(p.c_str());
  }
  rmdir(dir.c_str());
}

inline void write_bytes(const std::string& path, const void* data, size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return;
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
}
inline void write_text(const std::string& path, const std::string& text) { write_bytes(path, text.data(), text.size()); }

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
