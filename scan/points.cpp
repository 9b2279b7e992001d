// Cleaning a parsed point set, the model normalisation and the build options.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <Eigen/Dense>

#include "scan/scan.hpp"

namespace furrow::scan {

namespace {

// The points' extent in the range where doubles still resolve it: finite, well above the
// subnormals, and not lost in the coordinates' own precision. Everything after this works in
// model units (the box scaled to about 1.6), so any extent in that range is fitted alike.
constexpr double least_extent = 1e-290;
constexpr double least_relative_extent = 1e-12;

bool usable_extent(const std::vector<Point3>& pts, std::string& problem) {
  const Bounds b = bounds_of(pts);
  const Point3 e = b.extent();
  const double longest = std::max({e.x, e.y, e.z});
  double magnitude = 0;
  for (int a = 0; a < 3; ++a) magnitude = std::max({magnitude, std::fabs(b.lo[a]), std::fabs(b.hi[a])});
  char text[160];
  if (!std::isfinite(longest)) {
    std::snprintf(text, sizeof text, "the points span more than the floating-point range (coordinates up to %.3g)", magnitude);
  } else if (longest < least_extent) {
    std::snprintf(text, sizeof text, "the points span only %.3g, below the usable floating-point range (at least %.0e)",
                  longest, least_extent);
  } else if (longest < least_relative_extent * magnitude) {
    std::snprintf(text, sizeof text, "the points span only %.3g at coordinates of %.3g: below the numbers' precision",
                  longest, magnitude);
  } else {
    return true;
  }
  problem = text;
  return false;
}

// A line (or a near-line) spans no surface: every point within a tiny fraction of the extent
// from the principal axis. Measured on the points scaled to their box, so the answer does not
// depend on the units (1e160 or 1e-200 would overflow or underflow the covariance).
bool not_on_a_line(const std::vector<Point3>& pts, std::string& problem) {
  const Bounds b = bounds_of(pts);
  const Point3 e = b.extent();
  const double unit = 1 / std::max({e.x, e.y, e.z});
  const Point3 mid = b.center();
  Point3 c;
  for (const Point3& p : pts) c = c + (p - mid) * unit;
  c = c * (1.0 / double(pts.size()));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Point3& p : pts) {
    const Point3 q = (p - mid) * unit - c;
    const Eigen::Vector3d d(q.x, q.y, q.z);
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d axis = eig.eigenvectors().col(2);
  const Point3 a{axis.x(), axis.y(), axis.z()};
  double along = 0, off = 0;
  for (const Point3& p : pts) {
    const Point3 d = (p - mid) * unit - c;
    const double t = dot(d, a);
    along = std::max(along, std::fabs(t));
    off = std::max(off, norm(d - a * t));
  }
  if (off <= 1e-9 * along) {
    problem = "all points lie on one line";
    return false;
  }
  return true;
}

// A normal made unit length without squaring huge or tiny components; false if it has no direction.
bool make_unit(Point3& n) {
  const double big = std::max({std::fabs(n.x), std::fabs(n.y), std::fabs(n.z)});
  if (!(big > 0) || !std::isfinite(big)) return false;
  n = n * (1 / big);
  const double len = norm(n);
  if (!(len > 1e-12)) return false;
  n = n * (1 / len);
  return true;
}

}  // namespace

bool clean_points(PointCloud& cloud, CleanReport& report, std::string& problem) {
  report = CleanReport{};
  std::vector<Point3>& pts = cloud.points;
  if (pts.empty()) {
    problem = "no points";
    return false;
  }
  if (!cloud.normals.empty() && cloud.normals.size() != pts.size()) {
    cloud.normals.clear();
    report.normals_dropped = true;
  }
  for (Point3& n : cloud.normals)
    if (!make_unit(n)) {
      cloud.normals.clear();
      report.normals_dropped = true;
      break;
    }

  // Exact duplicates would make two rows of the interpolation matrix equal; the first copy
  // stays (with its normal).
  std::vector<uint32_t> idx(pts.size());
  std::iota(idx.begin(), idx.end(), 0u);
  auto less = [&](uint32_t a, uint32_t b) {
    const Point3& p = pts[a];
    const Point3& q = pts[b];
    if (p.x != q.x) return p.x < q.x;
    if (p.y != q.y) return p.y < q.y;
    if (p.z != q.z) return p.z < q.z;
    return a < b;
  };
  std::sort(idx.begin(), idx.end(), less);
  std::vector<uint8_t> keep(pts.size(), 1);
  std::vector<uint32_t> copy_of(pts.size());  // the copy that stays, for each point
  for (size_t i = 0; i < idx.size(); ++i) {
    const bool repeat = i > 0 && pts[idx[i]] == pts[idx[i - 1]];
    if (repeat) keep[idx[i]] = 0;
    copy_of[idx[i]] = repeat ? copy_of[idx[i - 1]] : idx[i];
  }
  for (const Face& f : cloud.faces)
    for (uint32_t c : f.v)
      if (c >= pts.size()) {
        problem = "face corner " + std::to_string(c) + " out of range (" + std::to_string(pts.size()) + " points)";
        return false;
      }
  const size_t distinct = size_t(std::count(keep.begin(), keep.end(), uint8_t(1)));
  if (distinct == 1 && pts.size() > 1) {
    problem = "all " + std::to_string(pts.size()) + " points are identical";
    return false;
  }
  if (distinct < min_points) {
    problem = distinct == pts.size()
                  ? "only " + std::to_string(pts.size()) + (pts.size() == 1 ? " point" : " points") + " (at least " +
                        std::to_string(min_points) + " needed)"
                  : "only " + std::to_string(distinct) + " distinct points among " + std::to_string(pts.size()) +
                        " (at least " + std::to_string(min_points) + " needed)";
    return false;
  }
  report.duplicates_merged = pts.size() - distinct;
  if (report.duplicates_merged > 0) {
    size_t w = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!keep[i]) continue;
      pts[w] = pts[i];
      if (!cloud.normals.empty()) cloud.normals[w] = cloud.normals[i];
      ++w;
    }
    pts.resize(w);
    if (!cloud.normals.empty()) cloud.normals.resize(w);
  }
  // Faces onto the copies that stay, in their new numbering.
  std::vector<uint32_t> new_index(keep.size(), 0);
  for (size_t i = 0, w = 0; i < keep.size(); ++i)
    if (keep[i]) new_index[i] = uint32_t(w++);
  size_t kept_faces = 0;
  for (const Face& f : cloud.faces) {
    Face g;
    for (int c = 0; c < 3; ++c) g.v[c] = new_index[copy_of[f.v[c]]];
    if (g.v[0] == g.v[1] || g.v[1] == g.v[2] || g.v[2] == g.v[0]) continue;
    cloud.faces[kept_faces++] = g;
  }
  report.degenerate_faces = cloud.faces.size() - kept_faces;
  cloud.faces.resize(kept_faces);

  return usable_extent(pts, problem) && not_on_a_line(pts, problem);
}

Normalization normalization_for(const Bounds& b) {
  Normalization n;
  n.center = b.center();
  const Point3 e = b.extent();
  const double longest = std::max({e.x, e.y, e.z});
  n.scale = longest > 0 ? 2 * model_half_extent / longest : 1;
  return n;
}

bool check_options(const BuildOptions& o, std::string& problem) {
  const std::string resolutions = std::to_string(min_resolution) + ".." + std::to_string(max_resolution);
  if (o.resolution < min_resolution || o.resolution > max_resolution) {
    problem = "resolution " + std::to_string(o.resolution) + " is out of range (" + resolutions + ")";
    return false;
  }
  if (!std::isfinite(o.support) || o.support < 0 || o.support > max_support) {
    char text[64];
    std::snprintf(text, sizeof text, "%.6g", o.support);
    problem = std::string("support ") + text + " is out of range (0 for automatic, or up to " + std::to_string(int(max_support)) +
              " diagonal)";
    return false;
  }
  if (o.levels < 0 || o.levels > max_levels) {
    problem = "levels " + std::to_string(o.levels) + " is out of range (0 for automatic, or 1.." + std::to_string(max_levels) + ")";
    return false;
  }
  return true;
}

std::string options_key(const BuildOptions& o) {
  char buf[96];
  static const char* const holes[] = {"auto", "close", "open"};
  std::snprintf(buf, sizeof buf, "res=%u support=%.17g levels=%d holes=%s", o.resolution, o.support, o.levels,
                holes[int(o.holes)]);
  return buf;
}

}  // namespace furrow::scan
