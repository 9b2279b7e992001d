// The furrow command line, run as a program: --help texts, wrong flags and bad inputs (unknown
// model, corrupt .fvol, bad recording, bad sizes, unwritable output) give one line on stderr and
// a non-zero status and leave no output file; a good render prints its hash and writes a PNG;
// the headless kiosk draws the same picture as render.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "device/volume/volume.hpp"
#include "tests/support/files.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

#include "tests/support/cli.hpp"

namespace {

const std::string demo_recording = std::string(FURROW_SOURCE_DIR) + "/data/demo.fpen";

using Result = furrow_test::RunResult;
using furrow_test::contains;
using furrow_test::EnvChanges;
using furrow_test::expect_one_line_error;
using furrow_test::hash_line;
using furrow_test::headless;
using furrow_test::read_file;

// SDL's offscreen driver loads Mesa for EGL, and Mesa leaks at exit; a sanitizer build must
// not fail on that, so runs that may use the offscreen driver leave leak checking off.
EnvChanges offscreen_env(EnvChanges env) {
  const char* asan = std::getenv("ASAN_OPTIONS");
  env["ASAN_OPTIONS"] = std::string(asan ? asan : "") + (asan && *asan ? ":" : "") + "detect_leaks=0";
  return env;
}

Result run(const std::vector<std::string>& args, const EnvChanges& env = headless) {
  return furrow_test::run_furrow(args, env);
}

// ------------------------------------------------------------------------------------------

void help_lists_subcommands(void**) {
  const Result r = run({"--help"});
  assert_int_equal(r.status, 0);
  assert_true(contains(r.out, "kiosk"));
  assert_true(contains(r.out, "render"));
  const Result render = run({"render", "--help"});
  assert_int_equal(render.status, 0);
  for (const char* opt : {"--model", "--replay", "--size", "--view", "--output", "FNV-1a"}) {
    if (!contains(render.out, opt)) fail_msg("render --help lacks %s", opt);
  }
  const Result kiosk = run({"kiosk", "--help"});
  assert_int_equal(kiosk.status, 0);
  for (const char* opt : {"--exit-when-done", "--windowed", "--replay", "--snapshot", "--stats", "SDL_VIDEODRIVER"}) {
    if (!contains(kiosk.out, opt)) fail_msg("kiosk --help lacks %s", opt);
  }
  const Result version = run({"--version"});
  assert_int_equal(version.status, 0);
  assert_true(contains(version.out, "furrow "));
}

void wrong_flags(void**) {
  expect_one_line_error(run({}), "", 2);
  expect_one_line_error(run({"--bogus"}), "--bogus", 2);
  expect_one_line_error(run({"paint"}), "paint", 2);
  expect_one_line_error(run({"render", "--bogus", "-o", "/tmp/x.png"}), "--bogus", 2);
  expect_one_line_error(run({"render", "-o", "/tmp/x.png"}), "--model", 2);
  expect_one_line_error(run({"render", "--model", "builtin:sphere"}), "--output", 2);
  expect_one_line_error(run({"render", "--model", "builtin:sphere", "--threads", "-3", "-o", "/tmp/x.png"}), "--threads", 2);
  expect_one_line_error(run({"kiosk", "--replay", "a.fpen", "--demo"}), "", 2);
  expect_one_line_error(run({"kiosk", "--frobnicate"}), "--frobnicate", 2);
}

void bad_inputs_leave_no_output(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-cli");
  const std::string out = dir + "/out.png";
  const auto render = [&](std::vector<std::string> extra) {
    std::vector<std::string> args{"render", "-o", out};
    args.insert(args.end(), extra.begin(), extra.end());
    return run(args);
  };

  expect_one_line_error(render({"--model", "builtin:nope"}), "builtin:nope", 1);

  const std::string garbage = dir + "/garbage.fvol";
  furrow_test::write_text(garbage, std::string(300, 'z'));
  expect_one_line_error(render({"--model", garbage}), garbage, 1);

  // A real volume with one sample byte flipped: the checksum catches it.
  furrow::VoxelGrid grid(8, 8, 8, furrow::vec3{}, furrow::fx::ratio(1, 4), furrow::fx::from_int(1));
  grid.at(3, 3, 3) = furrow::fx::from_int(-1);
  grid.update_lipschitz();
  std::vector<uint8_t> bytes;
  grid.serialize(bytes);
  bytes[bytes.size() - 5] ^= 0x10;
  const std::string corrupt = dir + "/corrupt.fvol";
  furrow_test::write_text(corrupt, std::string(bytes.begin(), bytes.end()));
  expect_one_line_error(render({"--model", corrupt}), corrupt, 1);
  expect_one_line_error(render({"--model", dir + "/missing.fvol"}), dir + "/missing.fvol", 1);

  const std::string bad_recording = dir + "/bad.fpen";
  furrow_test::write_text(bad_recording, "furrow-pen 1\nthis line is not part of the format\n");
  expect_one_line_error(render({"--model", "builtin:sphere", "--replay", bad_recording}), bad_recording, 1);
  expect_one_line_error(render({"--model", "builtin:sphere", "--replay", dir + "/none.fpen"}), dir + "/none.fpen", 1);

  expect_one_line_error(render({"--model", "builtin:sphere", "--size", "10x10"}), "--size", 2);
  expect_one_line_error(render({"--model", "builtin:sphere", "--size", "big"}), "--size", 2);
  expect_one_line_error(render({"--model", "builtin:sphere", "--view", "0,95"}), "--view", 2);
  expect_one_line_error(render({"--model", "builtin:sphere", "--view", "left"}), "--view", 2);

  expect_one_line_error(run({"render", "--model", "builtin:sphere", "-o", dir + "/no/such/out.png"}),
                        dir + "/no/such/out.png", 1);

  // The kiosk refuses the same inputs before opening anything.
  const std::string snap = dir + "/snap.png";
  expect_one_line_error(run({"kiosk", "--model", "builtin:nope", "--snapshot", snap}), "builtin:nope", 1);
  expect_one_line_error(run({"kiosk", "--replay", bad_recording, "--snapshot", snap}), bad_recording, 1);
  expect_one_line_error(run({"kiosk", "--model", corrupt, "--exit-when-done", "--snapshot", snap}), corrupt, 1);
  expect_one_line_error(run({"kiosk", "--windowed", "1x1", "--snapshot", snap}), "--windowed", 2);

  // Nothing was written: only the inputs made above remain.
  const std::vector<std::string> left = furrow_test::dir_entries(dir);
  assert_int_equal(left.size(), 3);
  for (const std::string& n : left) {
    if (n != "garbage.fvol" && n != "corrupt.fvol" && n != "bad.fpen") fail_msg("left behind: %s", n.c_str());
  }

  // A failed render leaves an existing output file as it was.
  furrow_test::write_text(out, "previous picture");
  expect_one_line_error(render({"--model", "builtin:nope"}), "builtin:nope", 1);
  assert_string_equal(read_file(out).c_str(), "previous picture");
  furrow_test::remove_tree(dir);
}

void render_writes_png_and_hash(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-cli");
  const std::string out = dir + "/sphere.png";
  const std::vector<std::string> args{"render", "--model", "builtin:sphere", "--size", "80x50", "--view", "15.5,-10",
                                      "--replay", demo_recording, "-o", out};
  const Result r = run(args);
  if (r.status != 0) fail_msg("render failed: %s", r.err.c_str());
  assert_true(r.err.empty());
  const std::string hash = hash_line(r.out);
  const std::string png = read_file(out);
  assert_true(png.size() > 8);
  assert_memory_equal(png.data(), "\x89PNG\r\n\x1a\n", 8);
  assert_int_equal(furrow_test::dir_entries(dir).size(), 1);

  // Same inputs, same hash; the thread count does not matter; another view differs.
  std::vector<std::string> one_thread = args;
  one_thread.insert(one_thread.end(), {"--threads", "1"});
  assert_string_equal(hash_line(run(one_thread).out).c_str(), hash.c_str());
  std::vector<std::string> turned = args;
  turned[6] = "100,-10";
  assert_string_not_equal(hash_line(run(turned).out).c_str(), hash.c_str());
  furrow_test::remove_tree(dir);
}

void headless_kiosk_matches_render(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-cli");
  const Result render = run({"render", "--model", "builtin:torus", "--size", "120x80", "--replay", demo_recording, "-o",
                             dir + "/render.png"});
  if (render.status != 0) fail_msg("render failed: %s", render.err.c_str());
  const std::string expected = hash_line(render.out);

  for (const char* driver : {"dummy", "offscreen"}) {
    const std::string snap = dir + "/kiosk-" + driver + ".png";
    const Result k = run({"kiosk", "--model", "builtin:torus", "--size", "120x80", "--replay", demo_recording,
                          "--exit-when-done", "--snapshot", snap, "--stats"},
                         offscreen_env(EnvChanges{{"SDL_VIDEODRIVER", std::string(driver)}}));
    if (k.status != 0) fail_msg("kiosk on %s failed: %s", driver, k.err.c_str());
    assert_true(contains(k.out, "snapshot: " + snap + "\n"));
    assert_string_equal(hash_line(k.out).c_str(), expected.c_str());
    assert_true(contains(k.out, "displayed frame matches the canvas framebuffer"));
    assert_true(contains(k.out, "stats: while drawing:"));
    assert_memory_equal(read_file(snap).data(), "\x89PNG", 4);
  }

  // No display at all and no driver named: the kiosk picks the offscreen driver by itself,
  // plays the embedded demo and saves to $XDG_RUNTIME_DIR. The embedded demo is data/demo.fpen,
  // so the picture is the one render drew.
  const Result k = run({"kiosk", "--model", "builtin:torus", "--size", "120x80", "--exit-when-done"},
                       offscreen_env(EnvChanges{{"SDL_VIDEODRIVER", std::nullopt},
                                                {"DISPLAY", std::nullopt},
                                                {"WAYLAND_DISPLAY", std::nullopt},
                                                {"XDG_RUNTIME_DIR", dir}}));
  if (k.status != 0) fail_msg("kiosk failed: %s", k.err.c_str());
  assert_true(contains(k.out, "snapshot: " + dir + "/furrow-kiosk.png\n"));
  assert_string_equal(hash_line(k.out).c_str(), expected.c_str());
  furrow_test::remove_tree(dir);
}

// The kiosk's progressive hatching paints, frame by frame, exactly what furrow hatch paints in
// one go; bad motif options are refused before anything opens.
void kiosk_hatching_matches_hatch(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-cli");
  // A recording with a header and no samples: the kiosk then only paints the motifs.
  const std::string demo = read_file(demo_recording);
  const std::string empty = dir + "/empty.fpen";
  furrow_test::write_text(empty, demo.substr(0, demo.find("\nsamples\n") + 9));
  const Result hatch = run({"hatch", "--model", "builtin:torus", "--motif", "gosper", "--order", "2", "--count", "20",
                            "--size", "160x100", "-o", dir + "/hatch.png"});
  if (hatch.status != 0) fail_msg("hatch failed: %s", hatch.err.c_str());
  const std::string snap = dir + "/kiosk.png";
  const std::vector<std::string> kiosk = {"kiosk", "--model", "builtin:torus", "--size", "160x100", "--replay", empty,
                                          "--exit-when-done", "--hatch", "gosper", "--hatch-order", "2",
                                          "--hatch-count", "20", "--snapshot", snap, "--stats"};
  const Result k = run(kiosk);
  if (k.status != 0) fail_msg("kiosk failed: %s", k.err.c_str());
  assert_string_equal(hash_line(k.out).c_str(), hash_line(hatch.out).c_str());
  assert_true(contains(k.out, "stats: hatching gosper: "));
  assert_false(contains(k.out, "(stopped)"));
  // The bare object differs: the motifs were really painted.
  const Result bare = run({"kiosk", "--model", "builtin:torus", "--size", "160x100", "--replay", empty, "--exit-when-done",
                           "--snapshot", snap});
  assert_string_not_equal(hash_line(bare.out).c_str(), hash_line(k.out).c_str());

  expect_one_line_error(run({"kiosk", "--model", "builtin:torus", "--hatch", "teapot", "--snapshot", snap}), "--hatch", 1);
  expect_one_line_error(run({"kiosk", "--model", "builtin:torus", "--hatch", "dragon", "--hatch-order", "40", "--snapshot", snap}), "--hatch", 2);
  expect_one_line_error(run({"kiosk", "--model", "builtin:torus", "--hatch", "dragon", "--hatch-size", "0", "--snapshot", snap}), "--hatch-size", 2);
  expect_one_line_error(run({"kiosk", "--hatch-order", "3", "--snapshot", snap}), "--hatch", 2);
  furrow_test::remove_tree(dir);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(help_lists_subcommands),
      cmocka_unit_test(wrong_flags),
      cmocka_unit_test(bad_inputs_leave_no_output),
      cmocka_unit_test(render_writes_png_and_hash),
      cmocka_unit_test(headless_kiosk_matches_render),
      cmocka_unit_test(kiosk_hatching_matches_hatch),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
