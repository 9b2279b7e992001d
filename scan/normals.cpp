// Normal estimation (PCA of the k nearest neighbours) and consistent orientation.
#include <algorithm>
#include <cmath>
#include <queue>

#include <Eigen/Dense>

#include "scan/parallel.hpp"
#include "scan/scan.hpp"

namespace furrow::scan {

namespace {

// Each point's tangent plane comes from its 24 nearest neighbours, enough to average out scanner
// noise. Where those are far from a plane (surface variation above curved_variation: a sparse,
// curved or thin patch whose 24 neighbours reach round it), the flattest of these sizes is
// taken instead: neighbourhoods follow the local density and curvature rather than one count.
constexpr size_t plane_neighbours = 24;
constexpr double curved_variation = 0.1;
constexpr int neighbourhood_sizes[] = {12, 16, 24, 32};

// The plane through points idx[0..k) (nearest first): unit normal and surface variation
// lambda_min / (lambda_0 + lambda_1 + lambda_2), 0 for a perfect plane, 1/3 for a blob.
struct Plane {
  Point3 normal{0, 0, 1};
  double variation = 1;
};

Plane fit_plane(const std::vector<Point3>& points, const uint32_t* idx, size_t k) {
  Point3 c;
  for (size_t j = 0; j < k; ++j) c = c + points[idx[j]];
  c = c * (1.0 / double(k));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t j = 0; j < k; ++j) {
    const Point3 d = points[idx[j]] - c;
    const Eigen::Vector3d v(d.x, d.y, d.z);
    cov += v * v.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  Eigen::Vector3d lambda = eig.eigenvalues();
  if (!n.allFinite() || n.norm() < 1e-12) {
    // computeDirect can lose accuracy on nearly degenerate neighbourhoods.
    eig.compute(cov);
    n = eig.eigenvectors().col(0);
    lambda = eig.eigenvalues();
  }
  Plane p;
  n.normalize();
  p.normal = {n.x(), n.y(), n.z()};
  const double total = lambda.sum();
  p.variation = total > 0 ? std::max(lambda(0), 0.0) / total : 1;
  return p;
}

}  // namespace

void estimate_normals(const std::vector<Point3>& points, const Octree& tree, int k, std::vector<Point3>& normals,
                      int threads) {
  normals.assign(points.size(), Point3{0, 0, 1});
  detail::parallel_for(points.size(), 256, threads, [&](size_t begin, size_t end, int) {
    std::vector<uint32_t> idx;
    std::vector<double> d2;
    for (size_t i = begin; i < end; ++i) {
      tree.nearest(points[i], size_t(k), idx, d2);
      Plane best = fit_plane(points, idx.data(), std::min(idx.size(), plane_neighbours));
      if (best.variation > curved_variation)
        for (int size : neighbourhood_sizes) {
          if (size_t(size) > idx.size()) break;
          const Plane p = fit_plane(points, idx.data(), size_t(size));
          if (p.variation < best.variation) best = p;
        }
      normals[i] = best.normal;
    }
  });
}

namespace {

using Graph = std::vector<std::vector<uint32_t>>;

// Symmetric k-neighbour graph (queries in parallel, then each edge both ways).
Graph neighbour_graph(const std::vector<Point3>& points, const Octree& tree, int k, int threads) {
  const size_t n = points.size();
  Graph adjacent(n);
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
  return adjacent;
}

// Prim's minimum spanning tree over 1 - |n_i . n_j| (Hoppe): orientation travels first across
// flat regions where it is reliable, last across sharp creases. An edge that leaves the tangent
// plane (a neighbour on the far side of a thin sheet, like an ear, whose normal is just as
// parallel) costs extra, so the tree goes around the rim instead of through. Grows from every
// point already marked done; each newly reached normal is flipped to agree with its parent.
void propagate(const std::vector<Point3>& points, const Graph& adjacent, std::vector<Point3>& normals,
               std::vector<uint8_t>& done, const std::vector<uint32_t>& seeds) {
  using Edge = std::pair<double, std::pair<uint32_t, uint32_t>>;  // weight, (from, to)
  std::priority_queue<Edge, std::vector<Edge>, std::greater<Edge>> heap;
  auto push_edges = [&](uint32_t i) {
    for (uint32_t j : adjacent[i]) {
      if (done[j]) continue;
      const Point3 d = points[j] - points[i];
      const double len = norm(d);
      const double off_plane = len > 0 ? std::max(std::fabs(dot(d, normals[i])), std::fabs(dot(d, normals[j]))) / len : 0;
      heap.push({1 - std::fabs(dot(normals[i], normals[j])) + off_plane, {i, j}});
    }
  };
  for (uint32_t s : seeds) push_edges(s);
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

// A few points (where the tree had to cross a poorly sampled rim) can still disagree with all
// their neighbours along the surface: they follow the majority of those neighbours.
// Whether i's neighbours along the surface (edges near both tangent planes) mostly disagree.
bool disagrees(const std::vector<Point3>& points, const Graph& adjacent, const std::vector<Point3>& normals, size_t i) {
  double vote = 0;
  for (uint32_t j : adjacent[i]) {
    const Point3 d = points[j] - points[i];
    const double len = norm(d);
    if (len <= 0 || std::fabs(dot(d, normals[i])) > 0.3 * len || std::fabs(dot(d, normals[j])) > 0.3 * len) continue;
    vote += dot(normals[i], normals[j]);
  }
  return vote < 0;
}

// A few points (where the tree had to cross a poorly sampled rim) can still disagree with all
// their neighbours along the surface: they follow the majority of those neighbours. Returns how
// many disagree after four rounds.
size_t follow_neighbours(const std::vector<Point3>& points, const Graph& adjacent, std::vector<Point3>& normals,
                         const std::vector<uint8_t>* known) {
  const size_t n = points.size();
  std::vector<uint8_t> flip(n, 0);
  size_t flips = 0;
  for (int round = 0; round <= 4; ++round) {
    flips = 0;
    for (size_t i = 0; i < n; ++i) {
      flip[i] = !(known && (*known)[i]) && disagrees(points, adjacent, normals, i);
      flips += flip[i];
    }
    if (flips == 0 || round == 4) break;
    for (size_t i = 0; i < n; ++i)
      if (flip[i]) normals[i] = -normals[i];
  }
  return flips;
}

// Directions for the outward vote: a golden-angle spiral over the sphere.
constexpr int outward_directions = 64;

// Turns `piece` (a connected part of the graph) so it faces outward: for each of many directions
// u the piece's outermost points along u lie near its convex hull, where the outward normal
// points along u; the votes dot(n, u) over all directions decide. The outermost point alone can
// sit on a tip (a horn's, a trunk's) whose plane is ill-defined and which is outermost for a
// wide cone of directions, so each direction asks the outermost 1% of the points.
void turn_outward(const std::vector<Point3>& points, const std::vector<uint32_t>& piece, std::vector<Point3>& normals) {
  double vote = 0;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  const size_t count = std::clamp<size_t>(piece.size() / 100, 1, 64);
  std::vector<std::pair<double, uint32_t>> along(piece.size());
  for (int d = 0; d < outward_directions; ++d) {
    const double y = 1 - 2 * (d + 0.5) / outward_directions, r = std::sqrt(1 - y * y);
    const Point3 u{r * std::cos(golden * d), y, r * std::sin(golden * d)};
    for (size_t i = 0; i < piece.size(); ++i) along[i] = {-dot(points[piece[i]], u), piece[i]};
    std::nth_element(along.begin(), along.begin() + long(count - 1), along.end());
    for (size_t i = 0; i < count; ++i) vote += dot(normals[along[i].second], u);
  }
  if (vote < 0)
    for (uint32_t i : piece) normals[i] = -normals[i];
}

}  // namespace

size_t orient_normals(const std::vector<Point3>& points, const Octree& tree, int k, std::vector<Point3>& normals,
                      int threads, const std::vector<uint8_t>* known) {
  const size_t n = points.size();
  if (n == 0) return 0;
  const Graph adjacent = neighbour_graph(points, tree, k, threads);
  std::vector<uint8_t> done(n, 0), seen(n, 0);
  std::vector<uint32_t> piece, seeds;
  for (size_t start = 0; start < n; ++start) {
    if (seen[start]) continue;
    piece.assign(1, uint32_t(start));
    seen[start] = 1;
    for (size_t q = 0; q < piece.size(); ++q)
      for (uint32_t j : adjacent[piece[q]])
        if (!seen[j]) {
          seen[j] = 1;
          piece.push_back(j);
        }
    // Known normals orient their piece; a piece without any grows from one point and is then
    // turned outward as a whole.
    seeds.clear();
    if (known)
      for (uint32_t i : piece)
        if ((*known)[i]) seeds.push_back(i);
    const bool anchored = !seeds.empty();
    if (!anchored) seeds.push_back(piece[0]);
    for (uint32_t i : seeds) done[i] = 1;
    propagate(points, adjacent, normals, done, seeds);
    if (!anchored) turn_outward(points, piece, normals);
  }
  return follow_neighbours(points, adjacent, normals, known);
}

size_t estimate_oriented_normals(const std::vector<Point3>& points, const Octree& tree, std::vector<Point3>& normals,
                                 int threads, const std::vector<uint8_t>* known) {
  std::vector<Point3> given;
  if (known) given = normals;
  estimate_normals(points, tree, normal_neighbours, normals, threads);
  if (known)
    for (size_t i = 0; i < points.size(); ++i)
      if ((*known)[i]) normals[i] = given[i];
  return orient_normals(points, tree, orientation_neighbours, normals, threads, known);
}

NormalAgreement compare_normals(const std::vector<Point3>& reference, const std::vector<Point3>& estimated) {
  NormalAgreement a;
  const double cos30 = std::cos(M_PI / 6);
  for (size_t i = 0; i < reference.size() && i < estimated.size(); ++i) {
    const double c = dot(reference[i], estimated[i]);
    ++a.points;
    a.within_30_degrees += c >= cos30;
    a.flipped += c < 0;
  }
  return a;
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
