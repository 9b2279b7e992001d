// Normal estimation (PCA of the k nearest neighbours) and consistent orientation.
#include <algorithm>
#include <cmath>
#include <queue>

#include <Eigen/Dense>

#include "scan/parallel.hpp"
#include "scan/scan.hpp"

namespace furrow::scan {

void estimate_normals(const std::vector<Point3>& points, const Octree& tree, int k, std::vector<Point3>& normals,
                      int threads) {
  normals.assign(points.size(), Point3{0, 0, 1});
  detail::parallel_for(points.size(), 256, threads, [&](size_t begin, size_t end, int) {
    std::vector<uint32_t> idx;
    std::vector<double> d2;
    for (size_t i = begin; i < end; ++i) {
      tree.nearest(points[i], size_t(k), idx, d2);
      Point3 c;
      for (uint32_t j : idx) c = c + points[j];
      c = c * (1.0 / double(idx.size()));
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (uint32_t j : idx) {
        const Point3 d = points[j] - c;
        const Eigen::Vector3d v(d.x, d.y, d.z);
        cov += v * v.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(cov);
      Eigen::Vector3d n = eig.eigenvectors().col(0);
      if (!n.allFinite() || n.norm() < 1e-12) {
        // computeDirect can lose accuracy on nearly degenerate neighbourhoods.
        eig.compute(cov);
        n = eig.eigenvectors().col(0);
      }
      n.normalize();
      normals[i] = {n.x(), n.y(), n.z()};
    }
  });
}

void orient_normals(const std::vector<Point3>& points, const Octree& tree, int k, std::vector<Point3>& normals,
                    int threads) {
  const size_t n = points.size();
  if (n == 0) return;
  // Symmetric k-neighbour graph (queries in parallel, then each edge both ways).
  std::vector<std::vector<uint32_t>> adjacent(n);
  {
    const size_t kk = std::min(size_t(k), n - 1);
    std::vector<uint32_t> nearest(n * kk);
    detail::parallel_for(n, 512, threads, [&](size_t begin, size_t end, int) {
      std::vector<uint32_t> idx;
      std::vector<double> d2;
      for (size_t i = begin; i < end; ++i) {
        tree.nearest(points[i], kk + 1, idx, d2);
        size_t w = 0;
        for (uint32_t j : idx)
          if (j != i && w < kk) nearest[i * kk + w++] = j;
        for (; w < kk; ++w) nearest[i * kk + w] = uint32_t(i);
      }
    });
    for (size_t i = 0; i < n; ++i)
      for (size_t w = 0; w < kk; ++w) {
        const uint32_t j = nearest[i * kk + w];
        if (j == i) continue;
        adjacent[i].push_back(j);
        adjacent[j].push_back(uint32_t(i));
      }
    for (auto& a : adjacent) {
      std::sort(a.begin(), a.end());
      a.erase(std::unique(a.begin(), a.end()), a.end());
    }
  }
  Point3 centre;
  for (const Point3& p : points) centre = centre + p;
  centre = centre * (1.0 / double(n));

  std::vector<uint8_t> done(n, 0);
  std::vector<uint8_t> seen(n, 0);
  std::vector<uint32_t> component;
  using Edge = std::pair<double, std::pair<uint32_t, uint32_t>>;  // weight, (from, to)
  std::priority_queue<Edge, std::vector<Edge>, std::greater<Edge>> heap;
  for (size_t start = 0; start < n; ++start) {
    if (seen[start]) continue;
    // Collect the connected piece and pick its point farthest from the centre: there the
    // outward direction is unambiguous.
    component.clear();
    component.push_back(uint32_t(start));
    seen[start] = 1;
    for (size_t q = 0; q < component.size(); ++q)
      for (uint32_t j : adjacent[component[q]])
        if (!seen[j]) {
          seen[j] = 1;
          component.push_back(j);
        }
    uint32_t seed = component[0];
    double best = -1;
    for (uint32_t i : component) {
      const double d = distance2(points[i], centre);
      if (d > best) {
        best = d;
        seed = i;
      }
    }
    if (dot(normals[seed], points[seed] - centre) < 0) normals[seed] = -normals[seed];
    // Prim's minimum spanning tree over 1 - |n_i . n_j| (Hoppe): orientation travels first
    // across flat regions where it is reliable, last across sharp creases. An edge that leaves
    // the tangent plane (a neighbour on the far side of a thin sheet, like an ear, whose normal
    // is just as parallel) costs extra, so the tree goes around the rim instead of through.
    done[seed] = 1;
    auto push_edges = [&](uint32_t i) {
      for (uint32_t j : adjacent[i]) {
        if (done[j]) continue;
        const Point3 d = points[j] - points[i];
        const double len = norm(d);
        const double off_plane =
            len > 0 ? std::max(std::fabs(dot(d, normals[i])), std::fabs(dot(d, normals[j]))) / len : 0;
        heap.push({1 - std::fabs(dot(normals[i], normals[j])) + off_plane, {i, j}});
      }
    };
    push_edges(seed);
    while (!heap.empty()) {
      const auto [w, e] = heap.top();
      heap.pop();
      const auto [from, to] = e;
      if (done[to]) continue;
      if (dot(normals[from], normals[to]) < 0) normals[to] = -normals[to];
      done[to] = 1;
      push_edges(to);
    }
  }
  // A few points (where the tree had to cross a poorly sampled rim) can still disagree with
  // all their neighbours along the surface: they follow the majority of those neighbours.
  std::vector<uint8_t> flip(n, 0);
  for (int round = 0; round < 4; ++round) {
    size_t flips = 0;
    for (size_t i = 0; i < n; ++i) {
      double vote = 0;
      for (uint32_t j : adjacent[i]) {
        const Point3 d = points[j] - points[i];
        const double len = norm(d);
        if (len <= 0 || std::fabs(dot(d, normals[i])) > 0.3 * len || std::fabs(dot(d, normals[j])) > 0.3 * len) continue;
        vote += dot(normals[i], normals[j]);
      }
      flip[i] = vote < 0;
      flips += flip[i];
    }
    if (flips == 0) break;
    for (size_t i = 0; i < n; ++i)
      if (flip[i]) normals[i] = -normals[i];
  }
}

bool make_normals_outward(const std::vector<Point3>& points, std::vector<Point3>& normals) {
  if (points.empty() || normals.size() != points.size()) return false;
  // At the extreme point along each axis direction the surface must face that direction.
  int vote = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = -1; side <= 1; side += 2) {
      size_t best = 0;
      for (size_t i = 1; i < points.size(); ++i)
        if (side * points[i][axis] > side * points[best][axis]) best = i;
      const double facing = side * normals[best][axis];
      vote += facing > 0 ? 1 : (facing < 0 ? -1 : 0);
    }
  if (vote >= 0) return false;
  for (Point3& n : normals) n = -n;
  return true;
}

}  // namespace furrow::scan
