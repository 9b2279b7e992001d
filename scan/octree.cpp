// Octree over points: build, radius and k-nearest queries.
#include <algorithm>
#include <limits>
#include <numeric>

#include "scan/scan.hpp"

namespace furrow::scan {

namespace {
// Deep enough for any real scan; it also stops the split of identical points, and keeps the
// traversal stack (8 entries per level) bounded.
constexpr int max_depth = 20;
}  // namespace

Bounds bounds_of(const std::vector<Point3>& points) {
  Bounds b;
  if (points.empty()) return b;
  b.lo = b.hi = points[0];
  for (const Point3& p : points)
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = std::min(b.lo[a], p[a]);
      b.hi[a] = std::max(b.hi[a], p[a]);
    }
  return b;
}

void Octree::build(const std::vector<Point3>& points, int leaf_size) {
  nodes_.clear();
  depth_ = 0;
  sorted_ = points;
  order_.resize(points.size());
  std::iota(order_.begin(), order_.end(), 0u);
  if (points.empty()) return;
  const Bounds b = bounds_of(points);
  const Point3 e = b.extent();
  const double size = std::max({e.x, e.y, e.z, 1e-300}) * (1 + 1e-9);
  std::vector<uint32_t> scratch(points.size());
  nodes_.reserve(points.size() / size_t(std::max(leaf_size, 1)) * 3 + 16);
  nodes_.push_back({});
  build_node(0, 0, uint32_t(points.size()), b.lo, size, 0, std::max(leaf_size, 1), scratch);
  // Points in octree order, so a leaf's points are contiguous.
  std::vector<Point3> reordered(points.size());
  for (size_t i = 0; i < order_.size(); ++i) reordered[i] = points[order_[i]];
  sorted_ = std::move(reordered);
}

void Octree::build_node(size_t node, uint32_t begin, uint32_t end, Point3 cube_lo, double cube_size, int depth,
                        int leaf_size, std::vector<uint32_t>& scratch) {
  depth_ = std::max(depth_, depth);
  {
    Node& n = nodes_[node];
    n.begin = begin;
    n.end = end;
    n.lo = n.hi = sorted_[order_[begin]];
    for (uint32_t i = begin; i < end; ++i) {
      const Point3& p = sorted_[order_[i]];
      for (int a = 0; a < 3; ++a) {
        n.lo[a] = std::min(n.lo[a], p[a]);
        n.hi[a] = std::max(n.hi[a], p[a]);
      }
    }
    const Point3 e = n.hi - n.lo;
    if (end - begin <= uint32_t(leaf_size) || depth >= max_depth || std::max({e.x, e.y, e.z}) <= 0) return;
  }
  // Counting sort of this node's points into the eight octants of its cube.
  const double half = cube_size / 2;
  const Point3 mid = cube_lo + Point3{half, half, half};
  uint32_t count[8] = {};
  auto octant = [&](uint32_t i) {
    const Point3& p = sorted_[order_[i]];
    return (p.x >= mid.x ? 1 : 0) | (p.y >= mid.y ? 2 : 0) | (p.z >= mid.z ? 4 : 0);
  };
  for (uint32_t i = begin; i < end; ++i) ++count[octant(i)];
  uint32_t start[8];
  uint32_t run = begin;
  for (int c = 0; c < 8; ++c) {
    start[c] = run;
    run += count[c];
  }
  uint32_t fill[8];
  std::copy(start, start + 8, fill);
  for (uint32_t i = begin; i < end; ++i) scratch[fill[octant(i)]++] = order_[i];
  std::copy(scratch.begin() + begin, scratch.begin() + end, order_.begin() + begin);

  int children = 0;
  for (int c = 0; c < 8; ++c) children += count[c] > 0 ? 1 : 0;
  const size_t first = nodes_.size();
  nodes_.resize(first + size_t(children));
  nodes_[node].first_child = int32_t(first);
  nodes_[node].child_count = uint8_t(children);
  size_t slot = first;
  for (int c = 0; c < 8; ++c) {
    if (count[c] == 0) continue;
    const Point3 lo{c & 1 ? mid.x : cube_lo.x, c & 2 ? mid.y : cube_lo.y, c & 4 ? mid.z : cube_lo.z};
    build_node(slot++, start[c], start[c] + count[c], lo, half, depth + 1, leaf_size, scratch);
  }
}

void Octree::radius_search(const Point3& q, double radius, std::vector<uint32_t>& out) const {
  out.clear();
  for_each_in_radius(q, radius, [&](uint32_t i, double) { out.push_back(i); });
}

void Octree::nearest(const Point3& q, size_t k, std::vector<uint32_t>& index, std::vector<double>& dist2) const {
  index.clear();
  dist2.clear();
  if (nodes_.empty() || k == 0) return;
  k = std::min(k, sorted_.size());
  // Max-heap of the best k so far, on (distance, sorted position).
  std::vector<std::pair<double, uint32_t>> heap;
  heap.reserve(k + 1);
  double worst = std::numeric_limits<double>::infinity();
  int32_t stack[8 * (max_depth + 2)];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[size_t(stack[--top])];
    if (box_distance2(n, q) > worst) continue;
    if (n.first_child < 0) {
      for (uint32_t i = n.begin; i < n.end; ++i) {
        const double d2 = distance2(sorted_[i], q);
        if (heap.size() < k) {
          heap.emplace_back(d2, i);
          std::push_heap(heap.begin(), heap.end());
          if (heap.size() == k) worst = heap.front().first;
        } else if (d2 < heap.front().first) {
          std::pop_heap(heap.begin(), heap.end());
          heap.back() = {d2, i};
          std::push_heap(heap.begin(), heap.end());
          worst = heap.front().first;
        }
      }
      continue;
    }
    // Nearer children are visited first, so they are pushed last.
    std::pair<double, int32_t> kids[8];
    const int m = n.child_count;
    for (int c = 0; c < m; ++c) kids[c] = {box_distance2(nodes_[size_t(n.first_child + c)], q), n.first_child + c};
    for (int a = 1; a < m; ++a)  // insertion sort, farthest first (at most eight)
      for (int b = a; b > 0 && kids[b - 1].first < kids[b].first; --b) std::swap(kids[b - 1], kids[b]);
    for (int c = 0; c < m; ++c)
      if (kids[c].first <= worst) stack[top++] = kids[c].second;
  }
  std::sort_heap(heap.begin(), heap.end());
  index.reserve(heap.size());
  dist2.reserve(heap.size());
  for (const auto& [d2, i] : heap) {
    index.push_back(order_[i]);
    dist2.push_back(d2);
  }
}

size_t Octree::nearest_one(const Point3& q, double* dist2) const {
  std::vector<uint32_t> index;
  std::vector<double> d2;
  nearest(q, 1, index, d2);
  if (index.empty()) {
    if (dist2) *dist2 = std::numeric_limits<double>::infinity();
    return SIZE_MAX;
  }
  if (dist2) *dist2 = d2[0];
  return index[0];
}

}  // namespace furrow::scan
