// Measuring a grid: its zero level set as triangles, point-to-surface distances, and the
// check that no zero crossing lies far from the data.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include "scan/parallel.hpp"
#include "scan/scan.hpp"

namespace furrow::scan {

namespace {

Point3 sample_position(const VoxelGrid& g, uint32_t i, uint32_t j, uint32_t k) {
  const double h = double(g.cell().raw) / fx::one_raw;
  return {double(g.origin().x.raw) / fx::one_raw + i * h, double(g.origin().y.raw) / fx::one_raw + j * h,
          double(g.origin().z.raw) / fx::one_raw + k * h};
}

// The value at a node, the band's where an open scan's band is the larger.
double sample_value(const VoxelGrid& g, uint32_t i, uint32_t j, uint32_t k) {
  return double(g.node_value(i, j, k).raw) / fx::one_raw;
}

Point3 crossing(const Point3& a, double va, const Point3& b, double vb) {
  const double t = va / (va - vb);
  return a + (b - a) * t;
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Point3 closest_on_triangle(const Point3& p, const Point3& a, const Point3& b, const Point3& c) {
  const Point3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Point3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Point3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1 / (va + vb + vc);
  if (!std::isfinite(denom)) {  // degenerate triangle: nearest of its edges' ends
    const double da = distance2(p, a), db = distance2(p, b), dc = distance2(p, c);
    return da <= db && da <= dc ? a : (db <= dc ? b : c);
  }
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace

void extract_zero_set(const VoxelGrid& g, std::vector<Triangle>& out) {
  out.clear();
  if (g.nx() < 2 || g.ny() < 2 || g.nz() < 2) return;
  // Kuhn split of the cube into six tetrahedra along the main diagonal: consistent between
  // neighbouring cells, so the pieces join without cracks.
  static constexpr int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (uint32_t k = 0; k + 1 < g.nz(); ++k)
    for (uint32_t j = 0; j + 1 < g.ny(); ++j)
      for (uint32_t i = 0; i + 1 < g.nx(); ++i) {
        double v[8];
        int negative = 0;
        for (int c = 0; c < 8; ++c) {
          v[c] = sample_value(g, i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          negative += v[c] < 0 ? 1 : 0;
        }
        if (negative == 0 || negative == 8) continue;
        Point3 p[8];
        for (int c = 0; c < 8; ++c) p[c] = sample_position(g, i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        for (const auto& perm : perms) {
          const int ids[4] = {0, 1 << perm[0], (1 << perm[0]) | (1 << perm[1]), 7};
          int neg[4], pos[4], nn = 0, np = 0;
          for (int t = 0; t < 4; ++t) (v[ids[t]] < 0 ? neg[nn++] : pos[np++]) = ids[t];
          if (nn == 0 || np == 0) continue;
          auto x = [&](int a, int b) { return crossing(p[a], v[a], p[b], v[b]); };
          if (nn == 1) {
            out.push_back({x(neg[0], pos[0]), x(neg[0], pos[1]), x(neg[0], pos[2])});
          } else if (np == 1) {
            out.push_back({x(pos[0], neg[0]), x(pos[0], neg[1]), x(pos[0], neg[2])});
          } else {
            const Point3 ac = x(neg[0], pos[0]), ad = x(neg[0], pos[1]), bd = x(neg[1], pos[1]), bc = x(neg[1], pos[0]);
            out.push_back({ac, ad, bd});
            out.push_back({ac, bd, bc});
          }
        }
      }
}

MeshDistance::MeshDistance(const std::vector<Triangle>& triangles) : triangles_(triangles) {
  if (triangles_.empty()) return;
  Bounds b{triangles_[0].a, triangles_[0].a};
  double edge_sum = 0;
  for (const Triangle& t : triangles_) {
    for (const Point3* q : {&t.a, &t.b, &t.c})
      for (int a = 0; a < 3; ++a) {
        b.lo[a] = std::min(b.lo[a], (*q)[a]);
        b.hi[a] = std::max(b.hi[a], (*q)[a]);
      }
    edge_sum += std::sqrt(std::max({distance2(t.a, t.b), distance2(t.b, t.c), distance2(t.c, t.a)}));
  }
  lo_ = b.lo;
  const Point3 e = b.extent();
  cell_ = std::max({2 * edge_sum / double(triangles_.size()), b.diagonal() / 1000, 1e-12});
  // Keep the bucket grid to a few million cells.
  for (;;) {
    uint64_t cells = 1;
    for (int a = 0; a < 3; ++a) {
      n_[a] = int(std::floor(e[a] / cell_)) + 1;
      cells *= uint64_t(n_[a]);
    }
    if (cells <= 4000000) break;
    cell_ *= 1.5;
  }
  const size_t cells = size_t(n_[0]) * size_t(n_[1]) * size_t(n_[2]);
  start_.assign(cells + 1, 0);
  auto for_cells = [&](const Triangle& t, auto&& f) {
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      const double mn = std::min({t.a[a], t.b[a], t.c[a]}), mx = std::max({t.a[a], t.b[a], t.c[a]});
      lo[a] = std::clamp(int(std::floor((mn - lo_[a]) / cell_)), 0, n_[a] - 1);
      hi[a] = std::clamp(int(std::floor((mx - lo_[a]) / cell_)), 0, n_[a] - 1);
    }
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) f((size_t(k) * size_t(n_[1]) + size_t(j)) * size_t(n_[0]) + size_t(i));
  };
  for (const Triangle& t : triangles_) for_cells(t, [&](size_t c) { ++start_[c + 1]; });
  for (size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  items_.resize(start_[cells]);
  std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
  for (uint32_t ti = 0; ti < triangles_.size(); ++ti) for_cells(triangles_[ti], [&](size_t c) { items_[fill[c]++] = ti; });
}

double MeshDistance::distance(const Point3& p, double limit) const {
  if (triangles_.empty()) return limit;
  int c[3];
  for (int a = 0; a < 3; ++a) c[a] = std::clamp(int(std::floor((p[a] - lo_[a]) / cell_)), 0, n_[a] - 1);
  double best2 = limit * limit;
  auto visit = [&](int i, int j, int k) {
    const size_t cell = (size_t(k) * size_t(n_[1]) + size_t(j)) * size_t(n_[0]) + size_t(i);
    for (uint32_t q = start_[cell]; q < start_[cell + 1]; ++q) {
      const Triangle& t = triangles_[items_[q]];
      best2 = std::min(best2, distance2(p, closest_on_triangle(p, t.a, t.b, t.c)));
    }
  };
  for (int s = 0;; ++s) {
    const int k0 = c[2] - s, k1 = c[2] + s, j0 = c[1] - s, j1 = c[1] + s, i0 = c[0] - s, i1 = c[0] + s;
    for (int k = std::max(k0, 0); k <= std::min(k1, n_[2] - 1); ++k)
      for (int j = std::max(j0, 0); j <= std::min(j1, n_[1] - 1); ++j) {
        if (k == k0 || k == k1 || j == j0 || j == j1) {
          for (int i = std::max(i0, 0); i <= std::min(i1, n_[0] - 1); ++i) visit(i, j, k);
        } else {
          if (i0 >= 0) visit(i0, j, k);
          if (i1 < n_[0] && i1 != i0) visit(i1, j, k);
        }
      }
    // Nearest space not yet searched: a face of the searched block that is not the grid's edge.
    double bound = std::numeric_limits<double>::infinity();
    bool open = false;
    const int lo_face[3] = {i0, j0, k0}, hi_face[3] = {i1, j1, k1};
    for (int a = 0; a < 3; ++a) {
      if (lo_face[a] > 0) {
        open = true;
        bound = std::min(bound, p[a] - (lo_[a] + lo_face[a] * cell_));
      }
      if (hi_face[a] < n_[a] - 1) {
        open = true;
        bound = std::min(bound, lo_[a] + (hi_face[a] + 1) * cell_ - p[a]);
      }
    }
    if (!open || (bound > 0 && bound * bound >= best2)) break;
  }
  return std::sqrt(best2);
}

Residual point_residual(const std::vector<Point3>& points, const std::vector<Triangle>& surface,
                        double limit_fraction, int threads) {
  Residual r;
  r.points = points.size();
  if (points.empty()) return r;
  const double diagonal = bounds_of(points).diagonal();
  const double limit = limit_fraction * diagonal;
  const MeshDistance mesh(surface);
  std::vector<double> sums(64, 0), maxima(64, 0);
  std::vector<size_t> beyond(64, 0);
  detail::parallel_for(points.size(), 1024, threads, [&](size_t begin, size_t end, int worker) {
    for (size_t i = begin; i < end; ++i) {
      const double d = mesh.distance(points[i], limit);
      sums[size_t(worker)] += d;
      maxima[size_t(worker)] = std::max(maxima[size_t(worker)], d);
      if (d >= limit) ++beyond[size_t(worker)];
    }
  });
  double sum = 0;
  for (int w = 0; w < 64; ++w) {
    sum += sums[size_t(w)];
    r.max = std::max(r.max, maxima[size_t(w)]);
    r.beyond_limit += beyond[size_t(w)];
  }
  r.mean = sum / double(points.size()) / diagonal;
  r.max /= diagonal;
  return r;
}

CrossingReport crossing_report(const VoxelGrid& g, const std::vector<Point3>& points, double fraction) {
  CrossingReport report;
  if (points.empty() || g.nx() < 2 || g.ny() < 2 || g.nz() < 2) return report;
  Octree tree;
  tree.build(points);
  const double diagonal = bounds_of(points).diagonal();
  struct Part {
    double farthest = 0;
    size_t cells = 0;
    std::vector<Point3> far_cells;
  };
  std::vector<Part> parts(64);
  detail::parallel_for(g.nz() - 1, 1, 0, [&](size_t begin, size_t end, int worker) {
    Part& part = parts[size_t(worker)];
    for (uint32_t k = uint32_t(begin); k < uint32_t(end); ++k)
      for (uint32_t j = 0; j + 1 < g.ny(); ++j)
        for (uint32_t i = 0; i + 1 < g.nx(); ++i) {
          int negative = 0;
          for (int c = 0; c < 8; ++c) negative += g.node_value(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)).raw < 0;
          if (negative == 0 || negative == 8) continue;
          const Point3 centre = (sample_position(g, i, j, k) + sample_position(g, i + 1, j + 1, k + 1)) * 0.5;
          double d2 = 0;
          tree.nearest_one(centre, &d2);
          const double d = std::sqrt(d2) / diagonal;
          ++part.cells;
          part.farthest = std::max(part.farthest, d);
          if (d > fraction) part.far_cells.push_back(centre);
        }
  });
  for (Part& p : parts) {
    report.cells += p.cells;
    report.farthest = std::max(report.farthest, p.farthest);
    report.far_cells.insert(report.far_cells.end(), p.far_cells.begin(), p.far_cells.end());
  }
  return report;
}

}  // namespace furrow::scan
