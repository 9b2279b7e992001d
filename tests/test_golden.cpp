// End to end, in process: the bundled demo recording drawn on the builtin seashell at 640x400
// in the default view must give the committed frame hash (tests/golden/seashell-demo.hash).
// The run must repeat exactly (also on another thread count), and another view must differ.
//
// When a change to the renderer, the ink, the canvas or the demo changes the picture on
// purpose, look at the new picture (/tmp/seashell-demo.png) and then commit its hash, from the
// repository folder:
//   build/bin/furrow render --model builtin:seashell --replay data/demo.fpen --size 640x400 -o /tmp/seashell-demo.png | sed -n 's/^hash: //p' > tests/golden/seashell-demo.hash
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include "host/session.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow;
using namespace furrow::host;

namespace {

constexpr Size golden_size{640, 400};

struct Run {
  uint64_t hash = 0;
  uint64_t background_hash = 0;
  uint64_t strokes = 0;
  int skeleton = 0;
};

Run run_demo(ViewAngles view, int threads) {
  Session session(Model::load("builtin:seashell"), golden_size, view);
  session.render_background(threads);
  Run r;
  const Canvas& c = session.canvas();
  r.background_hash = frame_hash(c.framebuffer(), c.width(), c.height());
  StrokeFeeder feeder(open_embedded_demo(hal::ReplayPace::fast), golden_size);
  feeder.play_to_end(session.canvas());
  r.hash = frame_hash(c.framebuffer(), c.width(), c.height());
  r.strokes = feeder.strokes();
  r.skeleton = c.skeleton_size();
  return r;
}

std::string committed_hash() {
  const std::string path = std::string(FURROW_SOURCE_DIR) + "/tests/golden/seashell-demo.hash";
  std::ifstream f(path);
  std::string text;
  f >> text;
  if (text.size() != 16) fail_msg("%s: expected 16 hex digits, found '%s'", path.c_str(), text.c_str());
  return text;
}

void demo_on_seashell_matches_golden(void**) {
  const std::string expected = committed_hash();
  const Run first = run_demo(default_view, 0);
  // The demo really drew: several strokes landed on the shell and changed the picture.
  assert_true(first.strokes >= 5);
  assert_true(first.skeleton > 100);
  assert_true(first.hash != first.background_hash);

  const Run again = run_demo(default_view, 1);
  assert_true(again.hash == first.hash);
  assert_true(again.background_hash == first.background_hash);

  const Run turned = run_demo(ViewAngles{default_view.yaw + fx::from_int(90), default_view.pitch}, 0);
  assert_true(turned.hash != first.hash);

  const std::string got = hash_hex(first.hash);
  if (got != expected) fail_msg("seashell demo hash %s, committed %s", got.c_str(), expected.c_str());
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(demo_on_seashell_matches_golden),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
