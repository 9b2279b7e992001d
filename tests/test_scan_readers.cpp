// Point file readers on the real scans in ../shared/data/models, on the same points rewritten in
// every other supported layout (PLY ascii / binary little and big endian with assorted property
// types, PWN, XYZ, OFF and OBJ variants), and on malformed files: each problem is reported with
// its line or vertex, never a crash or a huge allocation. Also the clean-up before fitting
// (too few, identical, collinear, duplicate points).
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "scan/scan.hpp"
#include "tests/support/sanitizer.hpp"
#include "tests/support/files.hpp"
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

namespace {

const std::string models = std::string(FURROW_SHARED_DATA) + "/models/";
const std::string& g_dir = furrow_test::group_dir();

bool contains(const std::string& s, const char* what) { return s.find(what) != std::string::npos; }

PointCloud read_ok(const std::string& path) {
  PointCloud c;
  assert_true(scan_test::read_or_report(path, c));
  return c;
}

// Parses `text` as `format`; returns the problem (empty when it parsed).
std::string problem_of(const std::string& text, PointFormat format) {
  PointCloud c;
  std::string problem;
  if (parse_points(reinterpret_cast<const uint8_t*>(text.data()), text.size(), format, c, problem)) return {};
  assert_true(c.points.empty());  // nothing half-read is handed back
  assert_true(problem.find('\n') == std::string::npos);
  return problem;
}

void expect_bounds(const PointCloud& c, Point3 lo, Point3 hi) {
  const Bounds b = bounds_of(c.points);
  for (int a = 0; a < 3; ++a) {
    assert_true(std::fabs(b.lo[a] - lo[a]) < 1e-9);
    assert_true(std::fabs(b.hi[a] - hi[a]) < 1e-9);
  }
}

// The three real scans, with counts, first points and boxes taken from the files themselves.
void test_real_files(void**) {
  const PointCloud head = read_ok(models + "head.off");
  assert_int_equal(head.points.size(), 1487);
  assert_true(head.normals.empty());
  assert_true(head.points[0] == (Point3{-0.060950, 6.592999, -3.808090}));
  expect_bounds(head, {-7.286800, -0.054000, -4.558721}, {6.708480, 17.360001, 4.570251});

  const PointCloud kitten = read_ok(models + "kitten.xyz");
  assert_int_equal(kitten.points.size(), 5210);
  assert_int_equal(kitten.normals.size(), 5210);
  assert_true(kitten.points[0] == (Point3{-0.0721898, -0.159749, -0.108444}));
  assert_true(kitten.normals[0] == (Point3{0.340472, 0.937712, -0.0690972}));
  expect_bounds(kitten, {-0.325311, -0.499731, -0.29561}, {0.325692, 0.4989, 0.294955});

  const PointCloud bunny = read_ok(models + "bunny.obj");
  assert_int_equal(bunny.points.size(), 34835);
  assert_true(bunny.normals.empty());
  assert_true(bunny.points[0] == (Point3{0.296502, -0.907931, 0.450151}));
  expect_bounds(bunny, {-1, -0.991233, -0.775047}, {1, 0.991233, 0.775047});
}

// ---------------------------------------------------------------------------------------------
// PLY written by the test itself, in every layout the reader claims to support.

enum class Layout { ascii, little, big };

void put(std::string& out, const void* p, size_t n, bool swap) {
  const char* c = static_cast<const char*>(p);
  for (size_t i = 0; i < n; ++i) out += swap ? c[n - 1 - i] : c[i];
}

std::string ply_text(const PointCloud& c, Layout layout, bool double_xyz, bool with_extras) {
  const bool normals = !c.normals.empty();
  std::string s = "ply\n";
  s += layout == Layout::ascii ? "format ascii 1.0\n"
                               : (layout == Layout::little ? "format binary_little_endian 1.0\n" : "format binary_big_endian 1.0\n");
  s += "comment written by test_scan_readers\n";
  if (with_extras) s += "element camera 2\nproperty float focal\nproperty list uchar int ids\n";
  s += "element vertex " + std::to_string(c.points.size()) + "\n";
  const char* t = double_xyz ? "double" : "float";
  if (with_extras) s += "property uchar red\n";
  s += std::string("property ") + t + " x\nproperty " + t + " y\nproperty " + t + " z\n";
  if (normals) s += "property float nx\nproperty float ny\nproperty float nz\n";
  if (with_extras) s += "property int16 quality\n";
  s += "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const bool swap = layout == Layout::big;
  if (layout == Layout::ascii) {
    char line[256];
    if (with_extras) s += "1.5 2 7 9\n2.5 0\n";
    for (size_t i = 0; i < c.points.size(); ++i) {
      const Point3& p = c.points[i];
      if (with_extras) s += "200 ";
      std::snprintf(line, sizeof line, "%.17g %.17g %.17g", p.x, p.y, p.z);
      s += line;
      if (normals) {
        std::snprintf(line, sizeof line, " %.9g %.9g %.9g", float(c.normals[i].x), float(c.normals[i].y),
                      float(c.normals[i].z));
        s += line;
      }
      if (with_extras) s += " -3";
      s += "\n";
    }
    s += "3 0 1 2\n";
    return s;
  }
  if (with_extras)
    for (int cam = 0; cam < 2; ++cam) {
      const float focal = 1.5f;
      put(s, &focal, 4, swap);
      const uint8_t n = uint8_t(cam == 0 ? 2 : 0);
      put(s, &n, 1, swap);
      for (int32_t k = 0; k < n; ++k) put(s, &k, 4, swap);
    }
  for (size_t i = 0; i < c.points.size(); ++i) {
    if (with_extras) {
      const uint8_t red = 200;
      put(s, &red, 1, swap);
    }
    for (int a = 0; a < 3; ++a) {
      if (double_xyz) {
        const double v = c.points[i][a];
        put(s, &v, 8, swap);
      } else {
        const float v = float(c.points[i][a]);
        put(s, &v, 4, swap);
      }
    }
    if (normals)
      for (int a = 0; a < 3; ++a) {
        const float v = float(c.normals[i][a]);
        put(s, &v, 4, swap);
      }
    if (with_extras) {
      const int16_t q = -3;
      put(s, &q, 2, swap);
    }
  }
  const uint8_t three = 3;
  put(s, &three, 1, swap);
  for (int32_t k = 0; k < 3; ++k) put(s, &k, 4, swap);
  return s;
}

void expect_same(const PointCloud& got, const PointCloud& want, bool exact, bool normals) {
  assert_int_equal(got.points.size(), want.points.size());
  assert_int_equal(got.normals.size(), normals ? want.points.size() : 0);
  for (size_t i = 0; i < want.points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const double w = exact ? want.points[i][a] : double(float(want.points[i][a]));
      assert_true(got.points[i][a] == w);
      if (normals) assert_true(std::fabs(got.normals[i][a] - want.normals[i][a]) < 1e-6);
    }
  }
}

void test_ply_layouts(void**) {
  const PointCloud head = read_ok(models + "head.off");
  const PointCloud kitten = read_ok(models + "kitten.xyz");
  for (Layout layout : {Layout::ascii, Layout::little, Layout::big})
    for (bool dbl : {false, true})
      for (bool extras : {false, true}) {
        const std::string path = g_dir + "/layout.ply";
        furrow_test::write_text(path, ply_text(head, layout, dbl, extras));
        expect_same(read_ok(path), head, dbl || layout == Layout::ascii, false);
        furrow_test::write_text(path, ply_text(kitten, layout, dbl, extras));
        expect_same(read_ok(path), kitten, dbl || layout == Layout::ascii, true);
      }
}

void test_truncated_binary_ply(void**) {
  const PointCloud kitten = read_ok(models + "kitten.xyz");
  const std::string full = ply_text(kitten, Layout::little, false, true);
  const size_t header_end = full.find("end_header\n") + 11;
  // Cut anywhere in the body (before the face list): always "truncated", never a crash.
  const size_t face_bytes = 1 + 12;
  for (size_t cut = header_end; cut < full.size() - face_bytes; cut += 997) {
    const std::string p = problem_of(full.substr(0, cut), PointFormat::ply);
    assert_true(contains(p, "truncated"));
  }
  assert_true(contains(problem_of(full.substr(0, header_end - 11), PointFormat::ply), "no end_header"));
  // A header that claims a billion vertices over a short body is refused before any allocation.
  std::string liar = "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\n"
                     "property float y\nproperty float z\nend_header\n" + std::string(120, '\0');
  assert_true(contains(problem_of(liar, PointFormat::ply), "truncated: binary vertex data holds 10 of 1000000000"));
  std::string ascii_liar = "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
                           "property float z\nend_header\n1 2 3\n";
  assert_true(contains(problem_of(ascii_liar, PointFormat::ply), "truncated: 1 of 4000000000 vertices"));
}

void test_bad_ply(void**) {
  const std::string h = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n";
  assert_true(contains(problem_of("plyx\n", PointFormat::ply), "not a PLY file"));
  assert_true(contains(problem_of(h + "end_header\n1 2\n", PointFormat::ply), "lacks x, y or z"));
  assert_true(contains(problem_of(h + "property float z\nend_header\n1 2 nan\n", PointFormat::ply), "non-finite"));
  assert_true(contains(problem_of(h + "property float z\nend_header\n1 2 zz\n", PointFormat::ply), "not a number"));
  assert_true(contains(problem_of(h + "property quad z\nend_header\n", PointFormat::ply), "unknown property type"));
  assert_true(contains(problem_of("ply\nelement vertex 1\nproperty float x\nend_header\n", PointFormat::ply), "no format"));
  assert_true(contains(problem_of("ply\nformat binary_middle_endian 1.0\n", PointFormat::ply), "unknown PLY format"));
  assert_true(contains(problem_of("ply\nformat ascii 1.0\nelement face 0\nend_header\n", PointFormat::ply), "no vertex element"));
  // A non-finite binary coordinate names its vertex.
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                    "property float z\nend_header\n";
  const float v[6] = {1, 2, 3, 4, INFINITY, 6};
  bin.append(reinterpret_cast<const char*>(v), sizeof v);
  assert_true(contains(problem_of(bin, PointFormat::ply), "vertex 1: non-finite"));
}

// ---------------------------------------------------------------------------------------------

void test_text_variants(void**) {
  PointCloud c;
  std::string problem;
  auto parse = [&](const std::string& text, PointFormat f) {
    const bool ok = parse_points(reinterpret_cast<const uint8_t*>(text.data()), text.size(), f, c, problem);
    if (!ok) std::fprintf(stderr, "unexpected: %s\n", problem.c_str());
    assert_true(ok);
  };
  // OFF: comments, counts on the header line, CRLF, NOFF normals, COFF colours.
  parse("# a comment\nOFF 3 1 0\r\n1 2 3\r\n# in between\n4 5 6\n7 8 9 # trailing\n3 0 1 2\n", PointFormat::off);
  assert_int_equal(c.points.size(), 3);
  assert_true(c.points[2] == (Point3{7, 8, 9}));
  parse("NOFF\n2 0 0\n1 2 3 0 0 1\n4 5 6 1 0 0\n", PointFormat::off);
  assert_int_equal(c.normals.size(), 2);
  assert_true(c.normals[1] == (Point3{1, 0, 0}));
  parse("COFF\n1 0 0\n1 2 3 255 0 0 255\n", PointFormat::off);
  assert_true(c.normals.empty() && c.points[0] == (Point3{1, 2, 3}));
  // OBJ: weights, vertex colours, normals and faces are not points.
  parse("# obj\nmtllib x.mtl\nv 1 2 3\nv 4 5 6 1.0\nv +7 8e0 -9 0.5 0.5 0.5\nvn 0 0 1\nvt 0 1\nf 1 2 3\n", PointFormat::obj);
  assert_int_equal(c.points.size(), 3);
  assert_true(c.points[2] == (Point3{7, 8, -9}));
  // XYZ / PWN: an optional count line, blank lines, comments, six columns carry normals.
  parse("3\n1 2 3\n\n4 5 6\n# skip\n7 8 9\n", PointFormat::xyz);
  assert_int_equal(c.points.size(), 3);
  assert_true(c.normals.empty());
  parse("1 2 3 0 0 1\n4 5 6 0 1 0\n", PointFormat::pwn);
  assert_int_equal(c.normals.size(), 2);
}

void test_bad_text_files(void**) {
  // Every problem names where it is.
  assert_true(contains(problem_of("", PointFormat::xyz), "empty file"));
  assert_true(contains(problem_of(" \n\t\n", PointFormat::off), "empty file"));
  assert_true(contains(problem_of("1 2 3\n4 5 nan\n", PointFormat::xyz), "line 2: non-finite"));
  assert_true(contains(problem_of("1 2 3\n4 5 -inf\n", PointFormat::xyz), "line 2: non-finite"));
  assert_true(contains(problem_of("1 2 3\n4 5 1e999\n", PointFormat::xyz), "line 2: number beyond the floating-point range '1e999'"));
  assert_true(contains(problem_of("1 2 3\n4 5 1e-999\n", PointFormat::xyz), "line 2: number beyond the floating-point range"));
  assert_true(contains(problem_of("1 2 3\n4 5 6x\n", PointFormat::xyz), "line 2: not a number: '6x'"));
  assert_true(contains(problem_of("1 2 3\n4 5 6 7\n", PointFormat::xyz), "line 2: expected 3 or 6 numbers, found 4"));
  assert_true(contains(problem_of("1 2 3\n1 2 3 0 0 1\n", PointFormat::xyz), "line 2: 6 numbers, but line 1 has 3"));
  assert_true(contains(problem_of("v 1 2 3\nv 1 2\n", PointFormat::obj), "line 2: expected 3 numbers, found 2"));
  assert_true(contains(problem_of("f 1 2 3\n", PointFormat::obj), "no vertices"));
  assert_true(contains(problem_of("OFF\n3 1 0\n1 2 3\n4 5 6\n", PointFormat::off), "truncated: 2 of 3 vertices"));
  assert_true(contains(problem_of("PLY\n", PointFormat::off), "expected an OFF header"));
  assert_true(contains(problem_of("OFF\n0 0 0\n", PointFormat::off), "no points"));
  assert_true(contains(problem_of("OFF\nx 0 0\n", PointFormat::off), "bad vertex count"));
  assert_true(contains(problem_of("4OFF\n1 0 0\n1 2 3 4\n", PointFormat::off), "unsupported OFF variant"));
  assert_true(contains(problem_of("OFF BINARY\n", PointFormat::off), "binary OFF"));
  assert_true(contains(problem_of("OFF\n1 0 0\n1 inf 3\n", PointFormat::off), "line 3: non-finite"));
  // Binary garbage is a complaint, not a crash.
  std::string garbage;
  furrow_test::SplitMix64 rng{5};
  for (int i = 0; i < 4096; ++i) garbage += char(rng.next());
  for (PointFormat f : {PointFormat::off, PointFormat::obj, PointFormat::xyz, PointFormat::ply}) problem_of(garbage, f);
}

void test_file_errors_name_the_file(void**) {
  PointCloud c;
  std::string error;
  assert_false(read_point_file(g_dir + "/scan.stl", c, error));
  assert_true(contains(error, "/scan.stl: unknown extension"));
  assert_false(read_point_file(g_dir + "/missing.xyz", c, error));
  assert_true(contains(error, "/missing.xyz: cannot open"));
  const std::string empty = g_dir + "/empty.ply";
  furrow_test::write_text(empty, "");
  assert_false(read_point_file(empty, c, error));
  assert_true(error == empty + ": empty file");
  const std::string bad = g_dir + "/bad.XYZ";  // extensions in any case
  furrow_test::write_text(bad, "1 2 3\n1 2 nan\n");
  assert_false(read_point_file(bad, c, error));
  assert_true(error == bad + ": line 2: non-finite number 'nan'");
  assert_true(point_format_of("a/b.c/scan") == PointFormat::unknown);
  assert_true(point_format_of("scan.Ply") == PointFormat::ply);
}

// Huge files are read as a stream: the first bad line is reported as soon as it is read, and
// memory does not grow with the file. Each file here is 2 GB, sparse (a hole costs no disk), so
// a reader that took the file whole would need 2 GB before it could say anything.
long peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss / 1024;
}

std::string sparse_file(const std::string& name, const std::string& head, off_t size) {
  const std::string path = g_dir + "/" + name;
  furrow_test::write_text(path, head);
  assert_int_equal(truncate(path.c_str(), size), 0);
  return path;
}

void test_huge_files_fail_at_once(void**) {
  const off_t two_gb = off_t(2) << 30;
  PointCloud c;
  std::string error;
  const std::string bad_line = sparse_file("bad.xyz", "1 2 3\nthis is not a point\n", two_gb);
  assert_false(read_point_file(bad_line, c, error));
  assert_true(error == bad_line + ": line 2: expected 3 or 6 numbers, found 5");
  // Zeros with no line end: one line of 2 GB, refused once it passes the longest line allowed.
  const std::string no_lines = sparse_file("zeros.xyz", "1 2 3\n", two_gb);
  assert_false(read_point_file(no_lines, c, error));
  assert_true(error == no_lines + ": line 2: longer than 1048576 bytes (not a point file?)");
  const std::string obj = sparse_file("zeros.obj", "v 1 2 3\n", two_gb);
  assert_false(read_point_file(obj, c, error));
  assert_true(contains(error, ": line 2: longer than 1048576 bytes"));
  // A binary PLY whose header declares more points than a build holds, with the bytes for them
  // there: refused from its header, before any vertex is read.
  const std::string ply = sparse_file("many.ply",
                                      "ply\nformat binary_little_endian 1.0\nelement vertex 100000000\n"
                                      "property float x\nproperty float y\nproperty float z\nend_header\n",
                                      two_gb);
  assert_false(read_point_file(ply, c, error));
  std::printf("%s\n", error.c_str());
  assert_true(contains(error, ": more than 40000000 points (the most one build holds in memory)"));
  std::printf("peak memory after reading four 2 GB files: %ld MB\n", peak_rss_mb());
  if (!furrow_test::under_address_sanitizer) assert_true(peak_rss_mb() < 200);
  // The same reader in memory gives the same answers.
  const std::string text = "1 2 3\nthis is not a point\n" + std::string(1000, '\0');
  assert_true(problem_of(text, PointFormat::xyz) == "line 2: expected 3 or 6 numbers, found 5");
  assert_true(problem_of("1 2 3\n" + std::string((1 << 20) + 1, '0'), PointFormat::xyz) ==
              "line 2: longer than 1048576 bytes (not a point file?)");
}

// A file read a chunk at a time gives what the whole image gives, lines across chunk borders
// included (five copies of the bunny as xyz, 9.7 MB, in chunks of 4 MiB).
void test_streamed_equals_in_memory(void**) {
  const PointCloud bunny = read_ok(models + "bunny.obj");
  std::string text;
  for (int copy = 0; copy < 5; ++copy) text += scan_test::xyz_text(bunny.points);
  const std::string path = g_dir + "/bunny5.xyz";
  furrow_test::write_text(path, text);
  assert_true(text.size() > (size_t(8) << 20));
  const PointCloud streamed = read_ok(path);
  PointCloud whole;
  std::string problem;
  assert_true(parse_points(reinterpret_cast<const uint8_t*>(text.data()), text.size(), PointFormat::xyz, whole, problem));
  assert_int_equal(streamed.points.size(), 5 * bunny.points.size());
  assert_true(streamed.points == whole.points);
  for (size_t i = 0; i < bunny.points.size(); ++i) assert_true(streamed.points[i] == bunny.points[i]);
  // A bad line far into the file (past the first chunks) is still found, with its number.
  furrow_test::write_text(path, text + "1 2 x\n");
  PointCloud c;
  std::string error;
  assert_false(read_point_file(path, c, error));
  assert_true(error == path + ": line " + std::to_string(5 * bunny.points.size() + 1) + ": not a number: 'x'");
}

// ---------------------------------------------------------------------------------------------

PointCloud cloud_of(const std::vector<Point3>& p) {
  PointCloud c;
  c.points = p;
  return c;
}

void test_clean_points(void**) {
  CleanReport report;
  std::string problem;
  std::vector<Point3> p;
  scan_test::fibonacci_sphere(50, {0, 0, 0}, 1, p);

  PointCloud few = cloud_of({p.begin(), p.begin() + 9});
  assert_false(clean_points(few, report, problem));
  assert_true(problem == "only 9 points (at least 10 needed)");

  PointCloud same = cloud_of(std::vector<Point3>(100, Point3{1, 2, 3}));
  assert_false(clean_points(same, report, problem));
  assert_true(problem == "all 100 points are identical");

  std::vector<Point3> line;
  for (int i = 0; i < 100; ++i) line.push_back(Point3{1, 2, 3} + Point3{1, -2, 0.5} * (i * 0.37));
  PointCloud collinear = cloud_of(line);
  assert_false(clean_points(collinear, report, problem));
  assert_true(problem == "all points lie on one line");

  // Duplicates are merged (the first copy stays, with its normal); too few distinct ones fail.
  std::vector<Point3> dup = p;
  dup.insert(dup.end(), p.begin(), p.begin() + 20);
  PointCloud d = cloud_of(dup);
  for (size_t i = 0; i < dup.size(); ++i) d.normals.push_back(i < p.size() ? Point3{0, 0, 1} : Point3{0, 1, 0});
  assert_true(clean_points(d, report, problem));
  assert_int_equal(report.duplicates_merged, 20);
  assert_int_equal(d.points.size(), 50);
  assert_true(d.points == p);
  for (const Point3& n : d.normals) assert_true(n == (Point3{0, 0, 1}));
  PointCloud mostly_dup = cloud_of(std::vector<Point3>(30, p[0]));
  for (int i = 1; i < 5; ++i) mostly_dup.points.push_back(p[size_t(i)]);
  assert_false(clean_points(mostly_dup, report, problem));
  assert_true(problem == "only 5 distinct points among 34 (at least 10 needed)");

  // Unusable normals (a zero one) make the set unoriented; usable ones are made unit length.
  PointCloud zero = cloud_of(p);
  zero.normals.assign(p.size(), Point3{0, 0, 2});
  assert_true(clean_points(zero, report, problem));
  assert_false(report.normals_dropped);
  assert_true(zero.normals[0] == (Point3{0, 0, 1}));
  zero.normals[7] = {0, 0, 0};
  assert_true(clean_points(zero, report, problem));
  assert_true(report.normals_dropped && zero.normals.empty());

  // The checks do not depend on the units: the sphere at 1e160 or 1e-200 is a sphere, the line
  // a line; extents the doubles cannot resolve are said to be so.
  for (double scale : {1e160, 1e-200, 1e300}) {
    std::vector<Point3> scaled, scaled_line;
    for (const Point3& q : p) scaled.push_back(q * scale);
    for (const Point3& q : line) scaled_line.push_back(q * scale);
    PointCloud sphere = cloud_of(scaled), on_a_line = cloud_of(scaled_line);
    assert_true(clean_points(sphere, report, problem));
    assert_false(clean_points(on_a_line, report, problem));
    assert_true(problem == "all points lie on one line");
  }
  std::vector<Point3> huge = p, tiny = p, far = p;
  for (Point3& q : huge) q = q * 1.7e308;
  for (Point3& q : tiny) q = q * 1e-300;
  for (Point3& q : far) q = q * 1e-5 + Point3{1e9, 0, 0};
  PointCloud h = cloud_of(huge), t = cloud_of(tiny), f = cloud_of(far);
  assert_false(clean_points(h, report, problem));
  assert_true(contains(problem, "the points span more than the floating-point range (coordinates up to 1."));
  assert_false(clean_points(t, report, problem));
  assert_true(contains(problem, "e-300, below the usable floating-point range (at least 1e-290)"));
  assert_false(clean_points(f, report, problem));
  assert_true(contains(problem, "e-05 at coordinates of 1e+09: below the numbers' precision"));
  // Normals of any size are directions.
  PointCloud big_normals = cloud_of(p);
  big_normals.normals.assign(p.size(), Point3{0, 3e300, 4e300});
  assert_true(clean_points(big_normals, report, problem));
  assert_true(std::fabs(big_normals.normals[0].y - 0.6) < 1e-15 && std::fabs(big_normals.normals[0].z - 0.8) < 1e-15);

  // Flat is fine (a planar patch is a surface).
  std::vector<Point3> flat;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) flat.push_back({double(i), double(j), 0});
  PointCloud plane = cloud_of(flat);
  assert_true(clean_points(plane, report, problem));
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_real_files),
      cmocka_unit_test(test_ply_layouts),
      cmocka_unit_test(test_truncated_binary_ply),
      cmocka_unit_test(test_bad_ply),
      cmocka_unit_test(test_text_variants),
      cmocka_unit_test(test_bad_text_files),
      cmocka_unit_test(test_file_errors_name_the_file),
      cmocka_unit_test(test_huge_files_fail_at_once),
      cmocka_unit_test(test_streamed_equals_in_memory),
      cmocka_unit_test(test_clean_points),
  };
  return cmocka_run_group_tests(tests, furrow_test::make_group_dir, furrow_test::remove_group_dir);
}
