// The real kiosk in a real X11 window (Xvfb): `furrow kiosk --windowed 1280x800 --replay REC`
// draws a scripted visit, the screen is photographed (ImageMagick's import) once the last
// stroke shows and the picture holds still, the kiosk is stopped with SIGTERM and saves its
// canvas (--snapshot). Outside the tool strip (an overlay, never in the canvas) the photograph
// equals the canvas pixel for pixel: nothing is scaled, converted or lost on the way to the
// screen. The pen ends out of range, so no cursor is shown.
//
// The test runs itself under xvfb-run; without xvfb-run or import it is skipped (exit 77).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "host/kiosk/tool_strip.hpp"
#include "tests/support/files.hpp"
#include "tests/support/png_read.hpp"
#include "tests/support/run.hpp"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

#include "tests/support/cli.hpp"

namespace {

constexpr int W = 1280, H = 800;
constexpr int screen_dpi = 96;
const char* const under_xvfb = "FURROW_TEST_UNDER_XVFB";

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= dirs.size()) {
    const size_t end = dirs.find(':', start);
    const std::string dir = dirs.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!dir.empty() && access((dir + "/" + program).c_str(), X_OK) == 0) return true;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return false;
}

// Two strokes across the middle of the sphere, the second ending at the centre; the pen leaves.
std::string write_visit(const std::string& dir) {
  const std::string path = dir + "/visit.fpen";
  FILE* f = std::fopen(path.c_str(), "w");
  assert_non_null(f);
  std::fprintf(f, "furrow-pen 1\ndevice scripted visit\nx 0 12799 10\ny 0 7999 10\npressure 0 1000 0\n"
                  "tilt_x -64 63 1\ntilt_y -64 63 1\nsamples\n");
  long long t = 0;
  const auto line = [&](int x0, int y0, int x1, int y1) {
    for (int i = 0; i < 6; ++i) std::fprintf(f, "%lld %d %d 0 0 0 p r\n", t += 5000, x0 * 10, y0 * 10);
    for (int i = 0; i <= 60; ++i)
      std::fprintf(f, "%lld %d %d 700 0 0 p rd\n", t += 5000, (x0 + (x1 - x0) * i / 60) * 10, (y0 + (y1 - y0) * i / 60) * 10);
    for (int i = 0; i < 6; ++i) std::fprintf(f, "%lld %d %d 0 0 0 p r\n", t += 5000, x1 * 10, y1 * 10);
  };
  line(460, 300, 800, 330);
  line(480, 400, 640, 400);
  std::fprintf(f, "%lld 0 0 0 0 0 - -\n", t += 5000);
  std::fclose(f);
  return path;
}

furrow_test::DecodedPng screenshot(const std::string& path) {
  const furrow_test::RunResult r = furrow_test::run_program({"/bin/sh", "-c", "import -window root PNG24:" + path}, {}, 30);
  if (r.status != 0) return furrow_test::DecodedPng{0, 0, false, {}, "import: " + r.err};
  return furrow_test::read_png(path);
}

uint32_t red(const furrow_test::DecodedPng& shot, int x, int y) { return (shot.argb[size_t(y) * W + x] >> 16) & 0xff; }

// The background is whole (its first and last rows show the paper, not the empty window's
// black), the last stroke's end shows (graphite ink near the sphere's centre), and two
// photographs in a row agree.
bool settled(const furrow_test::DecodedPng& shot, const furrow_test::DecodedPng& before) {
  if (!shot.error.empty() || shot.width != W || shot.height != H) return false;
  const bool paper = red(shot, 0, 0) > 0x80 && red(shot, 0, H - 1) > 0x80;
  const uint32_t ink = red(shot, W / 2 - 4, H / 2);
  return paper && ink > 0x10 && ink < 0x80 && before.argb == shot.argb;
}

// The tool strip's place at the screen's density (and at the fallback's, for a driver that
// does not say): those pixels are the overlay's.
std::vector<furrow::Rect> strip_places() {
  std::vector<furrow::Rect> places;
  for (double dpi : {double(screen_dpi), furrow::host::fallback_dpi}) {
    furrow::host::StripSpec spec;
    spec.dpi = dpi;
    places.push_back(furrow::host::ToolStrip({W, H}, spec).area());
  }
  return places;
}

bool in_any(const std::vector<furrow::Rect>& rects, int x, int y) {
  for (const furrow::Rect& a : rects)
    if (x >= a.x0 && x < a.x1 && y >= a.y0 && y < a.y1) return true;
  return false;
}

void the_window_shows_the_canvas_pixel_for_pixel(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-kiosk-xvfb");
  const std::string visit = write_visit(dir), snapshot = dir + "/canvas.png", shot_path = dir + "/shot.png";
  furrow_test::StartedProgram kiosk = furrow_test::start_program(
      {furrow_test::furrow_binary, "kiosk", "--model", "builtin:sphere", "--windowed", std::to_string(W) + "x" + std::to_string(H),
       "--replay", visit, "--journal", "none", "--snapshot", snapshot},
      {{"SDL_VIDEODRIVER", std::nullopt}});
  furrow_test::DecodedPng shot, before;
  bool still = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(25);
  while (!still && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    before = std::move(shot);
    shot = screenshot(shot_path);
    still = settled(shot, before);
  }
  const furrow_test::RunResult r = furrow_test::finish_program(kiosk, SIGTERM, 30);
  if (r.status != 0) fail_msg("kiosk: status %d: %s", r.status, r.err.c_str());
  if (!still) fail_msg("the window never showed the finished visit (%s)", shot.error.c_str());
  const furrow_test::DecodedPng canvas = furrow_test::read_png(snapshot);
  if (!canvas.error.empty()) fail_msg("%s", canvas.error.c_str());
  assert_int_equal(canvas.width, W);
  assert_int_equal(canvas.height, H);
  const std::vector<furrow::Rect> strip = strip_places();
  int compared = 0, differing = 0, strip_differing = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      const bool same = (shot.argb[i] & 0xffffff) == (canvas.argb[i] & 0xffffff);
      if (in_any(strip, x, y)) {
        strip_differing += !same;
        continue;
      }
      ++compared;
      if (!same && differing++ < 5)
        print_error("%d,%d: window %06x, canvas %06x\n", x, y, shot.argb[i] & 0xffffff, canvas.argb[i] & 0xffffff);
    }
  assert_true(compared > W * H * 9 / 10);
  assert_int_equal(differing, 0);
  // The strip is there, over the canvas: the comparison left out what it had to.
  assert_true(strip_differing > 1000);
  furrow_test::remove_tree(dir);
}

}  // namespace

int main(int argc, char** argv) {
  (void)argc;
  if (!std::getenv(under_xvfb)) {
    for (const char* tool : {"xvfb-run", "import"})
      if (!on_path(tool)) {
        std::printf("skipped: %s is not installed\n", tool);
        return 77;
      }
    setenv(under_xvfb, "1", 1);
    const std::string screen = "-screen 0 " + std::to_string(W) + "x" + std::to_string(H) + "x24 -dpi " + std::to_string(screen_dpi);
    execlp("xvfb-run", "xvfb-run", "-a", "-s", screen.c_str(), argv[0], static_cast<char*>(nullptr));
    std::perror("xvfb-run");
    return 1;
  }
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_window_shows_the_canvas_pixel_for_pixel),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
