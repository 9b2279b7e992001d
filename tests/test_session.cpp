// Session glue: option parsing into exact fixed-point values, model specs and their errors,
// the frame hash (checked against the published FNV-1a test vector), the threaded background
// (the same pixels however many threads), pen samples into strokes, and the embedded demo.
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "hal/replay/replay.hpp"
#include "host/background_job.hpp"
#include "host/commands.hpp"
#include "host/frame_hash.hpp"
#include "host/model.hpp"
#include "host/recordings.hpp"
#include "host/session.hpp"
#include "host/stroke_feeder.hpp"
#include "host/values.hpp"
#include "scan/scan.hpp"
#include "tests/support/files.hpp"
#include "tests/support/scan_points.hpp"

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

// Runs f, which must throw CommandError; returns its message and code.
template <typename F>
std::string error_of(F&& f, int* code = nullptr) {
  try {
    f();
  } catch (const CommandError& e) {
    if (code) *code = e.code;
    return e.what();
  }
  fail_msg("expected a CommandError");
  return {};
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

// ------------------------------------------------------------------------------------------

void decimals_are_exact(void**) {
  fx v;
  assert_true(parse_decimal("30", v));
  assert_int_equal(v.raw, 30 * 65536);
  assert_true(parse_decimal("-12.5", v));
  assert_int_equal(v.raw, -12 * 65536 - 32768);
  assert_true(parse_decimal("+7.", v));
  assert_int_equal(v.raw, 7 * 65536);
  assert_true(parse_decimal(".25", v));
  assert_int_equal(v.raw, 16384);
  // 0.1 * 65536 = 6553.6: nearest is 6554; -0.1 mirrors it.
  assert_true(parse_decimal("0.1", v));
  assert_int_equal(v.raw, 6554);
  assert_true(parse_decimal("-0.1", v));
  assert_int_equal(v.raw, -6554);
  assert_true(parse_decimal("9999.999999", v));
  assert_int_equal(v.raw, 655360000);  // 9999.999999 * 65536 = 655359999.934464
}

void decimals_rejected(void**) {
  fx v;
  for (const char* bad : {"", "-", "+", ".", "1e3", "12345", "1.1234567", "1,2", " 1", "1 ", "0x10", "--1", "1.2.3"}) {
    assert_false(parse_decimal(bad, v));
  }
}

void sizes(void**) {
  assert_true(parse_size("640x400") == (Size{640, 400}));
  assert_true(parse_size("16X8192") == (Size{16, 8192}));
  int code = 0;
  const std::string e = error_of([] { parse_size("640"); }, &code);
  assert_int_equal(code, 2);
  assert_true(starts_with(e, "--size '640': "));
  for (const char* bad : {"15x400", "8193x16", "-640x400", "640x400x", "x400", "640x", "7680x4321", "6a0x400"}) {
    error_of([bad] { parse_size(bad); });
  }
  assert_true(starts_with(error_of([] { parse_size("1x1", "--windowed"); }), "--windowed '1x1': "));
  assert_string_equal(format_size({1280, 800}).c_str(), "1280x800");
}

void views(void**) {
  const ViewAngles v = parse_view("-12.5,30.25");
  assert_int_equal(v.yaw.raw, -12 * 65536 - 32768);
  assert_int_equal(v.pitch.raw, 30 * 65536 + 16384);
  assert_true(parse_view("360,-89") == (ViewAngles{fx::from_int(360), fx::from_int(-89)}));
  int code = 0;
  assert_true(starts_with(error_of([] { parse_view("30"); }, &code), "--view '30': "));
  assert_int_equal(code, 2);
  for (const char* bad : {"30,90", "30,-89.5", "361,0", "a,b", "30,20,10", ",", "30;20"}) {
    error_of([bad] { parse_view(bad); });
  }
  // The defaults the --help texts show parse back to themselves.
  assert_true(parse_view(format_view(default_view)) == default_view);
  assert_string_equal(format_view(ViewAngles{fx::ratio(-25, 2), fx::from_int(20)}).c_str(), "-12.5,20");
}

void builtin_models(void**) {
  int count = 0;
  for (const char* const* n = builtin_model_names(); *n; ++n, ++count) {
    const Model m = Model::load(std::string("builtin:") + *n);
    assert_true(m.is_builtin());
    assert_ptr_equal(&m.field(), builtin_model(*n));
  }
  assert_true(count >= 4);
  assert_true(Model::load("builtin:seashell").preferred_view() == default_view);

  const std::string e = error_of([] { Model::load("builtin:nope"); });
  assert_true(starts_with(e, "builtin:nope: unknown builtin model"));
  assert_non_null(std::strstr(e.c_str(), "seashell"));
  assert_non_null(std::strstr(e.c_str(), "head"));
  assert_true(starts_with(error_of([] { Model::load("builtin:"); }), "builtin:: "));
  error_of([] { Model::load(""); });
}

// 500 points on a sphere of radius 2 around (1, 2, 3), as .xyz text; `turn` rotates them.
std::string sphere_points_xyz(size_t n, double turn = 0) {
  std::vector<scan::Point3> points;
  scan_test::fibonacci_sphere(n, scan::Point3{1, 2, 3}, 2, points);
  for (scan::Point3& p : points) {
    const double x = p.x - 1, y = p.y - 2;
    p.x = 1 + x * std::cos(turn) - y * std::sin(turn);
    p.y = 2 + x * std::sin(turn) + y * std::cos(turn);
  }
  return scan_test::xyz_text(points);
}

std::vector<uint8_t> bytes_of(const std::string& text) { return {text.begin(), text.end()}; }

bool exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

// The cache is keyed by the parsed points, as the model loader parses them.
scan::PointCloud parsed(const std::string& path) {
  scan::PointCloud cloud;
  std::string error;
  assert_true(scan::read_point_file(path, cloud, error));
  return cloud;
}

// A point file given as a model is fitted into a volume once, then read back from
// $XDG_CACHE_HOME/furrow, keyed by the file's content; a damaged cache entry is rebuilt.
void point_file_models(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-session");
  assert_int_equal(setenv("XDG_CACHE_HOME", (dir + "/cache").c_str(), 1), 0);
  const std::string path = dir + "/ball.xyz";
  const std::vector<uint8_t> bytes = bytes_of(sphere_points_xyz(500));
  furrow_test::write_bytes(path, bytes);
  const std::string cached = scan::cache_path_for(parsed(path), scan::BuildOptions{});
  assert_true(starts_with(cached, dir + "/cache/furrow/"));
  assert_false(exists(cached));

  const Model built = Model::load(path);
  assert_false(built.is_builtin());
  assert_true(exists(cached));
  // The points are scaled so the longest side of their box spans [-0.8, 0.8]: the sphere's
  // radius becomes 0.8 and its centre the origin.
  const Field& f = built.field();
  assert_true(f.value(vec3{}) < fx{});
  for (const vec3& on : {vec3{fx::ratio(8, 10), fx{}, fx{}}, vec3{fx{}, fx::ratio(-8, 10), fx{}},
                         vec3{fx{}, fx{}, fx::ratio(8, 10)}}) {
    assert_true(fabs(f.value(on)) < fx::ratio(1, 100));
    assert_true(f.value(on * fx::ratio(11, 10)) > fx{});
  }

  // The second load takes the cache entry: replace it by another volume and that one comes back.
  VoxelGrid other(5, 5, 5, vec3{fx::from_int(-4), fx::from_int(-4), fx::from_int(-4)}, fx::from_int(2), fx::from_int(1));
  other.update_lipschitz();
  std::vector<uint8_t> other_bytes;
  other.serialize(other_bytes);
  furrow_test::write_bytes(cached, other_bytes);
  assert_true(Model::load(path).field().bounds().lo == other.bounds().lo);

  // A damaged entry is not trusted: the volume is fitted again and the entry replaced.
  furrow_test::write_bytes(cached, std::vector<uint8_t>(other_bytes.begin(), other_bytes.begin() + 40));
  const Model rebuilt = Model::load(path);
  assert_true(rebuilt.field().bounds().lo == built.field().bounds().lo);
  assert_true(rebuilt.field().bounds().hi == built.field().bounds().hi);
  VoxelGrid reread;
  std::string error;
  assert_true(scan::load_fvol(cached, reread, error));

  // Other content, other entry.
  const std::string turned = dir + "/turned.xyz";
  furrow_test::write_bytes(turned, bytes_of(sphere_points_xyz(500, 0.3)));
  assert_true(scan::cache_path_for(parsed(turned), scan::BuildOptions{}) != cached);

  // A point file that does not parse names itself and the line.
  const std::string bad = dir + "/bad.xyz";
  furrow_test::write_bytes(bad, bytes_of(sphere_points_xyz(20) + "1 2 nan\n"));
  const std::string e = error_of([&] { Model::load(bad); });
  assert_true(starts_with(e, bad + ": line 21"));
  assert_true(starts_with(error_of([&] { Model::load(dir + "/missing.ply"); }), dir + "/missing.ply: "));

  // The kiosk's default object: the paper's head, compiled in, facing the visitor.
  const Model head = Model::load(default_model_spec);
  assert_string_equal(default_model_spec, "builtin:head");
  assert_false(head.is_builtin());
  assert_true(head.preferred_view() == head_view);
  const Box hb = head.field().bounds();
  assert_true(head.field().value(hb.center()) < fx{});  // the inside of the skull
  assert_true(head.field().value(hb.lo) > fx{});

  unsetenv("XDG_CACHE_HOME");
  furrow_test::remove_tree(dir);
}

void fvol_models(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-session");
  // A small grid: a ball of radius 0.6 sampled on 12^3 cells of 0.125.
  VoxelGrid grid(13, 13, 13, vec3{fx::ratio(-3, 4), fx::ratio(-3, 4), fx::ratio(-3, 4)}, fx::ratio(1, 8), fx{});
  for (uint32_t k = 0; k < 13; ++k)
    for (uint32_t j = 0; j < 13; ++j)
      for (uint32_t i = 0; i < 13; ++i) {
        const vec3 p = grid.origin() + vec3{grid.cell() * int32_t(i), grid.cell() * int32_t(j), grid.cell() * int32_t(k)};
        grid.at(i, j, k) = length(p) - fx::ratio(3, 5);
      }
  grid.update_lipschitz();
  std::vector<uint8_t> bytes;
  grid.serialize(bytes);

  const std::string good = dir + "/ball.fvol";
  furrow_test::write_bytes(good, bytes);
  const Model m = Model::load(good);
  assert_false(m.is_builtin());
  assert_true(m.field().bounds().lo == grid.bounds().lo);
  assert_true(m.field().bounds().hi == grid.bounds().hi);
  assert_true(m.field().value(vec3{}) < fx{});

  std::vector<uint8_t> flipped = bytes;
  flipped[flipped.size() - 3] ^= 0x40;
  const std::string bad = dir + "/flipped.fvol";
  furrow_test::write_bytes(bad, flipped);
  const std::string e = error_of([&] { Model::load(bad); });
  assert_true(starts_with(e, bad + ": "));
  assert_non_null(std::strstr(e.c_str(), fvol_error_text(FvolError::payload_checksum)));

  const std::string cut = dir + "/cut.fvol";
  furrow_test::write_bytes(cut, std::vector<uint8_t>(bytes.begin(), bytes.begin() + long(bytes.size() / 2)));
  assert_non_null(std::strstr(error_of([&] { Model::load(cut); }).c_str(), fvol_error_text(FvolError::truncated)));

  const std::string garbage = dir + "/garbage.fvol";
  furrow_test::write_bytes(garbage, std::vector<uint8_t>(200, 0x5a));
  assert_true(starts_with(error_of([&] { Model::load(garbage); }), garbage + ": "));

  assert_true(starts_with(error_of([&] { Model::load(dir + "/missing.fvol"); }), dir + "/missing.fvol: cannot open"));
  assert_true(starts_with(error_of([&] { Model::load(dir); }), dir + ": is a directory, not a regular file"));

  furrow_test::remove_tree(dir);
}

// A straightforward byte-at-a-time FNV-1a 64, checked against the published vector for "a".
uint64_t fnv1a_reference(const std::string& bytes) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

void frame_hash_is_fnv1a_over_little_endian_pixels(void**) {
  assert_true(fnv1a_reference("a") == 0xaf63dc4c8601ec8cull);
  assert_true(frame_hash(nullptr, 0, 0) == 14695981039346656037ull);
  // 0x64636261 is "abcd" in little-endian byte order; rows follow each other.
  const uint32_t pixels[6] = {0x64636261u, 0xff000000u, 0x00ff00ffu, 0x12345678u, 0x9abcdef0u, 0x0u};
  std::string bytes;
  for (uint32_t p : pixels)
    for (int b = 0; b < 4; ++b) bytes.push_back(char((p >> (8 * b)) & 0xff));
  assert_true(frame_hash(pixels, 3, 2) == fnv1a_reference(bytes));
  assert_true(frame_hash(pixels, 1, 1) == fnv1a_reference("abcd"));
  assert_string_equal(hash_hex(0x0123456789abcdefull).c_str(), "0123456789abcdef");
  assert_string_equal(hash_hex(0).c_str(), "0000000000000000");
}

std::vector<uint32_t> frame_of(const Session& s) {
  const Canvas& c = s.canvas();
  return std::vector<uint32_t>(c.framebuffer(), c.framebuffer() + size_t(c.width()) * size_t(c.height()));
}

void background_independent_of_threads(void**) {
  const Size size{96, 61};  // not a multiple of the band height
  std::vector<uint32_t> first;
  for (int threads : {1, 2, 3, 7}) {
    Session s(Model::load("builtin:torus"), size, default_view);
    s.render_background(threads);
    const std::vector<uint32_t> f = frame_of(s);
    if (first.empty()) {
      first = f;
      // The object is in view: not every pixel is the same.
      size_t differing = 0;
      for (uint32_t p : f) differing += p != f[0];
      assert_true(differing > f.size() / 10);
    } else {
      assert_memory_equal(first.data(), f.data(), f.size() * sizeof(uint32_t));
    }
  }
}

void background_job_reports_every_row_once(void**) {
  Session s(Model::load("builtin:sphere"), {64, 45}, default_view);
  BackgroundJob job(s.canvas(), 2);
  std::vector<Rect> rows;
  while (!job.done()) job.take_finished(rows);
  job.take_finished(rows);
  assert_true(job.wait());
  std::vector<int> seen(45, 0);
  for (const Rect& r : rows) {
    assert_int_equal(r.x0, 0);
    assert_int_equal(r.x1, 64);
    for (int y = r.y0; y < r.y1; ++y) ++seen[size_t(y)];
  }
  for (int n : seen) assert_int_equal(n, 1);
  assert_true(job.stats().rays > 0);
  // Once composed, the frame is fully dirty.
  assert_true(s.canvas().dirty().area() == int64_t(64) * 45);
}

hal::Recording stroke_recording(bool touch) {
  hal::PenDeviceInfo info;
  info.name = "test pen";
  info.x = {0, 10000, 100};
  info.y = {0, 10000, 100};
  info.pressure = {0, 1023, 0};
  std::string text = hal::format_recording_header(info);
  int64_t t = 0;
  for (int i = 0; i <= 40; ++i, t += 5000) {
    hal::PenSample s;
    s.t_us = t;
    s.x = 3000 + i * 100;
    s.y = 5000 + (i % 7) * 30;
    s.tool = hal::PenTool::pen;
    s.in_proximity = true;
    s.tip_down = touch && i > 0 && i < 40;
    s.pressure = s.tip_down ? 300 + i * 10 : 0;
    text += hal::format_sample(s);
  }
  hal::Recording rec;
  std::string error;
  if (!hal::parse_recording(text, rec, error)) fail_msg("recording: %s", error.c_str());
  return rec;
}

void strokes_reach_the_canvas(void**) {
  Session plain(Model::load("builtin:sphere"), {96, 64}, default_view);
  plain.render_background();
  const std::vector<uint32_t> background = frame_of(plain);

  Session hover(Model::load("builtin:sphere"), {96, 64}, default_view);
  hover.render_background();
  StrokeFeeder hover_feeder(hal::make_replay_source(stroke_recording(false), hal::ReplayPace::fast), {96, 64});
  hover_feeder.play_to_end(hover.canvas());
  assert_int_equal(hover_feeder.strokes(), 0);
  assert_int_equal(hover_feeder.samples_read(), 41);
  assert_memory_equal(frame_of(hover).data(), background.data(), background.size() * 4);

  Session drawn(Model::load("builtin:sphere"), {96, 64}, default_view);
  drawn.render_background();
  StrokeFeeder feeder(hal::make_replay_source(stroke_recording(true), hal::ReplayPace::fast), {96, 64});
  feeder.play_to_end(drawn.canvas());
  assert_int_equal(feeder.strokes(), 1);
  assert_false(drawn.canvas().in_stroke());
  assert_true(drawn.canvas().skeleton_size() > 0);
  const std::vector<uint32_t> ink = frame_of(drawn);
  size_t changed = 0;
  for (size_t i = 0; i < ink.size(); ++i) changed += ink[i] != background[i];
  assert_true(changed > 20);

  // Fed in small realtime steps (as the kiosk does, one display frame at a time) the same
  // samples give the same picture.
  Session stepped(Model::load("builtin:sphere"), {96, 64}, default_view);
  stepped.render_background();
  StrokeFeeder step_feeder(hal::make_replay_source(stroke_recording(true), hal::ReplayPace::realtime), {96, 64});
  int64_t now = 1000;
  for (int frames = 0; frames < 1000; ++frames, now += 16667) {
    if (step_feeder.pump(stepped.canvas(), now) != hal::SourceState::active) break;
  }
  step_feeder.finish(stepped.canvas());
  assert_int_equal(step_feeder.samples_read(), 41);
  assert_memory_equal(frame_of(stepped).data(), ink.data(), ink.size() * 4);
}

// A frame button bound to clear takes the ink (and the kept skeletons) away, the object stays;
// pressed in the middle of a stroke it ends the stroke and the pen, still down, draws on in a new
// one. Unbound, nothing.
void frame_button_clears_the_ink(void**) {
  size_t kept = 0;  // the skeletons the feeder keeps at the end
  const auto drawn_with = [&kept](const std::vector<hal::PadEvent>& pad, const char* bindings, uint64_t& strokes,
                                  uint64_t& actions) {
    Session s(Model::load("builtin:sphere"), {96, 64}, default_view);
    s.render_background();
    hal::Recording rec = stroke_recording(true);
    rec.pad_events = pad;
    FeederOptions o;
    std::string e;
    assert_true(gesture::PadActions::parse(bindings, o.pad_actions, e));
    StrokeFeeder feeder(hal::make_replay_source(rec, hal::ReplayPace::fast), {96, 64}, o);
    feeder.play_to_end(s.canvas());
    assert_int_equal(feeder.counts().pad_events, pad.size());
    strokes = feeder.strokes();
    actions = feeder.counts().pad_actions;
    kept = feeder.finished_strokes().size();
    return frame_of(s);
  };
  Session plain(Model::load("builtin:sphere"), {96, 64}, default_view);
  plain.render_background();
  const std::vector<uint32_t> background = frame_of(plain);
  const std::vector<hal::PadEvent> after{{300000, hal::PadControl::button, 1, 1}, {320000, hal::PadControl::button, 1, 0}};
  const std::vector<hal::PadEvent> during{{100000, hal::PadControl::button, 1, 1}, {120000, hal::PadControl::button, 1, 0}};
  uint64_t strokes = 0, actions = 0;
  const std::vector<uint32_t> full = drawn_with(after, "", strokes, actions);
  assert_int_equal(actions, 0);
  assert_true(full != background);
  assert_int_equal(kept, 1);
  assert_true(drawn_with(after, "button:1=clear", strokes, actions) == background);
  assert_int_equal(strokes, 1);
  assert_int_equal(actions, 1);
  assert_int_equal(kept, 0);  // the skeletons went with the ink
  assert_true(drawn_with(after, "button:2=clear", strokes, actions) == full);
  const std::vector<uint32_t> half = drawn_with(during, "button:1=clear", strokes, actions);
  assert_int_equal(strokes, 2);
  assert_int_equal(actions, 1);
  assert_int_equal(kept, 1);  // the stroke drawn on after the clear
  size_t from_full = 0, from_background = 0;
  for (size_t i = 0; i < half.size(); ++i) {
    from_full += half[i] != full[i];
    from_background += half[i] != background[i];
  }
  assert_true(from_full > 10 && from_background > 10);
}

// The finished strokes the feeder keeps stay within their budget, the oldest going first: the
// demo's strokes played into a small budget leave the newest few, in order, ending with the last.
void kept_strokes_keep_to_their_budget(void**) {
  const Size size{320, 200};
  const auto play = [&](size_t budget, std::vector<Stroke>& kept) {
    Session s(Model::load("builtin:seashell"), size, default_view);
    s.render_background();
    FeederOptions o;
    o.kept_strokes_budget_bytes = budget;
    StrokeFeeder feeder(hal::make_replay_source(embedded_demo(), hal::ReplayPace::fast), size, o);
    feeder.play_to_end(s.canvas());
    kept = feeder.finished_strokes();
    size_t bytes = 0;
    for (const Stroke& k : kept) bytes += stroke_bytes(k);
    assert_int_equal(bytes, feeder.kept_strokes_bytes());
    return feeder.strokes();
  };
  std::vector<Stroke> all, few;
  const uint64_t strokes = play(size_t(1) << 30, all);
  assert_int_equal(all.size(), strokes);
  size_t total = 0;
  for (const Stroke& k : all) total += stroke_bytes(k);
  const size_t budget = total / 4;
  play(budget, few);
  assert_true(!few.empty() && few.size() < all.size());
  size_t bytes = 0;
  for (const Stroke& k : few) bytes += stroke_bytes(k);
  assert_true(bytes <= budget);
  // The newest, in order.
  for (size_t i = 0; i < few.size(); ++i) {
    const Stroke& a = few[few.size() - 1 - i];
    const Stroke& b = all[all.size() - 1 - i];
    assert_int_equal(a.points.size(), b.points.size());
    assert_int_equal(a.seed, b.seed);
  }
}

void embedded_demo_is_the_data_file(void**) {
  std::string file;
  assert_true(furrow_test::read_file(std::string(FURROW_SOURCE_DIR) + "/data/demo.fpen", file));
  const std::string_view embedded = embedded_demo_text();
  assert_int_equal(embedded.size(), file.size());
  assert_true(embedded == file);
  const hal::Recording demo = embedded_demo();
  assert_true(demo.samples.size() > 100);
}

void recording_errors_name_the_file(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-session");
  const std::string bad = dir + "/bad.fpen";
  furrow_test::write_text(bad, "this is not a pen recording\n");
  assert_true(starts_with(error_of([&] { open_recording(bad, hal::ReplayOptions{hal::ReplayPace::fast}); }), bad));
  assert_true(starts_with(error_of([&] { open_recording(dir + "/none.fpen", hal::ReplayOptions{hal::ReplayPace::fast}); }),
                          dir + "/none.fpen"));
  furrow_test::remove_tree(dir);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(decimals_are_exact),
      cmocka_unit_test(decimals_rejected),
      cmocka_unit_test(sizes),
      cmocka_unit_test(views),
      cmocka_unit_test(builtin_models),
      cmocka_unit_test(fvol_models),
      cmocka_unit_test(point_file_models),
      cmocka_unit_test(frame_hash_is_fnv1a_over_little_endian_pixels),
      cmocka_unit_test(background_independent_of_threads),
      cmocka_unit_test(background_job_reports_every_row_once),
      cmocka_unit_test(strokes_reach_the_canvas),
      cmocka_unit_test(frame_button_clears_the_ink),
      cmocka_unit_test(kept_strokes_keep_to_their_budget),
      cmocka_unit_test(embedded_demo_is_the_data_file),
      cmocka_unit_test(recording_errors_name_the_file),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
