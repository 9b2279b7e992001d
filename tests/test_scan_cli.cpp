// `furrow volume` run as a program: a build writes a loadable .fvol and a summary; every bad
// input (empty file, unknown extension, NaN or inf, fewer than 10 points, identical or collinear
// points, truncated binary PLY, bad --res) gives exactly one line on stderr naming the file and
// a non-zero exit, and leaves no output file (nor a temporary) behind; duplicates are merged with
// a warning; from-function and info work, and info reports a damaged file's checksums.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "device/volume/volume.hpp"
#include "tests/support/files.hpp"
#include "tests/support/run.hpp"
#include "tests/support/scan_points.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

namespace {

const std::string furrow_binary = std::string(FURROW_BINARY_DIR) + "/bin/furrow";
const std::string head_path = std::string(FURROW_SHARED_DATA) + "/models/head.off";
const std::string& g_dir = furrow_test::group_dir();

using Result = furrow_test::RunResult;

Result run(std::vector<std::string> args) {
  args.insert(args.begin(), furrow_binary);
  return furrow_test::run_program(args);
}

size_t lines(const std::string& s) {
  size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

bool exists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

// A refused build: one line naming the input, non-zero, nothing written in the output folder.
void expect_refused(const std::string& input, const std::vector<std::string>& extra, const char* problem) {
  const std::string out_dir = g_dir + "/out";
  mkdir(out_dir.c_str(), 0755);
  const std::string output = out_dir + "/result.fvol";
  std::vector<std::string> args{"volume", "build", input, "-o", output};
  args.insert(args.end(), extra.begin(), extra.end());
  const Result r = run(args);
  if (r.status == 0 || r.err.find(problem) == std::string::npos) std::fprintf(stderr, "got: %s", r.err.c_str());
  assert_true(r.status != 0 && r.status < 128);
  assert_int_equal(lines(r.err), 1);
  assert_true(r.err.rfind("furrow: " + input + ": ", 0) == 0);
  assert_true(r.err.find(problem) != std::string::npos);
  assert_true(furrow_test::dir_entries(out_dir).empty());
}

void test_build_and_info(void**) {
  const std::string output = g_dir + "/head.fvol";
  const Result r = run({"volume", "build", head_path, "-o", output, "--res", "48", "--measure"});
  assert_int_equal(r.status, 0);
  assert_true(r.err.empty());  // no progress bar when stderr is not a terminal
  assert_true(r.out.find(output + ": ") == 0);
  assert_true(r.out.find("from 1487 points (normals from the faces, 1 piece turned outward)") != std::string::npos);
  assert_true(r.out.find("residual: mean ") != std::string::npos);
  std::vector<uint8_t> bytes;
  const std::string data = furrow_test::read_file(output);
  bytes.assign(data.begin(), data.end());
  furrow::VoxelGrid grid;
  assert_int_equal(furrow::VoxelGrid::parse(bytes.data(), bytes.size(), grid), furrow::FvolError::ok);
  assert_int_equal(std::max({grid.nx(), grid.ny(), grid.nz()}), 48);  // --res counts the longest side

  const Result info = run({"volume", "info", output});
  assert_int_equal(info.status, 0);
  assert_true(info.out.find("samples") != std::string::npos);
  assert_true(info.out.find("checksums: header ok, payload ok") != std::string::npos);

  // A changed sample byte: the info still describes the header, then fails on the payload.
  bytes[bytes.size() - 5] ^= 1;
  furrow_test::write_bytes(output, bytes.data(), bytes.size());
  const Result bad = run({"volume", "info", output});
  assert_true(bad.status != 0);
  assert_true(bad.out.find("payload MISMATCH") != std::string::npos);
  assert_int_equal(lines(bad.err), 1);
  assert_true(bad.err.find(output + ": ") != std::string::npos);

  // The head's mesh is open under the neck: open by default, closed when asked, never both.
  assert_true(r.out.find("open: 58 edges on one face") != std::string::npos);
  const Result closed = run({"volume", "build", head_path, "-o", output, "--res", "32", "--close-holes"});
  assert_int_equal(closed.status, 0);
  assert_true(closed.out.find(", holes closed, ") != std::string::npos);
  const Result both = run({"volume", "build", head_path, "-o", output, "--res", "32", "--close-holes", "--open-holes"});
  assert_int_equal(both.status, 2);

  const Result quiet = run({"volume", "build", head_path, "-o", output, "--res", "32", "-q"});
  assert_int_equal(quiet.status, 0);
  assert_true(quiet.out.empty() && quiet.err.empty());
}

void test_bad_inputs(void**) {
  const std::string d = g_dir + "/in";
  mkdir(d.c_str(), 0755);
  std::vector<furrow::scan::Point3> sphere;
  scan_test::fibonacci_sphere(100, {0, 0, 0}, 1, sphere);
  const std::string good = scan_test::xyz_text(sphere);

  furrow_test::write_text(d + "/empty.xyz", "");
  expect_refused(d + "/empty.xyz", {}, "empty file");
  furrow_test::write_text(d + "/points.stl", good);
  expect_refused(d + "/points.stl", {}, "unknown extension");
  expect_refused(d + "/missing.off", {}, "cannot open");
  furrow_test::write_text(d + "/nan.xyz", good + "1 nan 2\n");
  expect_refused(d + "/nan.xyz", {}, "line 101: non-finite number 'nan'");
  furrow_test::write_text(d + "/inf.obj", "v 1 2 3\nv 1 inf 2\n");
  expect_refused(d + "/inf.obj", {}, "line 2: non-finite number 'inf'");
  furrow_test::write_text(d + "/few.xyz", "0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
  expect_refused(d + "/few.xyz", {}, "only 4 points (at least 10 needed)");
  std::string same, line;
  for (int i = 0; i < 50; ++i) same += "1.5 2.5 3.5\n";
  for (int i = 0; i < 50; ++i) line += std::to_string(i) + " " + std::to_string(2 * i) + " " + std::to_string(-i) + "\n";
  furrow_test::write_text(d + "/same.xyz", same);
  expect_refused(d + "/same.xyz", {}, "all 50 points are identical");
  furrow_test::write_text(d + "/line.xyz", line);
  expect_refused(d + "/line.xyz", {}, "all points lie on one line");
  // A binary PLY cut short.
  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nproperty float y\n"
                    "property float z\nend_header\n";
  for (const auto& p : sphere) {
    const float v[3] = {float(p.x), float(p.y), float(p.z)};
    ply.append(reinterpret_cast<const char*>(v), sizeof v);
  }
  furrow_test::write_text(d + "/cut.ply", ply.substr(0, ply.size() - 100));
  expect_refused(d + "/cut.ply", {}, "truncated: binary vertex data holds 91 of 100 vertices");
  furrow_test::write_text(d + "/good.xyz", good);
  // A folder that does not exist is refused before the fit.
  const Result nowhere = run({"volume", "build", d + "/good.xyz", "-o", g_dir + "/no/such/dir/x.fvol"});
  assert_true(nowhere.status != 0);
  assert_int_equal(lines(nowhere.err), 1);
}

// A wrong option value is a usage error: exit status 2, one line that repeats the value as it was
// typed, and nothing written. Checked before the input is read (it does not even exist here).
void expect_usage_error(std::vector<std::string> args, const std::string& message) {
  const std::string out_dir = g_dir + "/usage";
  mkdir(out_dir.c_str(), 0755);
  args.insert(args.begin() + 2, {g_dir + "/no-such-input.xyz", "-o", out_dir + "/x.fvol"});
  if (args[1] == "from-function") args[2] = "sphere";
  const Result r = run(args);
  if (r.status != 2 || r.err != "furrow: " + message + "\n") std::fprintf(stderr, "status %d, got: %s", r.status, r.err.c_str());
  assert_int_equal(r.status, 2);
  assert_true(r.err == "furrow: " + message + "\n");
  assert_true(furrow_test::dir_entries(out_dir).empty());
}

void test_option_values_are_usage_errors(void**) {
  for (const char* command : {"build", "from-function"}) {
    const std::string c = command;
    expect_usage_error({"volume", c, "--res", "0"}, "--res '0': out of range (2..1024)");
    expect_usage_error({"volume", c, "--res", "1"}, "--res '1': out of range (2..1024)");
    expect_usage_error({"volume", c, "--res", "1025"}, "--res '1025': out of range (2..1024)");
    expect_usage_error({"volume", c, "--res", "-3"}, "--res '-3': out of range (2..1024)");
    expect_usage_error({"volume", c, "--res", "99999999999999999999"}, "--res '99999999999999999999': out of range (2..1024)");
    expect_usage_error({"volume", c, "--res", "64x"}, "--res '64x': not a whole number");
    expect_usage_error({"volume", c, "--res", "1.5"}, "--res '1.5': not a whole number");
  }
  const std::string range = ": out of range (0 for automatic, or up to 1 diagonal)";
  expect_usage_error({"volume", "build", "--support", "-1"}, "--support '-1'" + range);
  expect_usage_error({"volume", "build", "--support", "1e308"}, "--support '1e308'" + range);
  expect_usage_error({"volume", "build", "--support", "1e999"}, "--support '1e999'" + range);
  expect_usage_error({"volume", "build", "--support", "nan"}, "--support 'nan'" + range);
  expect_usage_error({"volume", "build", "--support", "0.1mm"}, "--support '0.1mm': not a number");
  expect_usage_error({"volume", "build", "--levels", "13"}, "--levels '13': out of range (0 for automatic, or 1..12)");
  expect_usage_error({"volume", "build", "--levels", "-1"}, "--levels '-1': out of range (0 for automatic, or 1..12)");
  expect_usage_error({"volume", "build", "--levels", "two"}, "--levels 'two': not a whole number");
  // --threads has the limit every command's --threads has.
  const Result threads = run({"volume", "build", head_path, "-o", g_dir + "/t.fvol", "--threads", "257"});
  assert_int_equal(threads.status, 2);
  assert_true(threads.err.find("--threads: Value 257 not in range 0 to 256") != std::string::npos);
  // from-function decides its grid from the options alone: too many samples is a usage error that
  // says what was asked, what it gives and what fits; an unknown object too.
  const Result big = run({"volume", "from-function", "sphere", "-o", g_dir + "/big.fvol", "--res", "1024"});
  assert_int_equal(big.status, 2);
  assert_true(big.err == "furrow: sphere: resolution 1024 gives 1024x1024x1024 samples, more than the .fvol limit of "
                         "268435456; at most 645 fits this shape\n");
  // build knows the shape only from the points: the same, once they are read.
  const Result scan_big = run({"volume", "build", head_path, "-o", g_dir + "/big.fvol", "--res", "1024"});
  assert_int_equal(scan_big.status, 2);
  assert_true(scan_big.err.find("resolution 1024 gives 865x1024x636 samples, more than the .fvol limit of 268435456; "
                                "at most ") != std::string::npos);
  assert_true(::access((g_dir + "/big.fvol").c_str(), F_OK) != 0);
  const Result unknown = run({"volume", "from-function", "teapot", "-o", g_dir + "/teapot.fvol"});
  assert_int_equal(unknown.status, 2);
}

void test_duplicates_are_merged(void**) {
  std::vector<furrow::scan::Point3> sphere;
  scan_test::fibonacci_sphere(200, {0, 0, 0}, 1, sphere);
  const std::string input = g_dir + "/dup.xyz";
  furrow_test::write_text(input, scan_test::xyz_text(sphere) + scan_test::xyz_text({sphere.begin(), sphere.begin() + 7}));
  const std::string output = g_dir + "/dup.fvol";
  const Result r = run({"volume", "build", input, "-o", output, "--res", "24"});
  assert_int_equal(r.status, 0);
  assert_true(r.err == "furrow: " + input + ": warning: 7 duplicate points merged\n");
  assert_true(exists(output));
}

void test_from_function(void**) {
  const std::string output = g_dir + "/torus.fvol";
  const Result r = run({"volume", "from-function", "torus", "-o", output, "--res", "41"});
  assert_int_equal(r.status, 0);
  const std::string data = furrow_test::read_file(output);
  furrow::VoxelGrid grid;
  assert_int_equal(furrow::VoxelGrid::parse(reinterpret_cast<const uint8_t*>(data.data()), data.size(), grid),
                   furrow::FvolError::ok);
  assert_int_equal(std::max({grid.nx(), grid.ny(), grid.nz()}), 41);  // what was asked
  // The samples are the analytic field's own values at the sample points.
  const furrow::Field* torus = furrow::builtin_model("torus");
  for (uint32_t k = 0; k < grid.nz(); k += 7)
    for (uint32_t j = 0; j < grid.ny(); j += 5)
      for (uint32_t i = 0; i < grid.nx(); i += 3) {
        const furrow::vec3 p{grid.origin().x + grid.cell() * int32_t(i), grid.origin().y + grid.cell() * int32_t(j),
                             grid.origin().z + grid.cell() * int32_t(k)};
        assert_true(grid.at(i, j, k) == torus->value(p));
      }
  const Result unknown = run({"volume", "from-function", "teapot", "-o", g_dir + "/teapot.fvol"});
  assert_true(unknown.status != 0);
  assert_int_equal(lines(unknown.err), 1);
  assert_true(unknown.err.find("teapot: unknown builtin object") != std::string::npos);
  assert_false(exists(g_dir + "/teapot.fvol"));
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_build_and_info),
      cmocka_unit_test(test_bad_inputs),
      cmocka_unit_test(test_option_values_are_usage_errors),
      cmocka_unit_test(test_duplicates_are_merged),
      cmocka_unit_test(test_from_function),
  };
  return cmocka_run_group_tests(tests, furrow_test::make_group_dir, furrow_test::remove_group_dir);
}
