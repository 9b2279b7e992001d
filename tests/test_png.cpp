// PNG output: the pixels read back by libpng are the ones written (RGB when opaque, RGBA
// otherwise), the file appears only complete (temporary file + rename, nothing left behind on
// failure), and unusable output paths are refused up front.
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "files/files.hpp"
#include "host/png.hpp"
#include "tests/support/files.hpp"
#include "tests/support/png_read.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::host;

namespace {


furrow_test::DecodedPng read_png(const std::string& path) {
  furrow_test::DecodedPng d = furrow_test::read_png(path);
  if (!d.error.empty()) fail_msg("read %s", d.error.c_str());
  return d;
}

std::vector<uint32_t> pattern(int w, int h, bool opaque) {
  std::vector<uint32_t> p(size_t(w) * size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint32_t a = opaque ? 0xffu : uint32_t(40 + 7 * x + 3 * y) & 0xffu;
      p[size_t(y) * w + x] = a << 24 | uint32_t(x * 37 & 0xff) << 16 | uint32_t(y * 91 & 0xff) << 8 | uint32_t((x ^ y) * 13 & 0xff);
    }
  return p;
}

// A w x h picture written and read back: the same pixels, an alpha channel only when some
// pixel is translucent, and only the picture left in the folder (the temporary file is gone).
void expect_round_trip(int w, int h, bool opaque) {
  const std::string dir = furrow_test::make_temp_dir("test-png");
  const std::string path = dir + "/frame.png";
  const std::vector<uint32_t> px = pattern(w, h, opaque);
  std::string error;
  assert_true(write_png(path, px.data(), w, h, error));
  const furrow_test::DecodedPng d = read_png(path);
  assert_int_equal(d.width, w);
  assert_int_equal(d.height, h);
  assert_int_equal(d.has_alpha, !opaque);
  assert_memory_equal(d.argb.data(), px.data(), px.size() * 4);
  assert_int_equal(furrow_test::dir_entries(dir).size(), 1);
  furrow_test::remove_tree(dir);
}

void opaque_round_trip(void**) { expect_round_trip(7, 5, true); }
void translucent_round_trip(void**) { expect_round_trip(9, 4, false); }

// Every row filter and several levels, decoded by libpng (an independent reader): the same
// pixels, on a picture whose rows differ in every way a filter predicts (left, above, both).
void every_filter_round_trips(void**) {
  const int w = 37, h = 23;
  for (bool opaque : {true, false})
    for (PngFilter filter : {PngFilter::none, PngFilter::sub, PngFilter::up, PngFilter::paeth, PngFilter::adaptive})
      for (int level : {0, 1, 6, 9}) {
        const std::vector<uint32_t> px = pattern(w, h, opaque);
        std::vector<uint8_t> bytes;
        std::string error;
        assert_true(encode_png(px.data(), w, h, bytes, "memory", error, PngSettings{level, filter}));
        const furrow_test::DecodedPng back = furrow_test::read_png_bytes(bytes);
        if (!back.error.empty()) fail_msg("%s", back.error.c_str());
        assert_int_equal(back.argb.size(), px.size());
        assert_memory_equal(back.argb.data(), px.data(), px.size() * 4);
      }
  // A level zlib does not have is an error, not a crash.
  std::vector<uint8_t> bytes;
  std::string error;
  const std::vector<uint32_t> px = pattern(4, 4, true);
  assert_false(encode_png(px.data(), 4, 4, bytes, "memory", error, PngSettings{10, PngFilter::sub}));
  assert_int_equal(error.compare(0, 8, "memory: "), 0);
}

void replaces_existing_file(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-png");
  const std::string path = dir + "/frame.png";
  furrow_test::write_text(path, "old");
  const std::vector<uint32_t> px = pattern(3, 3, true);
  std::string error;
  assert_true(write_png(path, px.data(), 3, 3, error));
  assert_memory_equal(read_png(path).argb.data(), px.data(), px.size() * 4);
  assert_int_equal(furrow_test::dir_entries(dir).size(), 1);
  furrow_test::remove_tree(dir);
}

void failures_leave_nothing(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-png");
  const std::vector<uint32_t> px = pattern(3, 3, true);
  std::string error;
  const std::string missing = dir + "/no/such/folder/frame.png";
  assert_false(write_png(missing, px.data(), 3, 3, error));
  assert_int_equal(error.compare(0, missing.size() + 2, missing + ": "), 0);
  assert_false(furrow::files::check_output_path(missing, error));
  assert_int_equal(error.compare(0, missing.size() + 2, missing + ": "), 0);

  // A folder in the way of the output name.
  const std::string folder = dir + "/taken.png";
  assert_int_equal(mkdir(folder.c_str(), 0755), 0);
  assert_false(furrow::files::check_output_path(folder, error));
  assert_false(write_png(folder, px.data(), 3, 3, error));
  // An empty picture is refused before anything is created.
  assert_false(write_png(dir + "/empty.png", px.data(), 0, 3, error));
  assert_int_equal(furrow_test::dir_entries(dir).size(), 1);  // only the folder made above
  rmdir(folder.c_str());

  assert_true(furrow::files::check_output_path(dir + "/fine.png", error));
  assert_false(furrow::files::check_output_path("", error));
  furrow_test::remove_tree(dir);
}

void writes_into_current_folder(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-png");
  char old[4096];
  assert_non_null(getcwd(old, sizeof old));
  assert_int_equal(chdir(dir.c_str()), 0);
  const std::vector<uint32_t> px = pattern(4, 4, true);
  std::string error;
  assert_true(furrow::files::check_output_path("here.png", error));
  assert_true(write_png("here.png", px.data(), 4, 4, error));
  assert_int_equal(chdir(old), 0);
  assert_memory_equal(read_png(dir + "/here.png").argb.data(), px.data(), px.size() * 4);
  furrow_test::remove_tree(dir);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(opaque_round_trip),
      cmocka_unit_test(translucent_round_trip),
      cmocka_unit_test(every_filter_round_trips),
      cmocka_unit_test(replaces_existing_file),
      cmocka_unit_test(failures_leave_nothing),
      cmocka_unit_test(writes_into_current_folder),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
