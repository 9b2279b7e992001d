// Building volumes from scans: a sampled sphere keeps its radius, the paper's open head scan
// becomes a closed surface through its points, a torus keeps its hole and grows no spurious
// sheets, the written .fvol loads in the core and ray-marches onto the scan, results do not
// depend on the thread count, the cache and atomic writes behave, bad options are refused.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "device/render/render.hpp"
#include "device/volume/volume.hpp"
#include "scan/scan.hpp"
#include "tests/support/files.hpp"
#include "tests/support/fixed_double.hpp"
#include "tests/support/scan_points.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow;
using namespace furrow::scan;
using furrow_test::to_d;
using furrow_test::to_fx;

namespace {

const std::string head_path = std::string(FURROW_SHARED_DATA) + "/models/head.off";
const std::string& g_dir = furrow_test::group_dir();
// The head at 64 samples, built once for the tests that look at it.
furrow::scan::PointCloud g_head;
furrow::VoxelGrid g_head_grid;
furrow::scan::BuildReport g_head_report;


VoxelGrid build_ok(const PointCloud& cloud, const BuildOptions& options, BuildReport* report = nullptr) {
  VoxelGrid grid;
  std::string problem;
  const bool ok = build_volume(cloud, options, grid, report, {}, problem);
  if (!ok) std::fprintf(stderr, "build failed: %s\n", problem.c_str());
  assert_true(ok);
  return grid;
}

std::vector<Point3> to_model(const PointCloud& c, const Normalization& n) {
  std::vector<Point3> p;
  for (const Point3& q : c.points) p.push_back(n.to_model(q));
  return p;
}

// Radial deviation of the zero set's vertices, relative to the radius.
void sphere_error(const VoxelGrid& grid, const Normalization& n, Point3 centre, double radius, double& mean,
                  double& worst) {
  std::vector<Triangle> surface;
  extract_zero_set(grid, surface);
  assert_true(surface.size() > 1000);
  mean = worst = 0;
  size_t count = 0;
  for (const Triangle& t : surface)
    for (const Point3* v : {&t.a, &t.b, &t.c}) {
      const double e = std::fabs(norm(n.to_file(*v) - centre) - radius) / radius;
      mean += e;
      worst = std::max(worst, e);
      ++count;
    }
  mean /= double(count);
}

void test_sphere_radius(void**) {
  const Point3 centre{3, -2, 5};
  const double radius = 1.7;
  PointCloud cloud;
  std::vector<Point3> normals;
  scan_test::fibonacci_sphere(500, centre, radius, cloud.points, &normals);
  BuildOptions options;
  options.resolution = 96;
  for (bool given_normals : {false, true}) {
    cloud.normals = given_normals ? normals : std::vector<Point3>{};
    BuildReport report;
    const VoxelGrid grid = build_ok(cloud, options, &report);
    assert_true(report.normals_from_file == given_normals);
    double mean = 0, worst = 0;
    sphere_error(grid, report.normalization, centre, radius, mean, worst);
    std::printf("sphere (%s normals): radius error mean %.4f%%, max %.4f%%\n", given_normals ? "given" : "estimated",
                100 * mean, 100 * worst);
    assert_true(worst <= 0.005);
  }
}

// A scan far denser than its grid is thinned to the grid's scale first and keeps its shape.
void test_dense_scan_thinned_to_the_grid(void**) {
  const Point3 centre{3, -2, 5};
  const double radius = 1.7;
  PointCloud cloud;
  scan_test::fibonacci_sphere(60000, centre, radius, cloud.points);
  BuildOptions options;
  options.resolution = 40;
  BuildReport report;
  const VoxelGrid grid = build_ok(cloud, options, &report);
  std::printf("dense sphere: %zu points fitted as %zu\n", report.points_used, report.points_fitted);
  assert_int_equal(report.points_used, 60000);
  assert_true(report.points_fitted < report.points_used / 4);
  assert_false(report.open);
  double mean = 0, worst = 0;
  sphere_error(grid, report.normalization, centre, radius, mean, worst);
  std::printf("dense sphere at 40: radius error mean %.4f%%, max %.4f%%\n", 100 * mean, 100 * worst);
  assert_true(worst <= 0.01);
}

// The paper's head: 1,487 points, open at the neck, closed when asked (--close-holes).
void test_head_closed_and_through_points(void**) {
  const VoxelGrid& grid = g_head_grid;
  const BuildReport& report = g_head_report;
  assert_false(report.normals_from_file);
  assert_false(grid.has_band());
  assert_int_equal(report.points_used, 1487);
  const std::vector<Point3> points = to_model(g_head, report.normalization);

  std::vector<Triangle> surface;
  extract_zero_set(grid, surface);
  const Residual r = point_residual(points, surface);
  std::printf("head at 64: residual mean %.4f%%, max %.4f%%\n", 100 * r.mean, 100 * r.max);
  assert_true(r.mean <= 0.003);
  assert_true(r.max <= 0.02);
  assert_int_equal(r.beyond_limit, 0);

  // Closed: the grid's faces are all outside, and a ray up the neck meets the closure at the
  // bottom instead of entering the head.
  for (uint32_t k = 0; k < grid.nz(); ++k)
    for (uint32_t j = 0; j < grid.ny(); ++j)
      for (uint32_t i = 0; i < grid.nx(); ++i)
        if (i == 0 || j == 0 || k == 0 || i + 1 == grid.nx() || j + 1 == grid.ny() || k + 1 == grid.nz())
          assert_true(grid.at(i, j, k).raw > 0);
  const Bounds b = bounds_of(points);
  Point3 neck;
  size_t rim = 0;
  for (const Point3& p : points)
    if (p.y < b.lo.y + 0.05) {
      neck = neck + p;
      ++rim;
    }
  neck = neck * (1.0 / double(rim));
  const Ray up{{to_fx(neck.x), to_fx(-1.5), to_fx(neck.z)}, {fx{}, fx::from_int(1), fx{}}};
  const Hit hit = march(grid, up, fx{}, fx::from_int(3), fx::ratio(1, 256), fx::ratio(1, 4096));
  assert_true(hit.hit);
  assert_true(to_d(hit.point.y) < b.lo.y + 0.05);

  // The only zero crossings far from the data close that opening: all below the lowest point.
  const CrossingReport c = crossing_report(grid, points);
  std::printf("head at 64: %zu of %zu crossing cells beyond 5%% of the diagonal, all below y=%.3f\n",
              c.far_cells.size(), c.cells, b.lo.y);
  for (const Point3& p : c.far_cells) assert_true(p.y < b.lo.y);
}

void test_torus_keeps_its_hole(void**) {
  PointCloud cloud;
  scan_test::torus_points(100, 36, 1, 0.4, cloud.points);
  BuildOptions options;
  options.resolution = 64;
  BuildReport report;
  const VoxelGrid grid = build_ok(cloud, options, &report);
  const std::vector<Point3> points = to_model(cloud, report.normalization);
  // No spurious sheets: every zero crossing within 5 % of the diagonal of some point.
  const CrossingReport c = crossing_report(grid, points);
  std::printf("torus: farthest zero crossing %.3f%% of the diagonal\n", 100 * c.farthest);
  assert_true(c.farthest <= 0.05);
  assert_true(c.far_cells.empty());
  // The hole stays open: a ray down the axis passes, one through the tube hits it.
  const Point3 axis = report.normalization.to_model({0, 0, 0});
  const Ray down{{to_fx(axis.x), fx::from_int(2), to_fx(axis.z)}, {fx{}, -fx::from_int(1), fx{}}};
  assert_false(march(grid, down, fx{}, fx::from_int(4), fx::ratio(1, 256), fx::ratio(1, 4096)).hit);
  const Point3 tube = report.normalization.to_model({1, 0, 0});
  const Ray through{{to_fx(tube.x), fx::from_int(2), to_fx(tube.z)}, {fx{}, -fx::from_int(1), fx{}}};
  const Hit h = march(grid, through, fx{}, fx::from_int(4), fx::ratio(1, 256), fx::ratio(1, 4096));
  assert_true(h.hit);
  const double expected = 2 - 0.4 * report.normalization.scale;  // the top of the tube
  assert_true(std::fabs(to_d(h.t) - expected) < 0.01);
}

// The builder's file is what the core reads, and the core's ray marcher lands on the scan.
void test_fvol_loads_and_marches(void**) {
  const VoxelGrid& built = g_head_grid;
  const BuildReport& report = g_head_report;
  const PointCloud& cloud = g_head;
  const std::string path = g_dir + "/head.fvol";
  std::string error;
  assert_true(save_fvol(built, path, error));
  std::vector<uint8_t> bytes;
  assert_true(read_scan_file(path, bytes, error));
  VoxelGrid grid;
  assert_int_equal(VoxelGrid::parse(bytes.data(), bytes.size(), grid), FvolError::ok);
  assert_true(grid.samples() == built.samples());
  assert_true(grid.nx() == built.nx() && grid.ny() == built.ny() && grid.nz() == built.nz());
  assert_true(grid.origin() == built.origin() && grid.cell() == built.cell());
  // A signed distance: the Lipschitz bound stays near 1 (sqrt 3 is the per-axis worst case).
  assert_true(to_d(grid.lipschitz()) < 2.5);

  const std::vector<Point3> points = to_model(cloud, report.normalization);
  Octree tree;
  tree.build(points);
  const double diagonal = bounds_of(points).diagonal();
  const int size = 32;
  const Camera camera = Camera::framing(static_cast<const Field&>(grid), fx::from_int(-60), fx::from_int(10), size, size);
  int hits = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const Ray ray = camera.ray(fx::from_int(x) + fx::ratio(1, 2), fx::from_int(y) + fx::ratio(1, 2));
      fx t0, t1;
      if (!ray_box(ray, grid.bounds(), t0, t1)) continue;
      const Hit h = march(grid, ray, t0, t1, fx::ratio(1, 512), fx::ratio(1, 8192));
      if (!h.hit) continue;
      ++hits;
      // Every hit is on the scanned head (near its points), except on the closed neck.
      const Point3 p{to_d(h.point.x), to_d(h.point.y), to_d(h.point.z)};
      double d2 = 0;
      tree.nearest_one(p, &d2);
      if (p.y > bounds_of(points).lo.y) assert_true(std::sqrt(d2) < 0.05 * diagonal);
    }
  std::printf("marched %d of %d rays onto the head\n", hits, size * size);
  // The middle of the picture is the head; the corners are background.
  assert_true(hits > size * size / 5);
  const Ray centre = camera.ray(fx::from_int(size / 2), fx::from_int(size / 2));
  fx t0, t1;
  assert_true(ray_box(centre, grid.bounds(), t0, t1));
  assert_true(march(grid, centre, t0, t1, fx::ratio(1, 512), fx::ratio(1, 8192)).hit);
  const Ray corner = camera.ray(fx::ratio(1, 2), fx::ratio(1, 2));
  if (ray_box(corner, grid.bounds(), t0, t1)) assert_false(march(grid, corner, t0, t1, fx::ratio(1, 512), fx::ratio(1, 8192)).hit);
}

// An open scan: a hemisphere shell of points (a bowl open at the top). By default its surface
// ends where the points end: a ray down the axis passes through the opening and meets the inside
// of the bowl at its bottom, a ray across the opening meets nothing, and no surface lies farther
// from the points than the band, also in a rendered picture. With Holes::close the fit's cap
// closes the bowl and the same rays stop on it.
void hemisphere_points(std::vector<Point3>& points) {
  std::vector<Point3> sphere;
  scan_test::fibonacci_sphere(5000, {0, 0, 0}, 1, sphere);
  for (const Point3& p : sphere)
    if (p.y < 0) points.push_back(p);
}

BuildOptions options_at(uint32_t resolution, BuildOptions::Holes holes) {
  BuildOptions o;
  o.resolution = resolution;
  o.holes = holes;
  return o;
}

void test_open_scan_lets_rays_through(void**) {
  PointCloud cloud;
  hemisphere_points(cloud.points);
  BuildReport report, closed_report;
  const VoxelGrid open = build_ok(cloud, options_at(64, BuildOptions::Holes::automatic), &report);
  std::printf("hemisphere: %.1f%% of the closed fit beyond the points\n", 100 * report.surface_beyond_band);
  assert_true(report.open);
  assert_true(open.has_band());
  const VoxelGrid closed = build_ok(cloud, options_at(64, BuildOptions::Holes::close), &closed_report);
  assert_false(closed.has_band());

  const Normalization& n = report.normalization;
  const double bottom = n.to_model({0, -1, 0}).y, rim = n.to_model({0, 0, 0}).y;
  const Point3 axis = n.to_model({0, 0, 0});
  const Ray down{{to_fx(axis.x), fx::from_int(2), to_fx(axis.z)}, {fx{}, -fx::from_int(1), fx{}}};
  const Hit through = march(open, down, fx{}, fx::from_int(4), fx::ratio(1, 256), fx::ratio(1, 4096));
  assert_true(through.hit);
  std::printf("ray down the axis: open scan hits at y=%.3f (bottom %.3f, rim %.3f)\n", to_d(through.point.y), bottom, rim);
  assert_true(to_d(through.point.y) < bottom + 0.1);  // the inside of the bowl, not a cap
  const Hit capped = march(closed, down, fx{}, fx::from_int(4), fx::ratio(1, 256), fx::ratio(1, 4096));
  assert_true(capped.hit);
  assert_true(to_d(capped.point.y) > rim - 0.05);     // closed: the cap over the opening
  // Across the opening, above the rim and its band: nothing there when open, the cap when closed.
  for (double above : {0.15, 0.05}) {
    const Ray across{{fx::from_int(-2), to_fx(rim + above), to_fx(axis.z)}, {fx::from_int(1), fx{}, fx{}}};
    const bool open_hit = march(open, across, fx{}, fx::from_int(4), fx::ratio(1, 256), fx::ratio(1, 4096)).hit;
    const bool closed_hit = march(closed, across, fx{}, fx::from_int(4), fx::ratio(1, 256), fx::ratio(1, 4096)).hit;
    std::printf("ray across the opening %.2f above the rim: open %s, closed %s\n", above, open_hit ? "hit" : "passes",
                closed_hit ? "hit" : "passes");
    if (above > 0.1) assert_false(open_hit);
    else assert_true(closed_hit);
  }

  // No surface beyond the band: a cell the surface crosses has a corner inside some point's
  // ball, so its centre is within the largest radius and half a cell diagonal of a point.
  const std::vector<Point3> points = to_model(cloud, n);
  Octree tree;
  tree.build(points);
  const double cell = open.cell().raw / 65536.0, diagonal = bounds_of(points).diagonal();
  double radius = band_cells * cell;
  for (double s : local_spacing(points, tree, 0)) radius = std::max(radius, band_spacings * s);
  const double band = radius + cell * std::sqrt(3.0) / 2;
  const CrossingReport c = crossing_report(open, points);
  const CrossingReport cc = crossing_report(closed, points);
  std::printf("farthest zero crossing: open %.2f%%, closed %.2f%% of the diagonal, band %.2f%%\n", 100 * c.farthest,
              100 * cc.farthest, 100 * band / diagonal);
  assert_true(c.farthest * diagonal <= band);
  assert_true(cc.farthest * diagonal > 3 * band);

  // The picture from above and to the side: every pixel that shows a surface shows it within the
  // band of a point, and some pixels look through the opening onto the inside of the bowl.
  const Camera camera = Camera::framing(static_cast<const Field&>(open), fx::from_int(30), fx::from_int(50), 64, 64);
  SurfaceBuffers buffers;
  buffers.resize(64, 64);
  assert_true(render_rows(open, camera, buffers, 0, 64));
  int hits = 0, inside = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const int32_t depth = buffers.depth[size_t(y) * 64 + size_t(x)];
      if (depth == depth_none) continue;
      ++hits;
      const Ray r = camera.ray(fx::from_int(x) + fx::ratio(1, 2), fx::from_int(y) + fx::ratio(1, 2));
      const double t = (depth / 65536.0) / to_d(dot(r.dir, camera.forward()));
      const Point3 p{to_d(r.origin.x) + to_d(r.dir.x) * t, to_d(r.origin.y) + to_d(r.dir.y) * t,
                     to_d(r.origin.z) + to_d(r.dir.z) * t};
      double d2 = 0;
      tree.nearest_one(p, &d2);
      assert_true(std::sqrt(d2) < band);
      // Seen from above, a point of the bowl's inside faces up.
      const int16_t* normal = &buffers.normal[3 * (size_t(y) * 64 + size_t(x))];
      const Point3 nrm{normal[0] / 16384.0, normal[1] / 16384.0, normal[2] / 16384.0};
      if (dot(nrm, p - axis) < -0.5) ++inside;
    }
  std::printf("picture: %d pixels show the surface, %d of them the inside of the bowl\n", hits, inside);
  assert_true(hits > 64 * 64 / 5);
  assert_true(inside > hits / 5);
}

// A sparse body with a fine part (a unit sphere of 600 or 3,000 points, a tube of radius 0.06
// sampled every 0.02 or 0.03): whichever sets the median spacing, the body stays a closed sphere
// without warts or holes, and the tube a tube, with no fin or blob around it.
void test_sparse_body_and_fine_part_both_kept(void**) {
  struct Case {
    size_t body;
    double tube_spacing;
  };
  const double tube_radius = 0.06;
  for (const Case& k : {Case{600, 0.02}, Case{3000, 0.03}})
    for (BuildOptions::Holes holes : {BuildOptions::Holes::automatic, BuildOptions::Holes::close}) {
      PointCloud cloud;
      scan_test::sphere_with_tube(k.body, tube_radius, k.tube_spacing, cloud.points);
      BuildReport report;
      const VoxelGrid grid = build_ok(cloud, options_at(128, holes), &report);
      const Normalization& n = report.normalization;
      const CrossingReport c = crossing_report(grid, to_model(cloud, n));
      std::vector<Triangle> surface;
      extract_zero_set(grid, surface);
      double body_error = 0;
      for (const Triangle& t : surface) {
        const Point3 p = n.to_file(t.a);
        if (p.x < 0.8) body_error = std::max(body_error, std::fabs(norm(p) - 1));
      }
      // Rays down onto the tube and up from below it: they meet its surface, not a fin.
      double tube_error = 0;
      for (double x : {1.1, 1.3, 1.5, 1.7, 1.8})
        for (double side : {1.0, -1.0}) {
          const Point3 from = n.to_model({x, 3 * side, 0});
          const Ray r{{to_fx(from.x), to_fx(from.y), to_fx(from.z)}, {fx{}, to_fx(-side), fx{}}};
          const Hit h = march(grid, r, fx{}, fx::from_int(4), fx::ratio(1, 256), fx::ratio(1, 4096));
          const double y = h.hit ? n.to_file({to_d(h.point.x), to_d(h.point.y), to_d(h.point.z)}).y : 10;
          tube_error = std::max(tube_error, std::fabs(y - side * tube_radius));
        }
      std::printf("sphere of %zu and tube every %.2f, %s: %zu levels, farthest crossing %.2f%%, body radius error "
                  "%.2f%%, tube surface off by %.3f (radius %.2f)\n",
                  k.body, k.tube_spacing, report.open ? "open" : "closed", report.levels.size(), 100 * c.farthest,
                  100 * body_error, tube_error, tube_radius);
      assert_false(report.open);  // a closed scan: its sparse body is covered
      assert_true(c.far_cells.empty());
      assert_true(body_error < 0.02);
      assert_true(tube_error < 0.3 * tube_radius);
    }
}

// The build reports its stages in order, each from 0 towards 1 and never backwards, the long
// ones (normals, fitting: one step per level) in several steps.
void test_progress_in_stages(void**) {
  PointCloud cloud;
  scan_test::fibonacci_sphere(2000, {0, 0, 0}, 1, cloud.points);
  struct Step {
    std::string stage;
    double fraction;
  };
  std::vector<Step> steps;
  VoxelGrid grid;
  BuildReport report;
  std::string problem;
  assert_true(build_volume(cloud, options_at(48, BuildOptions::Holes::automatic), grid, &report,
                           [&](double f, const char* stage) { steps.push_back({stage, f}); }, problem));
  const std::vector<std::string> order{"normals", "fitting", "sampling", "distance"};
  size_t stage = 0, normals = 0, fitting = 0;
  for (size_t i = 0; i < steps.size(); ++i) {
    while (stage < order.size() && steps[i].stage != order[stage]) ++stage;
    assert_true(stage < order.size());
    assert_true(steps[i].fraction >= 0 && steps[i].fraction <= 1);
    if (i > 0 && steps[i - 1].stage == steps[i].stage) assert_true(steps[i].fraction >= steps[i - 1].fraction);
    normals += steps[i].stage == "normals";
    fitting += steps[i].stage == "fitting";
  }
  assert_int_equal(stage, order.size() - 1);
  assert_true(normals >= 3);
  assert_int_equal(fitting, report.levels.size() + 1);
}

// The sampler evaluates the field exactly only in blocks the surface may cross and fills the
// rest from a coarse lattice: the grid must be the one exact evaluation everywhere gives, and
// every sample must have the sign of the exact field.
void test_sampling_skips_only_what_does_not_matter(void**) {
  const std::vector<Point3> points = to_model(g_head, g_head_report.normalization);
  Octree tree;
  tree.build(points);
  std::vector<Point3> normals;
  estimate_normals(points, tree, normal_neighbours, normals);
  orient_normals(points, tree, orientation_neighbours, normals);
  RbfField field;
  std::string problem;
  assert_true(fit_field(points, normals, BuildOptions{}, field, nullptr, {}, problem));
  const Bounds b = bounds_of(points);
  const Point3 margin{model_margin, model_margin, model_margin};
  GridShape shape;
  assert_true(grid_shape({b.lo - margin, b.hi + margin}, 72, shape, problem));
  VoxelGrid grid, exact_grid;
  VoxelizeReport report;
  assert_true(voxelize(field, shape, points, 2, grid, &report, {}, problem));
  assert_true(voxelize(field, shape, points, 2, exact_grid, nullptr, {}, problem, true));
  assert_int_equal(report.components_flipped, 0);
  assert_true(grid.samples() == exact_grid.samples());
  // Every sample below the scan (where the closure of the neck lies, far from any point), every
  // other one elsewhere.
  const Point3 o = shape.origin_model();
  const double h = shape.cell_model();
  size_t inside = 0, checked = 0;
  for (uint32_t k = 0; k < grid.nz(); ++k)
    for (uint32_t j = 0; j < grid.ny(); ++j)
      for (uint32_t i = 0; i < grid.nx(); ++i) {
        const Point3 p = o + Point3{i * h, j * h, k * h};
        if (p.y > b.lo.y && (i % 2 || j % 2 || k % 2)) continue;
        const double exact = field.value(p);
        assert_true((exact < 0) == (grid.at(i, j, k).raw < 0));
        inside += exact < 0;
        ++checked;
      }
  assert_true(inside > checked / 20);
}

void test_same_result_on_any_thread_count(void**) {
  BuildOptions one;
  one.resolution = 32;
  one.threads = 1;
  BuildOptions three = one;
  three.threads = 3;
  assert_true(build_ok(g_head, one).samples() == build_ok(g_head, three).samples());
}

void test_options_refused(void**) {
  VoxelGrid grid;
  std::string error;
  BuildOptions o;
  for (uint32_t res : {0u, 1u, 1025u}) {
    o.resolution = res;
    assert_false(build_volume_from_file(head_path, o, grid, nullptr, {}, error));
    assert_true(error == head_path + ": resolution " + std::to_string(res) + " is out of range (2..1024)");
  }
  o = {};
  o.support = -0.1;
  assert_false(build_volume_from_file(head_path, o, grid, nullptr, {}, error));
  o.support = std::nan("");
  assert_false(build_volume_from_file(head_path, o, grid, nullptr, {}, error));
  o = {};
  o.levels = 17;
  assert_false(build_volume_from_file(head_path, o, grid, nullptr, {}, error));
  assert_true(error.find("levels 17 is out of range") != std::string::npos);
  // A near-cube at 1024 would exceed the .fvol sample limit: refused before any fitting.
  PointCloud cube;
  scan_test::fibonacci_sphere(200, {0, 0, 0}, 1, cube.points);
  o = {};
  o.resolution = 1024;
  std::string problem;
  assert_false(build_volume(cube, o, grid, nullptr, {}, problem));
  assert_true(problem.find("more than the .fvol limit") != std::string::npos);
  // Explicit support and levels are honoured.
  o = {};
  o.resolution = 32;
  o.levels = 2;
  o.support = 0.1;
  BuildReport report;
  build_ok(cube, o, &report);
  assert_int_equal(report.levels.size(), 2);
  const double diagonal = bounds_of(to_model(cube, report.normalization)).diagonal();
  assert_true(std::fabs(report.levels[1].support - 0.1 * diagonal) < 1e-12);
  assert_true(std::fabs(report.levels[0].support - 0.2 * diagonal) < 1e-12);
}

// --res N is N samples along the box's longest side, for any box and N (the cell is rounded to
// fixed point, which must not add or lose a sample).
void test_resolution_is_the_longest_side(void**) {
  const Bounds boxes[] = {{{-1, -1, -1}, {1, 1, 1}}, {{-1.2, -0.7, -1.1}, {1.2, 1.3, 0.9}}, {{0.3, -3, 2}, {0.9, 2.9, 2.5}}};
  for (const Bounds& box : boxes)
    for (uint32_t res = min_resolution; res <= max_resolution; ++res) {
      GridShape shape;
      std::string problem;
      if (!grid_shape(box, res, shape, problem)) {
        assert_true(problem.find("more than the .fvol limit") != std::string::npos);
        continue;
      }
      const uint32_t longest = std::max({shape.n[0], shape.n[1], shape.n[2]});
      if (longest != res) std::fprintf(stderr, "resolution %u gives %u\n", res, longest);
      assert_int_equal(longest, res);
      // The grid still covers the box to within the rounding of the cell.
      for (int a = 0; a < 3; ++a) {
        const double lo = shape.origin_model()[a], hi = lo + (shape.n[a] - 1) * shape.cell_model();
        assert_true(lo <= box.lo[a] + res * 1e-5 && hi >= box.hi[a] - res * 1e-5);
      }
    }
}

void test_cache(void**) {
  const std::string cache = g_dir + "/cache";
  setenv("XDG_CACHE_HOME", cache.c_str(), 1);
  assert_true(cache_directory() == cache + "/furrow");
  // A point file of our own, so its content is known and can be changed.
  PointCloud sphere;
  scan_test::fibonacci_sphere(300, {0, 0, 0}, 1, sphere.points);
  const std::string input = g_dir + "/ball.xyz";
  furrow_test::write_text(input, scan_test::xyz_text(sphere.points));
  BuildOptions o;
  o.resolution = 32;
  VoxelGrid first, second, third;
  std::string error;
  assert_true(load_or_build_cached(input, o, first, error));
  std::vector<std::string> files = furrow_test::dir_entries(cache + "/furrow");
  assert_int_equal(files.size(), 1);
  const std::string cached = cache + "/furrow/" + files[0];
  // Second time: read from the cache (made unreadable as a point file would not matter).
  assert_true(load_or_build_cached(input, o, second, error));
  assert_true(second.samples() == first.samples());
  // A damaged cache entry is rebuilt and repaired, not trusted.
  std::vector<uint8_t> bytes;
  assert_true(read_scan_file(cached, bytes, error));
  bytes[bytes.size() / 2] ^= 0x55;
  furrow_test::write_bytes(cached, bytes.data(), bytes.size());
  assert_true(load_or_build_cached(input, o, third, error));
  assert_true(third.samples() == first.samples());
  VoxelGrid check;
  assert_true(load_fvol(cached, check, error));
  // Other options or other content: another entry.
  o.resolution = 33;
  assert_true(load_or_build_cached(input, o, third, error));
  assert_int_equal(furrow_test::dir_entries(cache + "/furrow").size(), 2);
  sphere.points[0].x += 1e-9;
  furrow_test::write_text(input, scan_test::xyz_text(sphere.points));
  assert_true(load_or_build_cached(input, o, third, error));
  assert_int_equal(furrow_test::dir_entries(cache + "/furrow").size(), 3);
  // Without XDG_CACHE_HOME the cache is under HOME; an unusable cache only costs a rebuild.
  unsetenv("XDG_CACHE_HOME");
  const std::string home = g_dir + "/home";
  mkdir(home.c_str(), 0755);
  setenv("HOME", home.c_str(), 1);
  assert_true(cache_directory() == home + "/.cache/furrow");
  const std::string blocker = g_dir + "/blocker";
  furrow_test::write_text(blocker, "a file where the cache folder should be");
  setenv("XDG_CACHE_HOME", blocker.c_str(), 1);
  assert_true(load_or_build_cached(input, o, third, error));
  // Errors still name the file.
  assert_false(load_or_build_cached(g_dir + "/nothing.xyz", o, third, error));
  assert_true(error.find(g_dir + "/nothing.xyz: cannot open") == 0);
  unsetenv("XDG_CACHE_HOME");
}

int setup(void**) {
  furrow_test::make_group_dir(nullptr);
  std::string error, problem;
  if (!read_point_file(head_path, g_head, error)) return -1;
  BuildOptions options;
  options.resolution = 64;
  options.holes = BuildOptions::Holes::close;  // as the kiosk shows it: closed under the neck
  return build_volume(g_head, options, g_head_grid, &g_head_report, {}, problem) ? 0 : -1;
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_sphere_radius),
      cmocka_unit_test(test_dense_scan_thinned_to_the_grid),
      cmocka_unit_test(test_head_closed_and_through_points),
      cmocka_unit_test(test_torus_keeps_its_hole),
      cmocka_unit_test(test_sparse_body_and_fine_part_both_kept),
      cmocka_unit_test(test_progress_in_stages),
      cmocka_unit_test(test_fvol_loads_and_marches),
      cmocka_unit_test(test_open_scan_lets_rays_through),
      cmocka_unit_test(test_sampling_skips_only_what_does_not_matter),
      cmocka_unit_test(test_same_result_on_any_thread_count),
      cmocka_unit_test(test_options_refused),
      cmocka_unit_test(test_resolution_is_the_longest_side),
      cmocka_unit_test(test_cache),
  };
  return cmocka_run_group_tests(tests, setup, furrow_test::remove_group_dir);
}
