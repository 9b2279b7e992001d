// Sampling the fitted field on the voxel grid and turning it into a signed distance.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "scan/parallel.hpp"
#include "scan/scan.hpp"

namespace furrow::scan {

namespace {

constexpr size_t block_cells = 4;  // edge of the blocks the sampling skips or evaluates exactly

fx to_fx(double v) {
  const double raw = std::round(v * fx::one_raw);
  const double limit = double(INT32_MAX);
  return fx::from_raw(int32_t(std::clamp(raw, -limit, limit)));
}

struct Dims {
  size_t nx, ny, nz;
  size_t index(size_t i, size_t j, size_t k) const { return (k * ny + j) * nx + i; }
  size_t size() const { return nx * ny * nz; }
};

// A regular lattice of sample positions: the grid itself, or every S-th sample of it.
struct Lattice {
  Point3 origin;
  double step = 1;
  size_t n[3] = {0, 0, 0};
};

// Runs [begin, end) of x indices to evaluate in one row; a full row is one run.
struct Run {
  uint32_t begin, end;
};

// Adds `level` into planes [k0, k1) of `lat` (acc holds those planes, x fastest), only inside
// the runs of each row (`runs(k, j)`; nullptr: every sample). Each centre touches only the
// samples inside its support, so the cost is samples x neighbours.
template <class RowRuns>
void splat(const RbfField::Level& level, const std::vector<uint32_t>& by_z, const Lattice& lat, size_t k0, size_t k1,
           double* acc, RowRuns&& runs) {
  const double h = lat.step;
  const Point3& o = lat.origin;
  const size_t nx = lat.n[0], ny = lat.n[1], nz = lat.n[2];
  const double r = level.support, r2 = r * r, inv = 1 / r;
  const double z0 = o.z + double(k0) * h, z1 = o.z + double(k1 - 1) * h;
  const auto lo_index = [&](double v, double origin, size_t n) {
    return size_t(std::clamp(std::ceil((v - origin) / h), 0.0, double(n)));
  };
  const auto hi_index = [&](double v, double origin, size_t n) {  // exclusive
    return size_t(std::clamp(std::floor((v - origin) / h) + 1, 0.0, double(n)));
  };
  auto first = std::lower_bound(by_z.begin(), by_z.end(), z0 - r,
                                [&](uint32_t a, double z) { return level.centers[a].z < z; });
  for (auto it = first; it != by_z.end() && level.centers[*it].z <= z1 + r; ++it) {
    const Point3& c = level.centers[*it];
    const double w = level.weights[*it];
    const size_t ka = std::max(k0, lo_index(c.z - r, o.z, nz)), kb = std::min(k1, hi_index(c.z + r, o.z, nz));
    const size_t ja = lo_index(c.y - r, o.y, ny), jb = hi_index(c.y + r, o.y, ny);
    for (size_t k = ka; k < kb; ++k) {
      const double dz = o.z + double(k) * h - c.z;
      const double rz2 = r2 - dz * dz;
      if (rz2 <= 0) continue;
      for (size_t j = ja; j < jb; ++j) {
        const double dy = o.y + double(j) * h - c.y;
        const double ryz2 = rz2 - dy * dy;
        if (ryz2 <= 0) continue;
        const double half = std::sqrt(ryz2);
        const size_t ia = lo_index(c.x - half, o.x, nx), ib = hi_index(c.x + half, o.x, nx);
        if (ia >= ib) continue;
        double* row = acc + ((k - k0) * ny + j) * nx;
        const double base2 = dz * dz + dy * dy;
        auto add = [&](size_t from, size_t to) {
          // Branch-free (the range is the support's chord, so t < 1 but for rounding), which
          // lets the compiler vectorise the row.
          for (size_t i = from; i < to; ++i) {
            const double dx = o.x + double(i) * h - c.x;
            const double t = std::sqrt(base2 + dx * dx) * inv;
            const double s = std::max(0.0, 1 - t);
            const double s2 = s * s;
            row[i] += w * s2 * s2 * (4 * t + 1);
          }
        };
        const std::vector<Run>* row_runs = runs(k, j);
        if (!row_runs) {
          add(ia, ib);
          continue;
        }
        for (const Run& run : *row_runs) {
          const size_t from = std::max<size_t>(ia, run.begin), to = std::min<size_t>(ib, run.end);
          if (from < to) add(from, to);
        }
      }
    }
  }
}

std::vector<std::vector<uint32_t>> centres_by_z(const RbfField& field) {
  const auto& levels = field.levels();
  std::vector<std::vector<uint32_t>> by_z(levels.size());
  for (size_t l = 0; l < levels.size(); ++l) {
    auto& ids = by_z[l];
    ids.resize(levels[l].centers.size());
    for (uint32_t i = 0; i < ids.size(); ++i) ids[i] = i;
    std::sort(ids.begin(), ids.end(),
              [&](uint32_t a, uint32_t b) { return levels[l].centers[a].z < levels[l].centers[b].z; });
  }
  return by_z;
}

// The field on the samples. Most of the grid is far from the surface, where only the sign of f
// matters, and evaluating the coarse levels (whose supports cover most of the grid) at every
// sample would dominate the cost. So the field is first evaluated exactly on every 4th sample;
// a block of 4^3 cells is then evaluated exactly only if the surface could pass through it: it
// is near an input point (within twice the finest support), its corners differ in sign, or a
// corner is closer to zero than twice the steepest slope seen on the coarse lattice allows
// across the block. Other blocks take the coarse values trilinearly, which keeps their sign.
// Every corner of a cell the surface crosses therefore has its exact value.
void sample_field(const RbfField& field, const GridShape& shape, const std::vector<Point3>& points, int threads,
                  bool exact_everywhere, std::vector<float>& f, const Progress& progress) {
  constexpr size_t S = block_cells;
  const Dims d{shape.n[0], shape.n[1], shape.n[2]};
  const Lattice full{shape.origin_model(), shape.cell_model(), {d.nx, d.ny, d.nz}};
  const double h = full.step;
  const auto& levels = field.levels();
  const auto by_z = centres_by_z(field);
  auto every_sample = [](size_t, size_t) { return static_cast<const std::vector<Run>*>(nullptr); };

  // 1. The coarse lattice: sample (I, J, K) of it is grid sample (S I, S J, S K), past the
  //    grid's far faces if need be (the field is defined everywhere).
  Lattice coarse{full.origin, h * double(S), {}};
  for (int a = 0; a < 3; ++a) coarse.n[a] = (full.n[a] - 1 + S - 1) / S + 1;
  const size_t cplane = coarse.n[0] * coarse.n[1];
  std::vector<double> cv(cplane * coarse.n[2], field.base());
  detail::parallel_for(coarse.n[2], 1, threads, [&](size_t k0, size_t k1, int) {
    for (size_t l = 0; l < levels.size(); ++l) splat(levels[l], by_z[l], coarse, k0, k1, cv.data() + k0 * cplane, every_sample);
  });
  auto cidx = [&](size_t i, size_t j, size_t k) { return (k * coarse.n[1] + j) * coarse.n[0] + i; };

  // 2. Which blocks need exact samples.
  const size_t bn[3] = {coarse.n[0] - 1, coarse.n[1] - 1, coarse.n[2] - 1};
  auto bidx = [&](size_t i, size_t j, size_t k) { return (k * bn[1] + j) * bn[0] + i; };
  std::vector<uint8_t> active(bn[0] * bn[1] * bn[2], 0);
  {
    // Within the finest support of the data, where the finest level could make a feature
    // narrower than the lattice; beyond it only levels with supports of at least 2 x that remain.
    const long dilate = 1;
    std::vector<uint8_t> seed(active.size(), 0);
    for (const Point3& p : points) {
      long b[3];
      for (int a = 0; a < 3; ++a) b[a] = std::clamp(long(std::floor((p[a] - full.origin[a]) / coarse.step)), 0L, long(bn[a]) - 1);
      seed[bidx(size_t(b[0]), size_t(b[1]), size_t(b[2]))] = 1;
    }
    // Box dilation, one axis at a time.
    const size_t stride[3] = {1, bn[0], bn[0] * bn[1]};
    std::vector<uint8_t> next(seed.size());
    for (int a = 0; a < 3; ++a) {
      std::fill(next.begin(), next.end(), 0);
      for (size_t v = 0; v < seed.size(); ++v) {
        if (!seed[v]) continue;
        const long pos = long((v / stride[a]) % bn[a]);
        for (long o = -dilate; o <= dilate; ++o)
          if (pos + o >= 0 && pos + o < long(bn[a])) next[size_t(long(v) + o * long(stride[a]))] = 1;
      }
      seed.swap(next);
    }
    // Elsewhere the field is smooth on the lattice's scale: a block can hold no zero if every
    // lattice value around it (its 4^3 neighbourhood) has one sign and its corners are further
    // from zero than three times the largest difference between neighbouring values there.
    for (size_t k = 0; k < bn[2]; ++k)
      for (size_t j = 0; j < bn[1]; ++j)
        for (size_t i = 0; i < bn[0]; ++i) {
          const size_t b = bidx(i, j, k);
          if (seed[b]) {
            active[b] = 1;
            continue;
          }
          bool negative = false, positive = false;
          double nearest = std::numeric_limits<double>::infinity(), step = 0;
          const size_t i0 = i > 0 ? i - 1 : 0, j0 = j > 0 ? j - 1 : 0, k0 = k > 0 ? k - 1 : 0;
          const size_t i1 = std::min(i + 2, coarse.n[0] - 1), j1 = std::min(j + 2, coarse.n[1] - 1),
                       k1 = std::min(k + 2, coarse.n[2] - 1);
          for (size_t c = k0; c <= k1; ++c)
            for (size_t bb = j0; bb <= j1; ++bb)
              for (size_t a = i0; a <= i1; ++a) {
                const double v = cv[cidx(a, bb, c)];
                (v < 0 ? negative : positive) = true;
                if (a + 1 <= i1) step = std::max(step, std::fabs(cv[cidx(a + 1, bb, c)] - v));
                if (bb + 1 <= j1) step = std::max(step, std::fabs(cv[cidx(a, bb + 1, c)] - v));
                if (c + 1 <= k1) step = std::max(step, std::fabs(cv[cidx(a, bb, c + 1)] - v));
              }
          for (int c = 0; c < 8; ++c)
            nearest = std::min(nearest, std::fabs(cv[cidx(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1))]));
          active[b] = exact_everywhere || (negative && positive) || nearest <= 3 * step;
        }
  }

  // 3. All samples from the lattice, then the active blocks exactly. A sample on a block face
  //    belongs to every block that has it, so it is exact if any of them is active.
  f.assign(d.size(), 0.f);
  detail::parallel_for(d.nz, 4, threads, [&](size_t k0, size_t k1, int) {
    for (size_t k = k0; k < k1; ++k) {
      const size_t kc = std::min(k / S, coarse.n[2] - 2);
      const double tk = double(k - kc * S) / double(S);
      for (size_t j = 0; j < d.ny; ++j) {
        const size_t jc = std::min(j / S, coarse.n[1] - 2);
        const double tj = double(j - jc * S) / double(S);
        for (size_t i = 0; i < d.nx; ++i) {
          const size_t ic = std::min(i / S, coarse.n[0] - 2);
          const double ti = double(i - ic * S) / double(S);
          auto at = [&](size_t a, size_t b, size_t c) { return cv[cidx(ic + a, jc + b, kc + c)]; };
          const double x00 = at(0, 0, 0) + (at(1, 0, 0) - at(0, 0, 0)) * ti;
          const double x10 = at(0, 1, 0) + (at(1, 1, 0) - at(0, 1, 0)) * ti;
          const double x01 = at(0, 0, 1) + (at(1, 0, 1) - at(0, 0, 1)) * ti;
          const double x11 = at(0, 1, 1) + (at(1, 1, 1) - at(0, 1, 1)) * ti;
          const double y0 = x00 + (x10 - x00) * tj, y1 = x01 + (x11 - x01) * tj;
          f[d.index(i, j, k)] = float(y0 + (y1 - y0) * tk);
        }
      }
    }
  });
  // Blocks that own sample index i along an axis: i / S, and i / S - 1 on a shared face.
  auto owners = [&](size_t i, size_t count, size_t out[2]) {
    size_t n = 0;
    const size_t b = i / S;
    if (b < count) out[n++] = b;
    if (i % S == 0 && b > 0) out[n++] = b - 1;
    if (n == 0) out[n++] = count - 1;  // the far face past the last full block
    return n;
  };
  const size_t slabs = (d.nz + S - 1) / S;
  std::atomic<size_t> finished{0};
  detail::parallel_for(slabs, 1, threads, [&](size_t begin, size_t end, int worker) {
    std::vector<double> acc;
    std::vector<std::vector<Run>> runs;
    std::vector<uint8_t> row_blocks(bn[0]);
    for (size_t slab = begin; slab < end; ++slab) {
      const size_t k0 = slab * S, k1 = std::min(d.nz, k0 + S);
      const size_t rows = (k1 - k0) * d.ny;
      runs.assign(rows, {});
      bool any = false;
      for (size_t k = k0; k < k1; ++k)
        for (size_t j = 0; j < d.ny; ++j) {
          size_t kb[2], jb[2];
          const size_t nk = owners(k, bn[2], kb), nj = owners(j, bn[1], jb);
          for (size_t bi = 0; bi < bn[0]; ++bi) {
            uint8_t on = 0;
            for (size_t a = 0; a < nk; ++a)
              for (size_t b = 0; b < nj; ++b) on |= active[bidx(bi, jb[b], kb[a])];
            row_blocks[bi] = on;
          }
          std::vector<Run>& row = runs[(k - k0) * d.ny + j];
          for (size_t bi = 0; bi < bn[0]; ++bi) {
            if (!row_blocks[bi]) continue;
            const uint32_t from = uint32_t(bi * S), to = uint32_t(std::min(d.nx, (bi + 1) * S + 1));
            if (!row.empty() && row.back().end >= from) row.back().end = std::max(row.back().end, to);
            else row.push_back({from, to});
          }
          any = any || !row.empty();
        }
      if (any) {
        acc.assign(rows * d.nx, field.base());
        auto row_runs = [&](size_t k, size_t j) { return &runs[(k - k0) * d.ny + j]; };
        for (size_t l = 0; l < levels.size(); ++l) splat(levels[l], by_z[l], full, k0, k1, acc.data(), row_runs);
        for (size_t r = 0; r < rows; ++r)
          for (const Run& run : runs[r])
            for (uint32_t i = run.begin; i < run.end; ++i) f[(k0 * d.ny + r) * d.nx + i] = float(acc[r * d.nx + i]);
      }
      const size_t done = finished.fetch_add(1) + 1;
      if (worker == 0 && progress) progress(double(done) / double(slabs), "sampling");
    }
  });
}

// Flips every 6-connected region of one sign that contains no corner of a cell holding an input
// point: such a region is an artefact far from the data (a spurious blob or bubble), and taking
// the sign of its surroundings removes it.
size_t remove_unsupported(std::vector<float>& f, const Dims& d, const GridShape& shape,
                          const std::vector<Point3>& points) {
  std::vector<uint8_t> flag(d.size(), 0);  // bit 0: supported, bit 1: visited
  const Point3 o = shape.origin_model();
  const double h = shape.cell_model();
  for (const Point3& p : points) {
    const double fi = std::floor((p.x - o.x) / h), fj = std::floor((p.y - o.y) / h), fk = std::floor((p.z - o.z) / h);
    for (int c = 0; c < 8; ++c) {
      const double ii = fi + (c & 1), jj = fj + ((c >> 1) & 1), kk = fk + ((c >> 2) & 1);
      if (ii < 0 || jj < 0 || kk < 0 || ii >= double(d.nx) || jj >= double(d.ny) || kk >= double(d.nz)) continue;
      flag[d.index(size_t(ii), size_t(jj), size_t(kk))] |= 1;
    }
  }
  size_t flipped = 0;
  std::vector<uint32_t> queue;
  for (size_t start = 0; start < d.size(); ++start) {
    if (flag[start] & 2) continue;
    const bool inside = f[start] < 0;
    queue.clear();
    queue.push_back(uint32_t(start));
    flag[start] |= 2;
    bool supported = false;
    for (size_t q = 0; q < queue.size(); ++q) {
      const size_t v = queue[q];
      supported = supported || (flag[v] & 1);
      const size_t i = v % d.nx, j = (v / d.nx) % d.ny, k = v / (d.nx * d.ny);
      const size_t nb[6] = {i > 0 ? v - 1 : SIZE_MAX,
                            i + 1 < d.nx ? v + 1 : SIZE_MAX,
                            j > 0 ? v - d.nx : SIZE_MAX,
                            j + 1 < d.ny ? v + d.nx : SIZE_MAX,
                            k > 0 ? v - d.nx * d.ny : SIZE_MAX,
                            k + 1 < d.nz ? v + d.nx * d.ny : SIZE_MAX};
      for (size_t u : nb)
        if (u != SIZE_MAX && !(flag[u] & 2) && (f[u] < 0) == inside) {
          flag[u] |= 2;
          queue.push_back(uint32_t(u));
        }
    }
    if (!supported) {
      ++flipped;
      for (uint32_t v : queue) f[v] = inside ? -f[v] : -f[v] - 1e-20f;
    }
  }
  return flipped;
}

// Distance in cells to the zero set for every corner of a cell the surface crosses (any of the
// 26 neighbours has the other sign): first order |f| / |grad f|, at most the nearest linear
// crossing towards a neighbour. +inf elsewhere. False if there is no sign change at all.
// Seeding only the 6-neighbours of a change would leave corners of diagonally crossed cells to
// the distance transform, which only knows distances through seeds and overestimates there,
// shifting the surface by a fraction of a cell.
bool seed_distances(const std::vector<float>& f, const Dims& d, std::vector<float>& dist, int threads) {
  dist.assign(d.size(), std::numeric_limits<float>::infinity());
  const long nx = long(d.nx), ny = long(d.ny), nz = long(d.nz);
  // Cells whose corners differ in sign; a sample is a seed if one of its (up to) eight cells is.
  const size_t cx = d.nx - 1, cy = d.ny - 1, cz = d.nz - 1;
  std::vector<uint8_t> crossed(cx * cy * cz, 0);
  detail::parallel_for(cz, 4, threads, [&](size_t k0, size_t k1, int) {
    for (size_t k = k0; k < k1; ++k)
      for (size_t j = 0; j < cy; ++j)
        for (size_t i = 0; i < cx; ++i) {
          int negative = 0;
          for (int c = 0; c < 8; ++c) negative += f[d.index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1))] < 0;
          crossed[(k * cy + j) * cx + i] = negative != 0 && negative != 8;
        }
  });
  std::atomic<bool> any{false};
  detail::parallel_for(d.nz, 2, threads, [&](size_t kb, size_t ke, int) {
    for (long k = long(kb); k < long(ke); ++k)
      for (long j = 0; j < ny; ++j)
        for (long i = 0; i < nx; ++i) {
          bool seed = false;
          for (int c = 0; c < 8 && !seed; ++c) {
            const long a = i - (c & 1), b = j - ((c >> 1) & 1), e = k - ((c >> 2) & 1);
            if (a < 0 || b < 0 || e < 0 || a >= long(cx) || b >= long(cy) || e >= long(cz)) continue;
            seed = crossed[(size_t(e) * cy + size_t(b)) * cx + size_t(a)];
          }
          if (!seed) continue;
          const size_t v = size_t((k * ny + j) * nx + i);
          const double fv = f[v];
          const bool inside = fv < 0;
          double nearest_crossing = std::numeric_limits<double>::infinity();
          for (long dk = -1; dk <= 1; ++dk)
            for (long dj = -1; dj <= 1; ++dj)
              for (long di = -1; di <= 1; ++di) {
                const long a = i + di, b = j + dj, c = k + dk;
                if ((di | dj | dk) == 0 || a < 0 || b < 0 || c < 0 || a >= nx || b >= ny || c >= nz) continue;
                const double fu = f[size_t((c * ny + b) * nx + a)];
                if ((fu < 0) == inside) continue;
                const double length = std::sqrt(double(di * di + dj * dj + dk * dk));
                nearest_crossing = std::min(nearest_crossing, fv / (fv - fu) * length);
              }
          if (!std::isfinite(nearest_crossing)) continue;
          any.store(true, std::memory_order_relaxed);
          // Central differences (one-sided on the faces), in cells.
          double grad2 = 0;
          const long pos[3] = {i, j, k}, len[3] = {nx, ny, nz};
          const size_t step[3] = {1, d.nx, d.nx * d.ny};
          for (int a = 0; a < 3; ++a) {
            const bool has_lo = pos[a] > 0, has_hi = pos[a] + 1 < len[a];
            const double lo = has_lo ? f[v - step[a]] : fv, hi = has_hi ? f[v + step[a]] : fv;
            const double g = (has_lo && has_hi) ? (hi - lo) / 2 : hi - lo;
            grad2 += g * g;
          }
          const double g = std::sqrt(grad2);
          const double first_order = g > 0 ? std::fabs(fv) / g : nearest_crossing;
          dist[v] = float(std::min(first_order, nearest_crossing));
        }
  });
  return any.load();
}

// One line of the squared-distance transform (Felzenszwalb and Huttenlocher 2012): out[i] =
// min_j ((i - j)^2 + f[j]) over the lower envelope of the parabolas rooted at finite f[j].
void envelope_1d(const float* f, size_t n, float* out, std::vector<size_t>& v, std::vector<double>& z) {
  v.resize(n);
  z.resize(n + 1);
  size_t k = 0;
  bool any = false;
  for (size_t q = 0; q < n; ++q) {
    if (!std::isfinite(f[q])) continue;
    if (!any) {
      v[0] = q;
      z[0] = -std::numeric_limits<double>::infinity();
      z[1] = std::numeric_limits<double>::infinity();
      any = true;
      continue;
    }
    for (;;) {
      const size_t p = v[k];
      const double s = ((double(f[q]) + double(q) * double(q)) - (double(f[p]) + double(p) * double(p))) /
                       (2.0 * (double(q) - double(p)));
      if (s <= z[k] && k > 0) {
        --k;
        continue;
      }
      if (s <= z[k]) {  // k == 0: q's parabola is below p's everywhere
        v[0] = q;
        z[1] = std::numeric_limits<double>::infinity();
        break;
      }
      ++k;
      v[k] = q;
      z[k] = s;
      z[k + 1] = std::numeric_limits<double>::infinity();
      break;
    }
  }
  if (!any) {
    for (size_t i = 0; i < n; ++i) out[i] = std::numeric_limits<float>::infinity();
    return;
  }
  k = 0;
  for (size_t i = 0; i < n; ++i) {
    while (z[k + 1] < double(i)) ++k;
    const double d = double(i) - double(v[k]);
    out[i] = float(d * d + double(f[v[k]]));
  }
}

// Distance in cells from every sample to the seeds: min over seeds q of
// sqrt(|p - q|^2 + seed(q)^2), by three separable passes (each line of a pass is independent,
// so they run in parallel). It is 1-Lipschitz, exact at the seeds, and never more than the
// distance through the nearest seed.
void distance_transform(std::vector<float>& dist, const Dims& d, int threads) {
  for (float& v : dist) v = v * v;
  const size_t stride[3] = {1, d.nx, d.nx * d.ny};
  const size_t len[3] = {d.nx, d.ny, d.nz};
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const size_t lines = len[a] * len[b];
    detail::parallel_for(lines, 64, threads, [&](size_t begin, size_t end, int) {
      std::vector<float> line(len[axis]), out(len[axis]);
      std::vector<size_t> v;
      std::vector<double> z;
      for (size_t l = begin; l < end; ++l) {
        const size_t base = (l % len[a]) * stride[a] + (l / len[a]) * stride[b];
        for (size_t i = 0; i < len[axis]; ++i) line[i] = dist[base + i * stride[axis]];
        envelope_1d(line.data(), len[axis], out.data(), v, z);
        for (size_t i = 0; i < len[axis]; ++i) dist[base + i * stride[axis]] = out[i];
      }
    });
  }
  for (float& v : dist) v = std::sqrt(v);
}

}  // namespace

Point3 GridShape::origin_model() const {
  return {double(origin.x.raw) / fx::one_raw, double(origin.y.raw) / fx::one_raw, double(origin.z.raw) / fx::one_raw};
}

namespace {

// The grid's shape without the sample limit: `resolution` samples exactly along the box's longest
// side (the cell is rounded to fx, so those samples span the side to within half a unit of fx
// per cell), as many cubic cells as the other sides need, all centred on the box.
bool shape_for(const Bounds& box, uint32_t resolution, GridShape& out) {
  const Point3 e = box.extent();
  const double longest = std::max({e.x, e.y, e.z});
  out.cell = to_fx(longest / double(resolution - 1));
  if (out.cell.raw <= 0) return false;
  const double h = out.cell_model();
  const Point3 c = box.center();
  fx origin[3];
  for (int a = 0; a < 3; ++a) {
    const double cells = e[a] == longest ? double(resolution - 1) : std::ceil(e[a] / h - 1e-6);
    out.n[a] = uint32_t(std::clamp(cells + 1, 2.0, double(resolution)));
    origin[a] = to_fx(c[a] - double(out.n[a] - 1) * h / 2);
  }
  out.origin = {origin[0], origin[1], origin[2]};
  return true;
}

}  // namespace

bool grid_shape(const Bounds& box, uint32_t resolution, GridShape& out, std::string& problem) {
  if (resolution < min_resolution || resolution > max_resolution) {
    problem = "resolution " + std::to_string(resolution) + " is out of range (" + std::to_string(min_resolution) +
              ".." + std::to_string(max_resolution) + ")";
    return false;
  }
  if (!shape_for(box, resolution, out)) {
    problem = "resolution " + std::to_string(resolution) + " is too fine for the model's size";
    return false;
  }
  if (out.samples() > fvol_max_samples) {
    // The finest resolution this box allows, for the message (the sample count grows with it).
    uint32_t lo = min_resolution, hi = resolution;
    GridShape s;
    while (hi - lo > 1) {
      const uint32_t mid = lo + (hi - lo) / 2;
      (shape_for(box, mid, s) && s.samples() <= fvol_max_samples ? lo : hi) = mid;
    }
    problem = "resolution " + std::to_string(resolution) + " gives " + std::to_string(out.n[0]) + "x" +
              std::to_string(out.n[1]) + "x" + std::to_string(out.n[2]) + " samples, more than the .fvol limit of " +
              std::to_string(fvol_max_samples) + "; at most " + std::to_string(lo) + " fits this shape";
    return false;
  }
  return true;
}

bool voxelize(const RbfField& field, const GridShape& shape, const std::vector<Point3>& model_points, int threads,
              VoxelGrid& out, VoxelizeReport* report, const Progress& progress, std::string& problem,
              bool exact_everywhere) {
  const Dims d{shape.n[0], shape.n[1], shape.n[2]};
  std::vector<float> f;
  sample_field(field, shape, model_points, threads, exact_everywhere, f, progress);
  VoxelizeReport local;
  VoxelizeReport& r = report ? *report : local;
  r = VoxelizeReport{};
  r.components_flipped = remove_unsupported(f, d, shape, model_points);
  // Inside samples on a face of the grid: the surface runs out of the box there.
  for (size_t k = 0; k < d.nz; ++k)
    for (size_t j = 0; j < d.ny; ++j)
      for (size_t i = 0; i < d.nx; ++i) {
        if (!(f[d.index(i, j, k)] < 0)) continue;
        r.cut[0] |= i == 0;
        r.cut[1] |= i + 1 == d.nx;
        r.cut[2] |= j == 0;
        r.cut[3] |= j + 1 == d.ny;
        r.cut[4] |= k == 0;
        r.cut[5] |= k + 1 == d.nz;
      }
  std::vector<float> dist;
  if (!seed_distances(f, d, dist, threads)) {
    problem = "the fitted field has no surface inside the grid";
    return false;
  }
  if (progress) progress(0, "distance");
  // The transform may lower a seed whose neighbour is nearer the surface; the seeds' own
  // estimates are what places the surface, so they are put back.
  const std::vector<float> seeds = dist;
  distance_transform(dist, d, threads);
  for (size_t v = 0; v < dist.size(); ++v)
    if (std::isfinite(seeds[v])) dist[v] = seeds[v];
  const double h = shape.cell_model();
  // Nothing is farther than the grid's own diagonal; this also bounds what the sweeps left at inf.
  const double cap = std::sqrt(double(d.nx * d.nx + d.ny * d.ny + d.nz * d.nz));
  VoxelGrid grid(shape.n[0], shape.n[1], shape.n[2], shape.origin, shape.cell, fx{});
  for (size_t k = 0; k < d.nz; ++k)
    for (size_t j = 0; j < d.ny; ++j)
      for (size_t i = 0; i < d.nx; ++i) {
        const size_t v = d.index(i, j, k);
        const double dv = std::min(double(dist[v]), cap) * h;
        fx s = to_fx(f[v] < 0 ? -dv : dv);
        // The sign decides inside and outside: a distance that rounds to zero keeps it.
        if (s.raw == 0) s = fx::from_raw(f[v] < 0 ? -1 : 1);
        grid.at(uint32_t(i), uint32_t(j), uint32_t(k)) = s;
      }
  grid.update_lipschitz();
  out = std::move(grid);
  if (progress) progress(1, "distance");
  return true;
}

std::vector<float> band_distances(const VoxelGrid& grid, const std::vector<Point3>& points,
                                  const std::vector<double>& radius, int threads) {
  const GridShape shape{{grid.nx(), grid.ny(), grid.nz()}, grid.origin(), grid.cell()};
  const Point3 o = shape.origin_model();
  const double h = shape.cell_model();
  const double cap = band_cap_cells * h;
  const size_t nx = grid.nx(), ny = grid.ny(), nz = grid.nz();
  // Points by z, so each plane visits only the points whose reach (radius + cap) touches it.
  std::vector<uint32_t> by_z(points.size());
  for (uint32_t i = 0; i < by_z.size(); ++i) by_z[i] = i;
  std::sort(by_z.begin(), by_z.end(), [&](uint32_t a, uint32_t b) { return points[a].z < points[b].z; });
  double reach_max = 0;
  for (double r : radius) reach_max = std::max(reach_max, r + cap);
  std::vector<float> band(nx * ny * nz, float(cap));
  detail::parallel_for(nz, 1, threads, [&](size_t k0, size_t k1, int) {
    for (size_t k = k0; k < k1; ++k) {
      const double z = o.z + double(k) * h;
      float* plane = band.data() + k * nx * ny;
      auto it = std::lower_bound(by_z.begin(), by_z.end(), z - reach_max,
                                 [&](uint32_t a, double v) { return points[a].z < v; });
      for (; it != by_z.end() && points[*it].z <= z + reach_max; ++it) {
        const Point3& p = points[*it];
        const double reach = radius[*it] + cap, dz = z - p.z;
        const double rz2 = reach * reach - dz * dz;
        if (rz2 <= 0) continue;
        const double ry = std::sqrt(rz2);
        const long j0 = std::max(0L, long(std::ceil((p.y - ry - o.y) / h))), j1 = std::min(long(ny) - 1, long(std::floor((p.y + ry - o.y) / h)));
        for (long j = j0; j <= j1; ++j) {
          const double dy = o.y + double(j) * h - p.y;
          const double rx2 = rz2 - dy * dy;
          if (rx2 <= 0) continue;
          const double rx = std::sqrt(rx2);
          const long i0 = std::max(0L, long(std::ceil((p.x - rx - o.x) / h))), i1 = std::min(long(nx) - 1, long(std::floor((p.x + rx - o.x) / h)));
          float* row = plane + size_t(j) * nx;
          for (long i = i0; i <= i1; ++i) {
            const double dx = o.x + double(i) * h - p.x;
            const float m = float(std::sqrt(dx * dx + dy * dy + dz * dz) - radius[*it]);
            if (m < row[i]) row[i] = m;
          }
        }
      }
    }
  });
  return band;
}

double surface_beyond_band(const VoxelGrid& grid, const std::vector<float>& distances) {
  const size_t nx = grid.nx(), ny = grid.ny();
  size_t crossing = 0, beyond = 0;
  for (uint32_t k = 0; k + 1 < grid.nz(); ++k)
    for (uint32_t j = 0; j + 1 < grid.ny(); ++j)
      for (uint32_t i = 0; i + 1 < grid.nx(); ++i) {
        int negative = 0;
        bool outside = true;
        for (int c = 0; c < 8; ++c) {
          const uint32_t a = i + (c & 1), b = j + ((c >> 1) & 1), e = k + ((c >> 2) & 1);
          negative += grid.at(a, b, e).raw < 0;
          outside = outside && distances[(size_t(e) * ny + b) * nx + a] > 0;
        }
        if (negative == 0 || negative == 8) continue;
        ++crossing;
        beyond += outside;
      }
  return crossing ? double(beyond) / double(crossing) : 0;
}

void add_band(VoxelGrid& grid, const std::vector<float>& band) {
  const size_t nx = grid.nx(), ny = grid.ny(), nz = grid.nz();
  const double h = double(grid.cell().raw) / fx::one_raw;
  // Inside, the band also ends the solid band_shell_cells below the surface (-f - shell), so
  // what a ray sees through an opening is the inner side of the surface, offset by that much,
  // rather than the union of the points' balls.
  const double shell = band_shell_cells * h;
  grid.add_band(fx{});
  for (size_t k = 0; k < nz; ++k)
    for (size_t j = 0; j < ny; ++j)
      for (size_t i = 0; i < nx; ++i) {
        const double f = double(grid.at(uint32_t(i), uint32_t(j), uint32_t(k)).raw) / fx::one_raw;
        fx b = to_fx(std::max(double(band[(k * ny + j) * nx + i]), -f - shell));
        if (b.raw == 0) b = fx::from_raw(-1);  // on the band's edge: still inside it
        grid.band_at(uint32_t(i), uint32_t(j), uint32_t(k)) = b;
      }
  grid.update_lipschitz();
}

}  // namespace furrow::scan
