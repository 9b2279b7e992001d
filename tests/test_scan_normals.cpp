// Normals: estimation and orientation against analytic normals (a torus, which is not
// star-shaped from its centre, an open hemisphere, a thin disc whose faces are each other's
// neighbours, given normals turned outward); the normals a mesh brings (faces of OFF, OBJ and PLY
// give area-weighted vertex normals, corner orders that disagree are turned, inward pieces turned
// outward, and the build says so); and, on the shared scans with their faces removed (or the
// kitten without its normals), estimated normals that agree with the file's own.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "scan/scan.hpp"
#include "tests/support/scan_points.hpp"
#include "tests/support/splitmix64.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::scan;
using furrow_test::SplitMix64;

namespace {

void test_normals_estimated_and_oriented(void**) {
  // A torus is not star-shaped from its centre: orientation must really propagate.
  std::vector<Point3> p, truth;
  scan_test::torus_points(90, 30, 1, 0.35, p, &truth);
  Octree tree;
  tree.build(p);
  std::vector<Point3> n;
  estimate_normals(p, tree, 12, n, 2);
  for (size_t i = 0; i < p.size(); ++i) assert_true(std::fabs(dot(n[i], truth[i])) > 0.98);
  orient_normals(p, tree, 12, n);
  for (size_t i = 0; i < p.size(); ++i) assert_true(dot(n[i], truth[i]) > 0.98);

  // An open, unevenly sampled patch (half a sphere) is oriented outward too.
  std::vector<Point3> hemi, hemi_truth, all, all_truth;
  scan_test::fibonacci_sphere(3000, {0.2, 0.1, 0}, 2, all, &all_truth);
  for (size_t i = 0; i < all.size(); ++i)
    if (all_truth[i].y > -0.2) {
      hemi.push_back(all[i]);
      hemi_truth.push_back(all_truth[i]);
    }
  tree.build(hemi);
  estimate_normals(hemi, tree, 12, n, 1);
  orient_normals(hemi, tree, 12, n);
  for (size_t i = 0; i < hemi.size(); ++i) assert_true(dot(n[i], hemi_truth[i]) > 0.97);
}

// Points on both faces of a thin disc (like a rabbit's ear) are each other's nearest
// neighbours, and their normals are just as parallel as along a face: orientation must go
// round the rim, not straight through the disc.
void test_normals_on_a_thin_disc(void**) {
  // A disc of radius R with a rounded rim of radius c, 6000 points: the faces 0.08 apart, the
  // spacing about 0.035, so a point's nearest neighbours reach the other face.
  const double R = 1, c = 0.04;
  const double face_area = M_PI * R * R, rim_area = 2 * M_PI * (M_PI * R * c + 2 * c * c);
  SplitMix64 rng{41};
  std::vector<Point3> p, truth;
  while (p.size() < 6000) {
    if (rng.uniform(0, 2 * face_area + rim_area) < 2 * face_area) {
      const double r = R * std::sqrt(rng.uniform(0, 1)), a = rng.uniform(0, 2 * M_PI);
      const double side = p.size() % 2 ? 1 : -1;
      p.push_back({r * std::cos(a), r * std::sin(a), side * c});
      truth.push_back({0, 0, side});
    } else {
      const double u = rng.uniform(0, 2 * M_PI), v = rng.uniform(-M_PI / 2, M_PI / 2);
      if (rng.uniform(0, R + c) > R + c * std::cos(v)) continue;  // area element (R + c cos v)
      const Point3 n{std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v)};
      p.push_back(Point3{R * std::cos(u), R * std::sin(u), 0} + n * c);
      truth.push_back(n);
    }
  }
  Octree tree;
  tree.build(p);
  std::vector<Point3> normals;
  estimate_normals(p, tree, normal_neighbours, normals, 2);
  orient_normals(p, tree, orientation_neighbours, normals);
  // A normal more than 120 degrees off is flipped (a PCA normal up to 90 degrees off, where the
  // rim is sharper than the sampling, is an estimation error, not an orientation one).
  size_t flipped = 0, faces = 0, faces_flipped = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    flipped += dot(normals[i], truth[i]) < -0.5;
    if (std::fabs(truth[i].z) == 1) {
      ++faces;
      faces_flipped += dot(normals[i], truth[i]) < 0;
    }
  }
  std::printf("thin disc: %zu of %zu normals flipped, %zu of %zu on the faces point inward\n", flipped, p.size(),
              faces_flipped, faces);
  assert_true(flipped <= p.size() / 100);
}

void test_given_normals_turned_outward(void**) {
  std::vector<Point3> p, n;
  scan_test::fibonacci_sphere(500, {1, 2, 3}, 0.5, p, &n);
  std::vector<Point3> inward = n;
  for (Point3& v : inward) v = -v;
  assert_true(make_normals_outward(p, inward));
  for (size_t i = 0; i < p.size(); ++i) assert_true(dot(inward[i], n[i]) > 0.999);
  std::vector<Point3> outward = n;
  assert_false(make_normals_outward(p, outward));
  assert_true(outward == n);
}


const std::string models = std::string(FURROW_SHARED_DATA) + "/models/";

PointCloud read_ok(const std::string& path) {
  PointCloud c;
  assert_true(scan_test::read_or_report(path, c));
  return c;
}

// An octahedron around `centre` as an OFF text, with every face's corner order as given by
// `reverse` (bit f set: face f listed inward).
std::string octahedron_off(unsigned reverse) {
  static const int faces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  std::string s = "OFF\n6 8 0\n1 0 0\n-1 0 0\n0 1 0\n0 -1 0\n0 0 1\n0 0 -1\n";
  for (int f = 0; f < 8; ++f) {
    const int* v = faces[f];
    s += (reverse >> f) & 1 ? "3 " + std::to_string(v[0]) + " " + std::to_string(v[2]) + " " + std::to_string(v[1]) + "\n"
                            : "3 " + std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
  }
  return s;
}

PointCloud parse_ok(const std::string& text, PointFormat format) {
  PointCloud c;
  std::string problem;
  const bool ok = parse_points(reinterpret_cast<const uint8_t*>(text.data()), text.size(), format, c, problem);
  if (!ok) std::fprintf(stderr, "unexpected problem: %s\n", problem.c_str());
  assert_true(ok);
  return c;
}

void test_face_normals_made_consistent(void**) {
  // The file's majority order wins and the minority is turned; a piece listed inward is turned
  // outward as a whole. Either way every vertex normal points away from the centre.
  for (unsigned reverse : {0u, 0x05u, 0xfeu, 0xffu}) {
    PointCloud c = parse_ok(octahedron_off(reverse), PointFormat::off);
    assert_int_equal(c.faces.size(), 8);
    std::vector<Point3> normals;
    std::vector<uint8_t> has;
    MeshReport r;
    mesh_normals(c.points, c.faces, normals, has, r);
    const size_t reversed = size_t(__builtin_popcount(reverse));
    assert_int_equal(r.faces_turned, std::min(reversed, 8 - reversed));
    assert_int_equal(r.pieces, 1);
    assert_int_equal(r.pieces_turned, reversed > 4 ? 1 : 0);
    assert_int_equal(r.boundary_edges, 0);
    assert_int_equal(r.points_without_faces, 0);
    for (size_t i = 0; i < c.points.size(); ++i) assert_true(dot(normals[i], c.points[i]) > 0.999);
  }
}

// The same mesh as OBJ (1-based, negative and v/vt/vn corners, a quad) and as binary PLY in
// both byte orders with colours and extra properties: the same faces and the same normals.
void test_faces_in_every_format(void**) {
  const PointCloud off = parse_ok(octahedron_off(0), PointFormat::off);
  std::string obj = "# an octahedron\nv 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\nvt 0 0\nvn 0 0 1\n";
  static const int faces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int f = 0; f < 8; ++f) {
    const int* v = faces[f];
    if (f == 0) obj += "f " + std::to_string(v[0] + 1) + "/1/1 " + std::to_string(v[1] + 1) + "//1 " + std::to_string(v[2] - 6) + "\n";
    else obj += "f " + std::to_string(v[0] + 1) + " " + std::to_string(v[1] + 1) + " " + std::to_string(v[2] + 1) + "\n";
  }
  const PointCloud o = parse_ok(obj, PointFormat::obj);
  assert_int_equal(o.faces.size(), 8);
  for (size_t f = 0; f < 8; ++f)
    for (int k = 0; k < 3; ++k) assert_int_equal(o.faces[f].v[k], off.faces[f].v[k]);
  // A quad is two triangles of a fan.
  const PointCloud quad = parse_ok("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n", PointFormat::obj);
  assert_int_equal(quad.faces.size(), 2);

  for (bool big : {false, true}) {
    std::string ply = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                      " 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
                      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float confidence\n"
                      "element face 8\nproperty list uchar uint vertex_indices\nproperty uchar flags\nend_header\n";
    auto put = [&](const void* p, size_t n) {
      const char* c = static_cast<const char*>(p);
      for (size_t i = 0; i < n; ++i) ply += big ? c[n - 1 - i] : c[i];
    };
    for (const Point3& p : off.points) {
      for (int a = 0; a < 3; ++a) {
        const float v = float(p[a]);
        put(&v, 4);
      }
      const uint8_t rgb[3] = {200, 100, 50};
      ply.append(reinterpret_cast<const char*>(rgb), 3);
      const float confidence = 0.5f;
      put(&confidence, 4);
    }
    for (const Face& f : off.faces) {
      ply += char(3);
      for (uint32_t v : f.v) put(&v, 4);
      ply += char(7);
    }
    const PointCloud p = parse_ok(ply, PointFormat::ply);
    assert_int_equal(p.points.size(), 6);
    assert_int_equal(p.faces.size(), 8);
    for (size_t f = 0; f < 8; ++f)
      for (int k = 0; k < 3; ++k) assert_int_equal(p.faces[f].v[k], off.faces[f].v[k]);
  }
}

// The build takes the faces' normals and says so; a mesh whose faces were shuffled into both
// orders gives the same grid as the consistent one.
void test_build_uses_face_normals(void**) {
  PointCloud head = read_ok(models + "head.off");
  assert_int_equal(head.faces.size(), 2918);
  BuildOptions options;
  options.resolution = 48;
  options.holes = BuildOptions::Holes::close;
  BuildReport report;
  furrow::VoxelGrid grid, mixed_grid;
  std::string problem;
  assert_true(build_volume(head, options, grid, &report, {}, problem));
  assert_true(report.normals_from_faces);
  assert_false(report.normals_from_file);
  assert_int_equal(report.mesh.points_without_faces, 0);
  assert_int_equal(report.mesh.faces_turned, 0);
  assert_int_equal(report.mesh.boundary_edges, 58);  // the neck's rim
  assert_string_equal(describe_normals(report).c_str(), "normals from the faces, 1 piece turned outward");

  PointCloud mixed = head;
  for (size_t f = 0; f < mixed.faces.size(); f += 3) std::swap(mixed.faces[f].v[1], mixed.faces[f].v[2]);
  BuildReport mixed_report;
  assert_true(build_volume(mixed, options, mixed_grid, &mixed_report, {}, problem));
  assert_int_equal(mixed_report.mesh.faces_turned, (mixed.faces.size() + 2) / 3);
  assert_true(mixed_grid.samples() == grid.samples());
  std::printf("head: %s; with every third face reversed: %s\n", describe_normals(report).c_str(),
              describe_normals(mixed_report).c_str());

  // Faces that name a vertex the file does not have: one line naming it.
  PointCloud c;
  const std::string bad = "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 9\n";
  assert_false(parse_points(reinterpret_cast<const uint8_t*>(bad.data()), bad.size(), PointFormat::off, c, problem));
  assert_string_equal(problem.c_str(), "line 7: face corner 9 out of range (4 vertices)");
  const std::string bad_obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
  assert_false(parse_points(reinterpret_cast<const uint8_t*>(bad_obj.data()), bad_obj.size(), PointFormat::obj, c, problem));
  assert_string_equal(problem.c_str(), "line 4: face corner 4 out of range (3 vertices)");
  // A header that promises more faces than the file holds.
  const std::string short_off = "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n";
  assert_false(parse_points(reinterpret_cast<const uint8_t*>(short_off.data()), short_off.size(), PointFormat::off, c, problem));
  assert_string_equal(problem.c_str(), "truncated: 1 of 3 faces");
}

// Estimated normals on the shared scans as bare points against the file's own (the faces' for
// head and bunny, the given ones for the kitten): at least 99% within 30 degrees, none flipped.
void test_estimated_normals_agree_with_the_files(void**) {
  for (const char* name : {"head.off", "kitten.xyz", "bunny.obj"}) {
    PointCloud c = read_ok(models + name);
    CleanReport clean;
    std::string problem;
    assert_true(clean_points(c, clean, problem));
    const Normalization n = normalization_for(bounds_of(c.points));
    std::vector<Point3> points;
    for (const Point3& p : c.points) points.push_back(n.to_model(p));
    std::vector<Point3> reference = c.normals;
    if (reference.empty()) {
      std::vector<uint8_t> has;
      MeshReport mesh;
      mesh_normals(points, c.faces, reference, has, mesh);
    }
    Octree tree;
    tree.build(points);
    std::vector<Point3> estimated;
    estimate_oriented_normals(points, tree, estimated, 0);
    const NormalAgreement a = compare_normals(reference, estimated);
    std::printf("%s: %.2f%% of %zu normals within 30 degrees, %zu flipped\n", name,
                100.0 * double(a.within_30_degrees) / double(a.points), a.points, a.flipped);
    assert_int_equal(a.points, points.size());
    assert_true(double(a.within_30_degrees) >= 0.99 * double(a.points));
    assert_int_equal(a.flipped, 0);
  }
}

// Bad scans: a one-line error or the documented fallback, never a crash or a silent blob.
void test_bad_scans(void**) {
  BuildOptions options;
  options.resolution = 40;
  furrow::VoxelGrid grid;
  BuildReport report;
  std::string problem;
  // All points on a plane: a patch (open: the closed fit is a slab, most of it beyond the points).
  PointCloud plane;
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j) plane.points.push_back({i * 0.1, j * 0.1, 2.0});
  assert_true(build_volume(plane, options, grid, &report, {}, problem));
  assert_true(report.open);
  std::vector<Triangle> surface;
  extract_zero_set(grid, surface);
  // Within the band around the plane (its largest ball, half a cell diagonal), no blob.
  const double z = report.normalization.to_model({0, 0, 2.0}).z, cell = grid.cell().raw / 65536.0;
  std::vector<Point3> model;
  for (const Point3& p : plane.points) model.push_back(report.normalization.to_model(p));
  Octree tree;
  tree.build(model);
  double band = band_cells * cell;
  for (double sp : local_spacing(model, tree, 0)) band = std::max(band, band_spacings * sp);
  double thickest = 0;
  for (const Triangle& t : surface) thickest = std::max(thickest, std::fabs(t.a.z - z));
  std::printf("plane: %zu triangles, at most %.3f from the plane (cell %.3f)\n", surface.size(), thickest, cell);
  assert_true(surface.size() > 1000);
  assert_true(thickest < band + cell * std::sqrt(3.0) / 2);
  // A single point, identical points, points on a line.
  PointCloud one;
  one.points.push_back({1, 2, 3});
  assert_false(build_volume(one, options, grid, &report, {}, problem));
  assert_string_equal(problem.c_str(), "only 1 point (at least 10 needed)");
  // A NaN coordinate in any format names its line or vertex.
  PointCloud c;
  const std::string nan_xyz = "0 0 0\n1 nan 0\n";
  assert_false(parse_points(reinterpret_cast<const uint8_t*>(nan_xyz.data()), nan_xyz.size(), PointFormat::xyz, c, problem));
  assert_string_equal(problem.c_str(), "line 2: non-finite number 'nan'");
  // A PLY header that promises more faces than the body holds.
  std::string ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face 5\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  assert_false(parse_points(reinterpret_cast<const uint8_t*>(ply.data()), ply.size(), PointFormat::ply, c, problem));
  assert_string_equal(problem.c_str(), "truncated: 1 of 5 faces");
  // ... and in binary, where a corner beyond the vertices is named by its face.
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  bin.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
  const int32_t corners[3] = {0, 1, 7};
  bin += char(3);
  bin.append(reinterpret_cast<const char*>(corners), sizeof corners);
  assert_false(parse_points(reinterpret_cast<const uint8_t*>(bin.data()), bin.size(), PointFormat::ply, c, problem));
  assert_string_equal(problem.c_str(), "face 0: face corner 7 out of range (3 vertices)");
  bin.resize(bin.size() - 13);
  bin += char(3);
  const int32_t good[3] = {0, 1, 2};
  bin.append(reinterpret_cast<const char*>(good), sizeof good);
  assert_false(parse_points(reinterpret_cast<const uint8_t*>(bin.data()), bin.size(), PointFormat::ply, c, problem));
  assert_string_equal(problem.c_str(), "truncated: 1 of 2 faces");
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_normals_estimated_and_oriented),
      cmocka_unit_test(test_normals_on_a_thin_disc),
      cmocka_unit_test(test_given_normals_turned_outward),
      cmocka_unit_test(test_face_normals_made_consistent),
      cmocka_unit_test(test_faces_in_every_format),
      cmocka_unit_test(test_build_uses_face_normals),
      cmocka_unit_test(test_estimated_normals_agree_with_the_files),
      cmocka_unit_test(test_bad_scans),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
