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

#include "host/frame_hash.hpp"
#include "host/recordings.hpp"
#include "host/session.hpp"
#include "host/stroke_feeder.hpp"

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
  StrokeFeeder feeder(open_embedded_demo(hal::ReplayOptions{hal::ReplayPace::fast}), golden_size);
  feeder.play_to_end(session.canvas());
  r.hash = frame_hash(c.framebuffer(), c.width(), c.height());
  r.strokes = feeder.strokes();
  r.skeleton = c.skeleton_size();
  return r;
}

// Plain char arrays: a failing check jumps out of the test, and must not leak strings.
struct HashText {
  char text[17] = {};
};

HashText committed_hash() {
  const std::string path = std::string(FURROW_SOURCE_DIR) + "/tests/golden/seashell-demo.hash";
  std::ifstream f(path);
  std::string word;
  f >> word;
  HashText h;
  const bool ok = word.size() == 16;
  if (ok) std::snprintf(h.text, sizeof h.text, "%s", word.c_str());
  assert_true(ok);  // tests/golden/seashell-demo.hash holds 16 hex digits
  return h;
}

void demo_on_seashell_matches_golden(void**) {
  const HashText expected = committed_hash();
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

  HashText got;
  std::snprintf(got.text, sizeof got.text, "%016llx", static_cast<unsigned long long>(first.hash));
  assert_string_equal(got.text, expected.text);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(demo_on_seashell_matches_golden),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
