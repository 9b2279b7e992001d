// Benchmark and measuring tool for the scan module (not a test).
//
//   bench_scan build FILE [--res N] [--support R] [--levels L] [--threads T] [--out X.fvol]
//       builds one volume and prints one line of key=value results: time per stage, peak memory
//       of the process, residual (mean / max distance from the points to the grid's zero set,
//       fractions of the bbox diagonal), the farthest zero crossing from the data, Lipschitz bound.
//   bench_scan mesh-residual POINTS MESH.off
//       the same residual for a triangle mesh in the points' own units (used for CGAL's output).
//   bench_scan make-points FILE N OUT.xyz [SEED]
//       N points from FILE: a random subset, or copies with a small jitter when N is larger.
//
// Run one measurement per process so the peak memory belongs to that measurement alone.
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "scan/scan.hpp"

using namespace furrow;
using namespace furrow::scan;

namespace {

// User and system CPU seconds of the process so far (both threads' work, whatever the load).
double cpu_seconds() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

double peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return double(ru.ru_maxrss) / 1024.0;
}

[[noreturn]] void die(const std::string& message) {
  std::fprintf(stderr, "bench_scan: %s\n", message.c_str());
  std::exit(1);
}

// A point file read and cleaned as the builder does, or the benchmark stops with its error.
PointCloud read_clean(const char* path) {
  PointCloud cloud;
  std::string error, problem;
  if (!read_point_file(path, cloud, error)) die(error);
  CleanReport clean;
  if (!clean_points(cloud, clean, problem)) die(std::string(path) + ": " + problem);
  return cloud;
}

int cmd_build(int argc, char** argv) {
  if (argc < 1) die("build: missing FILE");
  const std::string path = argv[0];
  BuildOptions options;
  std::string out_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) die("missing value after " + a);
    const char* v = argv[++i];
    if (a == "--res") options.resolution = uint32_t(std::atoi(v));
    else if (a == "--support") options.support = std::atof(v);
    else if (a == "--levels") options.levels = std::atoi(v);
    else if (a == "--threads") options.threads = std::atoi(v);
    else if (a == "--out") out_path = v;
    else die("unknown option " + a);
  }
  const auto t0 = std::chrono::steady_clock::now();
  VoxelGrid grid;
  BuildReport report;
  std::string error;
  if (!build_volume_from_file(path, options, grid, &report, {}, error)) die(error);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double peak = peak_rss_mb();
  const double cpu = cpu_seconds();

  // Measurement (not part of the timing): the input points in model units against the grid.
  const PointCloud cloud = read_clean(path.c_str());
  std::vector<Point3> points(cloud.points.size());
  for (size_t i = 0; i < points.size(); ++i) points[i] = report.normalization.to_model(cloud.points[i]);
  std::vector<Triangle> surface;
  extract_zero_set(grid, surface);
  const Residual r = point_residual(points, surface);
  const CrossingReport crossings = crossing_report(grid, points);
  const double sheet = crossings.farthest;
  std::printf("file=%s points=%zu fitted=%zu res=%u grid=%ux%ux%u levels=%zu seconds=%.3f cpu=%.1f read=%.3f normals=%.3f fit=%.3f "
              "grid_time=%.3f peak_mb=%.1f residual_mean=%.5f residual_max=%.5f beyond=%zu farthest_crossing=%.4f "
              "far_crossing_cells=%zu lipschitz=%.3f flipped=%zu grown=%d triangles=%zu\n",
              path.c_str(), report.points_used, report.points_fitted, options.resolution, grid.nx(), grid.ny(), grid.nz(),
              report.levels.size(), total, cpu, report.seconds_read, report.seconds_normals, report.seconds_fit,
              report.seconds_grid, peak, r.mean, r.max, r.beyond_limit, sheet,
              crossings.far_cells.size(), double(grid.lipschitz()), report.components_flipped,
              report.grid_growths, surface.size());
  for (size_t l = 0; l < report.levels.size(); ++l) {
    const LevelReport& lv = report.levels[l];
    std::printf("  level %zu: unknowns=%zu nonzeros=%zu support=%.4f offset=%.4f %s iterations=%d error=%.2e\n", l,
                lv.centers, lv.nonzeros, lv.support, lv.offset, lv.direct ? "direct" : "cg", lv.iterations,
                lv.solver_error);
  }
  if (!out_path.empty() && !save_fvol(grid, out_path, error)) die(error);
  return 0;
}

// Normals estimated on the bare points against the file's own (given, or from its faces).
int cmd_normals(int argc, char** argv) {
  if (argc < 1) die("normals: need FILE");
  PointCloud cloud = read_clean(argv[0]);
  const Normalization n = normalization_for(bounds_of(cloud.points));
  std::vector<Point3> points(cloud.points.size());
  for (size_t i = 0; i < points.size(); ++i) points[i] = n.to_model(cloud.points[i]);
  std::vector<Point3> reference = cloud.normals;
  if (reference.empty()) {
    if (cloud.faces.empty()) die("normals: the file has neither normals nor faces");
    std::vector<uint8_t> has;
    MeshReport mesh;
    mesh_normals(points, cloud.faces, reference, has, mesh);
    std::printf("faces=%zu turned=%zu pieces=%zu pieces_turned=%zu non_manifold=%zu without_faces=%zu\n", mesh.faces,
                mesh.faces_turned, mesh.pieces, mesh.pieces_turned, mesh.non_manifold_edges, mesh.points_without_faces);
  }
  const auto t0 = std::chrono::steady_clock::now();
  Octree tree;
  tree.build(points);
  std::vector<Point3> estimated;
  estimate_oriented_normals(points, tree, estimated);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const NormalAgreement a = compare_normals(reference, estimated);
  std::printf("file=%s points=%zu within_30=%.3f%% flipped=%zu seconds=%.3f\n", argv[0], a.points,
              100.0 * double(a.within_30_degrees) / double(a.points), a.flipped, seconds);
  return 0;
}

int cmd_mesh_residual(int argc, char** argv) {
  if (argc < 2) die("mesh-residual: need POINTS MESH.off");
  const PointCloud cloud = read_clean(argv[0]);
  // The mesh through the scan readers (its faces, uncleaned: every triangle as written).
  PointCloud mesh;
  std::string error;
  if (!read_point_file(argv[1], mesh, error)) die(error);
  std::vector<Triangle> triangles;
  for (const Face& f : mesh.faces) triangles.push_back({mesh.points[f.v[0]], mesh.points[f.v[1]], mesh.points[f.v[2]]});
  const Residual r = point_residual(cloud.points, triangles);
  std::printf("mesh=%s triangles=%zu residual_mean=%.5f residual_max=%.5f beyond=%zu\n", argv[1], triangles.size(),
              r.mean, r.max, r.beyond_limit);
  return 0;
}

int cmd_make_points(int argc, char** argv) {
  if (argc < 3) die("make-points: need FILE N OUT.xyz");
  PointCloud cloud = read_clean(argv[0]);
  const size_t n = size_t(std::atoll(argv[1]));
  std::mt19937_64 rng(argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1);
  std::vector<Point3>& pts = cloud.points;
  std::vector<Point3> out;
  if (n <= pts.size()) {
    std::vector<size_t> idx(pts.size());
    for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    std::shuffle(idx.begin(), idx.end(), rng);
    for (size_t i = 0; i < n; ++i) out.push_back(pts[idx[i]]);
  } else {
    // Copies jittered by a fraction of the typical spacing, so the density grows like a finer scan.
    Octree tree;
    tree.build(pts);
    std::vector<uint32_t> idx;
    std::vector<double> d2;
    double spacing = 0;
    for (size_t i = 0; i < pts.size(); i += 97) {
      tree.nearest(pts[i], 2, idx, d2);
      spacing += std::sqrt(d2.back());
    }
    spacing /= double((pts.size() + 96) / 97);
    std::normal_distribution<double> jitter(0, 0.3 * spacing);
    out = pts;
    while (out.size() < n) {
      const Point3& p = pts[rng() % pts.size()];
      out.push_back({p.x + jitter(rng), p.y + jitter(rng), p.z + jitter(rng)});
    }
  }
  std::FILE* f = std::fopen(argv[2], "w");
  if (!f) die(std::string(argv[2]) + ": cannot write");
  for (const Point3& p : out) std::fprintf(f, "%.9g %.9g %.9g\n", p.x, p.y, p.z);
  std::fclose(f);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) die("usage: bench_scan build|mesh-residual|make-points ...");
  const std::string cmd = argv[1];
  if (cmd == "build") return cmd_build(argc - 2, argv + 2);
  if (cmd == "mesh-residual") return cmd_mesh_residual(argc - 2, argv + 2);
  if (cmd == "make-points") return cmd_make_points(argc - 2, argv + 2);
  if (cmd == "normals") return cmd_normals(argc - 2, argv + 2);
  die("unknown command " + cmd);
}
