// The multi-level compactly supported RBF fit.
//
// Level 0 has a support of a quarter to half the object's diagonal and a few dozen centres (one
// point per cell of a grid half the support wide); each further level halves the support and the
// cells and fits what the levels before it left over. Each level interpolates (with a little
// regularisation)
//   f = 0 at its points and f = +-e at p +- e n,
// so near the surface the sum behaves like a signed distance; each point's own finest level
// (the last one whose support spans a few of its spacings) only has f = 0 there (the slope is
// already there). Below the median spacing's level, finer levels follow while enough points are
// that dense, and a part thinner than a level resolves is left to the finer ones. Coarse levels
// give the field its sign away from the data and close the holes of open scans; fine levels put
// the surface through the points without one large support (which would make the matrix dense).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "scan/parallel.hpp"
#include "scan/scan.hpp"

namespace furrow::scan {

namespace {

// Tuning, explained in docs/SCAN.md.
constexpr double finest_support_spacings = 3.0;    // finest support radius in point spacings
constexpr double finest_support_cells = 1.5;       // ... and at least this many grid cells
constexpr double coarsest_support_diagonals = 0.25;  // the coarsest support is at least this
constexpr double support_per_cell = 2.0;           // support radius over the level's cell size
constexpr double offset_per_support = 0.2;         // off-surface distance over the support radius
constexpr double offset_clearance = 0.8;           // an off-surface point must be this far (x e) from every point
constexpr double regularization = 1e-2;            // added to the diagonal, relative to phi(0) = 1
constexpr size_t direct_solve_limit = 2000;        // unknowns; larger systems use conjugate gradients
constexpr double solver_tolerance = 1e-6;          // relative residual of the iterative solver
constexpr size_t direct_fallback_limit = 50000;    // unknowns a stalled iterative solve may factor
constexpr size_t max_nonzeros = 40000000;           // about 1 GB of matrix while it is assembled
constexpr double least_support_spacings = 1.5;     // a point takes part in levels whose support is at least this many of its spacings
constexpr size_t dense_part_share = 200;           // a finer level is added while 1 in this many points is that dense

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

struct Constraint {
  Point3 p;
  double value;
};

double median_spacing(std::vector<double> spacing) {
  const size_t middle = spacing.size() / 2;
  std::nth_element(spacing.begin(), spacing.begin() + long(middle), spacing.end());
  return spacing[middle];
}

// Surface constraints and off-surface pairs; an off-surface point that would lie nearer to some
// other part of the scan than to its own point is pulled in (halved) up to three times, then
// dropped, so thin parts and concave folds get no constraint on the wrong side. A point whose
// pair had to be pulled in k times lies on a part thinner (or a fold narrower) than this level
// resolves: if a finer level with off-surface pairs follows within k levels (`finer`), that one
// fits it and this level leaves the point out, so the coarse field does not smear the part into
// a blob around it that no finer level reaches far enough to carve away.
void make_constraints(const std::vector<Point3>& pts, const std::vector<Point3>& nrm, const std::vector<uint8_t>& finer,
                      double offset, const Octree& all_points, int threads, std::vector<Constraint>& out) {
  std::vector<Constraint> off(pts.size() * 2);
  std::vector<uint8_t> valid(pts.size() * 2, 0), left_out(pts.size(), 0);
  detail::parallel_for(pts.size(), 512, threads, [&](size_t begin, size_t end, int) {
    std::vector<uint32_t> idx;
    std::vector<double> d2;
    for (size_t i = begin; i < end; ++i) {
      int halvings = 0;
      for (int side = 0; side < 2; ++side) {
        const double sign = side == 0 ? 1 : -1;
        double e = offset;
        int attempt = 0;
        for (; attempt < 4; ++attempt, e *= 0.5) {
          const Point3 q = pts[i] + nrm[i] * (sign * e);
          all_points.nearest(q, 1, idx, d2);
          if (d2.empty() || d2[0] >= offset_clearance * offset_clearance * e * e) {
            off[2 * i + size_t(side)] = {q, sign * e};
            valid[2 * i + size_t(side)] = 1;
            break;
          }
        }
        halvings = std::max(halvings, attempt);
      }
      left_out[i] = halvings > 0 && halvings <= finer[i];
    }
  });
  out.clear();
  out.reserve(pts.size() * 3);
  for (size_t i = 0; i < pts.size(); ++i) {
    if (left_out[i]) continue;
    out.push_back({pts[i], 0});
    for (int side = 0; side < 2; ++side)
      if (valid[2 * i + size_t(side)]) out.push_back(off[2 * i + size_t(side)]);
  }
}

}  // namespace

void thin_points(const std::vector<Point3>& points, const std::vector<Point3>& normals, double cell,
                 std::vector<Point3>& rep_points, std::vector<Point3>& rep_normals, std::vector<size_t>* rep_index) {
  struct Acc {
    Point3 sum, normal_sum;
    size_t count = 0;
    size_t best = SIZE_MAX;
    double best_d2 = 0;
  };
  const Bounds b = bounds_of(points);
  auto key = [&](const Point3& p) {
    const uint64_t i = uint64_t(std::floor((p.x - b.lo.x) / cell));
    const uint64_t j = uint64_t(std::floor((p.y - b.lo.y) / cell));
    const uint64_t k = uint64_t(std::floor((p.z - b.lo.z) / cell));
    return (i << 42) | (j << 21) | k;
  };
  std::unordered_map<uint64_t, Acc> cells;
  cells.reserve(points.size() / 4 + 16);
  for (size_t i = 0; i < points.size(); ++i) {
    Acc& a = cells[key(points[i])];
    a.sum = a.sum + points[i];
    if (!normals.empty()) a.normal_sum = a.normal_sum + normals[i];
    ++a.count;
  }
  for (size_t i = 0; i < points.size(); ++i) {
    Acc& a = cells[key(points[i])];
    const double d2 = distance2(points[i], a.sum * (1.0 / double(a.count)));
    if (a.best == SIZE_MAX || d2 < a.best_d2) {
      a.best = i;
      a.best_d2 = d2;
    }
  }
  rep_points.clear();
  rep_normals.clear();
  if (rep_index) rep_index->clear();
  // Deterministic output order regardless of hashing: by representative index.
  std::vector<std::pair<size_t, Point3>> picked;
  picked.reserve(cells.size());
  for (const auto& [k, a] : cells) {
    const double len = norm(a.normal_sum);
    Point3 n = normals.empty() ? Point3{} : (len > 0.5 * double(a.count) ? a.normal_sum * (1 / len) : normals[a.best]);
    picked.emplace_back(a.best, n);
  }
  std::sort(picked.begin(), picked.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  for (const auto& [i, n] : picked) {
    rep_points.push_back(points[i]);
    if (!normals.empty()) rep_normals.push_back(n);
    if (rep_index) rep_index->push_back(i);
  }
}

std::vector<double> local_spacing(const std::vector<Point3>& points, const Octree& tree, int threads) {
  std::vector<double> spacing(points.size(), 0);
  detail::parallel_for(points.size(), 512, threads, [&](size_t begin, size_t end, int) {
    std::vector<uint32_t> idx;
    std::vector<double> d2;
    for (size_t i = begin; i < end; ++i) {
      tree.nearest(points[i], 7, idx, d2);
      double sum = 0;
      for (size_t j = 1; j < d2.size(); ++j) sum += std::sqrt(d2[j]);
      spacing[i] = d2.size() > 1 ? sum / double(d2.size() - 1) : 0;
    }
  });
  return spacing;
}

double RbfField::value(const Point3& p) const {
  double v = base_;
  for (const Level& level : levels_) {
    const double inv = 1 / level.support;
    level.tree.for_each_in_radius(p, level.support, [&](uint32_t i, double d2) {
      v += level.weights[i] * wendland(std::sqrt(d2) * inv);
    });
  }
  return v;
}

Point3 RbfField::gradient(const Point3& p) const {
  Point3 g;
  for (const Level& level : levels_) {
    const double inv = 1 / level.support;
    level.tree.for_each_in_radius(p, level.support, [&](uint32_t i, double d2) {
      const double d = std::sqrt(d2);
      if (d <= 0) return;
      const double s = level.weights[i] * wendland_derivative(d * inv) * inv / d;
      g = g + (p - level.centers[i]) * s;
    });
  }
  return g;
}

namespace {

// A support far larger than the spacing would make the matrix nearly dense: its size estimated
// from a sample of rows, refused before it is allocated.
bool check_matrix_size(const RbfField::Level& level, size_t point_count, double diagonal, bool support_given,
                       size_t level_index, std::string& problem) {
  const size_t n = level.centers.size();
  const size_t sample = std::min<size_t>(n, 512);
  double neighbours = 0;
  for (size_t s = 0; s < sample; ++s)
    level.tree.for_each_in_radius(level.centers[s * n / sample], level.support,
                                  [&](uint32_t, double) { neighbours += 1; });
  if (neighbours / double(sample) * double(n) <= double(max_nonzeros)) return true;
  char text[200];
  std::snprintf(text, sizeof text,
                "%s %.3g of the diagonal is too large for %zu points (about %.0f neighbours each at level %zu); "
                "use a smaller %s",
                support_given ? "support" : "the automatic support", level.support / diagonal, point_count,
                neighbours / double(sample), level_index + 1, support_given ? "--support" : "--res");
  problem = text;
  return false;
}

SparseMatrix assemble(const RbfField::Level& level, int threads) {
  // Row by row in parallel; the matrix is symmetric so rows serve as columns.
  const size_t n = level.centers.size();
  std::vector<std::vector<std::pair<int, double>>> rows(n);
  const double inv = 1 / level.support;
  detail::parallel_for(n, 256, threads, [&](size_t begin, size_t end, int) {
    for (size_t i = begin; i < end; ++i) {
      auto& row = rows[i];
      level.tree.for_each_in_radius(level.centers[i], level.support, [&](uint32_t j, double d2) {
        row.emplace_back(int(j), wendland(std::sqrt(d2) * inv) + (j == i ? regularization : 0));
      });
      std::sort(row.begin(), row.end());
    }
  });
  size_t nonzeros = 0;
  for (const auto& r : rows) nonzeros += r.size();
  SparseMatrix a(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  a.resizeNonZeros(long(nonzeros));
  int* outer = a.outerIndexPtr();
  int* inner = a.innerIndexPtr();
  double* values = a.valuePtr();
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) {
    outer[i] = int(k);
    for (const auto& [j, v] : rows[i]) {
      inner[k] = j;
      values[k] = v;
      ++k;
    }
    std::vector<std::pair<int, double>>().swap(rows[i]);
  }
  outer[n] = int(k);
  return a;
}

// Solves one level for what the levels before it (`field`) left over at its constraints.
bool solve_level(std::vector<Constraint> constraints, double support, size_t level_index, size_t point_count,
                 double diagonal, bool support_given, int threads, const RbfField& field, RbfField::Level& level,
                 LevelReport& lr, std::string& problem) {
  const size_t n = constraints.size();
  const std::string level_name = std::to_string(level_index + 1);
  // Unknowns in octree order: neighbours get nearby indices, so the matrix is banded.
  std::vector<Point3> centre(n);
  for (size_t i = 0; i < n; ++i) centre[i] = constraints[i].p;
  {
    Octree order_tree;
    order_tree.build(centre);
    std::vector<Constraint> sorted(n);
    for (size_t i = 0; i < n; ++i) sorted[i] = constraints[order_tree.order()[i]];
    constraints = std::move(sorted);
    for (size_t i = 0; i < n; ++i) centre[i] = constraints[i].p;
  }
  level.support = support;
  level.centers = std::move(centre);
  level.tree.build(level.centers);
  if (!check_matrix_size(level, point_count, diagonal, support_given, level_index, problem)) return false;

  Eigen::VectorXd rhs(static_cast<Eigen::Index>(n));
  detail::parallel_for(n, 256, threads, [&](size_t begin, size_t end, int) {
    for (size_t i = begin; i < end; ++i) rhs[long(i)] = constraints[i].value - field.value(constraints[i].p);
  });
  const SparseMatrix a = assemble(level, threads);

  lr = LevelReport{};
  lr.centers = n;
  lr.nonzeros = size_t(a.nonZeros());
  lr.support = support;
  lr.offset = offset_per_support * support;
  Eigen::VectorXd w;
  auto solve_direct = [&]() {
    Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>> solver(a);
    if (solver.info() != Eigen::Success) return false;
    w = solver.solve(rhs);
    lr.direct = true;
    lr.iterations = 0;
    return true;
  };
  if (n <= direct_solve_limit) {
    if (!solve_direct()) {
      problem = "the fit failed at level " + level_name + " (matrix not positive definite)";
      return false;
    }
  } else {
    Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper, Eigen::DiagonalPreconditioner<double>> cg;
    cg.setTolerance(solver_tolerance);
    cg.setMaxIterations(4000);
    cg.compute(a);
    w = cg.solve(rhs);
    lr.iterations = int(cg.iterations());
  }
  const double bnorm = rhs.norm();
  lr.solver_error = bnorm > 0 ? (a * w - rhs).norm() / bnorm : 0;
  // A badly conditioned level (points far closer together than the spacing) can stall the
  // iterative solver; the factorisation costs memory but always gets there.
  if (!lr.direct && !(lr.solver_error < 1e-4) && n <= direct_fallback_limit && solve_direct())
    lr.solver_error = bnorm > 0 ? (a * w - rhs).norm() / bnorm : 0;
  if (!w.allFinite() || !(lr.solver_error < 1e-3)) {
    problem = "the fit failed at level " + level_name + " (solver did not converge)";
    return false;
  }
  level.weights.assign(w.data(), w.data() + n);
  return true;
}

// The levels' supports, coarse to fine, and each point's own finest level: the finest whose
// support still reaches a few of its neighbours. Levels below the median spacing's are added
// while enough points are that dense, so a finely sampled part of a sparse scan is fitted at
// its own scale, and a sparse region is left alone by the levels finer than its spacing.
struct LevelPlan {
  std::vector<double> supports;
  std::vector<uint8_t> own_finest;  // per point
  bool denser_than_grid = false;
};

LevelPlan plan_levels(const std::vector<double>& point_spacing, double spacing, double diagonal,
                      const BuildOptions& options) {
  LevelPlan plan;
  // Detail finer than the grid's cells cannot be stored, so a scan denser than the grid (a
  // million points into 256^3) is fitted at the grid's scale: its finest level takes one point
  // per cell, and the cost follows the grid rather than the number of points.
  const double grid_cell = 2 * (model_half_extent + model_margin) / double(std::max(options.resolution, 2u) - 1);
  const double floor = std::max(finest_support_cells * grid_cell, 1e-6 * diagonal);
  const bool given = options.support > 0;
  const double finest = given ? options.support * diagonal : std::max(finest_support_spacings * spacing, floor);
  plan.denser_than_grid = !given && finest > finest_support_spacings * spacing;
  int level_count = options.levels;
  if (level_count <= 0) {
    const double ratio = coarsest_support_diagonals * diagonal / finest;
    level_count = ratio > 1 ? 1 + int(std::ceil(std::log2(ratio))) : 1;
  }
  level_count = std::clamp(level_count, 1, max_levels);
  for (int l = 0; l < level_count; ++l) plan.supports.push_back(finest * std::ldexp(1.0, level_count - 1 - l));
  const size_t n = point_spacing.size();
  if (!given) {
    const size_t enough = std::max(min_points, n / dense_part_share);
    for (double r = finest / 2; r >= floor && int(plan.supports.size()) < max_levels; r /= 2) {
      const size_t dense = size_t(std::count_if(point_spacing.begin(), point_spacing.end(),
                                                [&](double s) { return finest_support_spacings * s <= r; }));
      if (dense < enough) break;
      plan.supports.push_back(r);
    }
  }
  plan.own_finest.assign(n, uint8_t(plan.supports.size() - 1));
  if (!given)
    for (size_t i = 0; i < n; ++i) {
      size_t l = plan.supports.size() - 1;
      while (l > 0 && plan.supports[l] < least_support_spacings * point_spacing[i]) --l;
      plan.own_finest[i] = uint8_t(l);
    }
  return plan;
}

// The constraints of level l. Points whose own finest level this is only pull the surface
// through themselves (f = 0): the coarser levels already give the field its slope. The others
// (thinned to one per cell of half the support where that thins anything) give f = 0 and the
// off-surface pairs, except where the part is thinner than this level can resolve and a finer
// level will fit it (make_constraints).
void level_constraints(const std::vector<Point3>& points, const std::vector<Point3>& normals, const LevelPlan& plan,
                       size_t l, double spacing, const Octree& all, int threads, std::vector<Constraint>& out) {
  const double support = plan.supports[l];
  const double cell = support / support_per_cell;
  std::vector<Point3> pts, nrm, through;
  std::vector<uint8_t> finer;  // off-surface levels finer than this one, per point
  for (size_t i = 0; i < points.size(); ++i) {
    const size_t own = plan.own_finest[i];
    if (own < l) continue;
    if (own == l && l > 0) {
      through.push_back(points[i]);
      continue;
    }
    pts.push_back(points[i]);
    nrm.push_back(normals[i]);
    finer.push_back(uint8_t(own > l ? own - l - 1 : 0));
  }
  if (cell > 0.7 * spacing && !pts.empty()) {
    std::vector<Point3> rep_points, rep_normals;
    std::vector<size_t> rep_index;
    thin_points(pts, nrm, cell, rep_points, rep_normals, &rep_index);
    std::vector<uint8_t> rep_finer(rep_index.size());
    for (size_t k = 0; k < rep_index.size(); ++k) rep_finer[k] = finer[rep_index[k]];
    pts = std::move(rep_points);
    nrm = std::move(rep_normals);
    finer = std::move(rep_finer);
  }
  make_constraints(pts, nrm, finer, offset_per_support * support, all, threads, out);
  if (plan.denser_than_grid && !through.empty()) {
    std::vector<Point3> rep_points, rep_normals;
    thin_points(through, {}, cell, rep_points, rep_normals);
    through = std::move(rep_points);
  }
  for (const Point3& p : through) out.push_back({p, 0});
}

}  // namespace

bool fit_field(const std::vector<Point3>& points, const std::vector<Point3>& normals, const BuildOptions& options,
               RbfField& out, std::vector<LevelReport>* report, const Progress& progress, std::string& problem) {
  out = RbfField{};
  if (report) report->clear();
  if (points.size() < min_points || normals.size() != points.size()) {
    problem = "too few points to fit";
    return false;
  }
  const int threads = options.threads;
  Octree all;
  all.build(points);
  const double diagonal = bounds_of(points).diagonal();
  const std::vector<double> point_spacing = local_spacing(points, all, threads);
  const double spacing = median_spacing(point_spacing);
  const LevelPlan plan = plan_levels(point_spacing, spacing, diagonal, options);

  // Outside every support the field is this small positive value: "outside".
  out.base_ = offset_per_support * plan.supports.front();
  // Progress by level, each weighted by its share of the centres (4 times the level before).
  const double total = (std::ldexp(1.0, 2 * int(plan.supports.size())) - 1) / 3;
  std::vector<Constraint> constraints;
  for (size_t l = 0; l < plan.supports.size(); ++l) {
    if (progress) progress((std::ldexp(1.0, 2 * int(l)) - 1) / 3 / total, "fitting");
    level_constraints(points, normals, plan, l, spacing, all, threads, constraints);
    if (constraints.empty()) continue;  // every point here is left to finer levels
    RbfField::Level level;
    LevelReport lr;
    if (!solve_level(std::move(constraints), plan.supports[l], l, points.size(), diagonal, options.support > 0,
                     threads, out, level, lr, problem))
      return false;
    out.levels_.push_back(std::move(level));
    if (report) report->push_back(lr);
  }
  if (progress) progress(1, "fitting");
  return true;
}

}  // namespace furrow::scan
