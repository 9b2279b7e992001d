// The visitor's drawing across restarts and models: every committed action (strokes, undo,
// redo, a stamp, clear) written to the journal and restored gives the same framebuffer hash and
// the same undo and redo afterwards; a tap on a model's target shows that model, and tapping the
// first again shows its drawing exactly as it was (same hash); the idle reset forgets every
// model's drawing and comes back to the first; a frame button bound to undo undoes, and one
// bound to clear can be undone. Scripted pens, replayed through the gestures; the kiosk loop on
// SDL's dummy driver with its simulated clock: no display, no tablet.
#include <sys/stat.h>

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "hal/replay/replay.hpp"
#include "host/display/display.hpp"
#include "host/frame_hash.hpp"
#include "host/kiosk/journal.hpp"
#include "host/kiosk/kiosk_loop.hpp"
#include "host/kiosk/stamps.hpp"
#include "host/kiosk/tools.hpp"
#include "host/recordings.hpp"
#include "host/session.hpp"
#include "host/stroke_feeder.hpp"
#include "tests/support/files.hpp"
#include "tests/support/pen_script.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

#include "tests/support/display_frames.hpp"

#include "tests/support/cli.hpp"

using namespace furrow;
using namespace furrow::host;
using furrow_test::PenScript;

namespace {

constexpr Size size{640, 400};
constexpr int64_t second = 1'000'000;
const char* const first_model = "builtin:sphere";
const char* const second_model = "builtin:torus";

uint64_t hash_of(const Canvas& c) { return frame_hash(c.framebuffer(), c.width(), c.height()); }

ToolsSetup setup(int models) {
  ToolsSetup s;
  s.strip.dpi = 96;
  s.strip.models = models;
  return s;
}

void first_stroke(PenScript& s) { s.line(230, 170, 410, 190); }
void second_stroke(PenScript& s) { s.line(260, 260, 380, 140); }
void third_stroke(PenScript& s) { s.line(250, 150, 300, 280); }

// A kiosk without its window: the session, the tools (their actions kept) and a feeder.
struct Kiosk {
  Session session{Model::load(first_model), size, default_view};
  VisitorTools tools{session.canvas(), size, setup(1)};
  StampPainter stamps{session.canvas(), session.model(), tools};
  std::vector<VisitAction> actions;
  Journal* journal = nullptr;
  Kiosk() {
    session.render_background(2);
    tools.set_action_sink([this](const VisitAction& a) {
      actions.push_back(a);
      if (journal) journal->append_action(a);
    });
  }
  const Rect& button(ToolKind kind, int index = 0) const { return tools.strip().find(ToolId{kind, index})->rect; }
  void play(const PenScript& script, const char* pad_actions = "") {
    FeederOptions o;
    o.hooks = tools.feeder_hooks();
    std::string error;
    if (!gesture::PadActions::parse(pad_actions, o.pad_actions, error)) fail_msg("%s", error.c_str());
    StrokeFeeder feeder(hal::make_replay_source(script.recording(), hal::ReplayPace::fast), size, o);
    feeder.play_to_end(session.canvas());
  }
  uint64_t hash() const { return hash_of(session.canvas()); }
  size_t count(VisitAction::Kind kind) const {
    size_t n = 0;
    for (const VisitAction& a : actions) n += a.kind == kind;
    return n;
  }
};

JournalScene scene_of(const Kiosk&) { return {first_model, size, default_view}; }

// Strokes, undo, redo, a stamp, a confirmed clear, undo of the clear and of the last stroke.
PenScript busy_visit(const Kiosk& k) {
  PenScript s;
  first_stroke(s);
  second_stroke(s);
  s.tap(k.button(ToolKind::undo));
  s.tap(k.button(ToolKind::redo));
  s.tap(k.button(ToolKind::stamp, 1));
  s.tap(330, 210);
  s.tap(k.button(ToolKind::brush, 0));
  third_stroke(s);
  s.tap(k.button(ToolKind::clear));
  s.tap(k.button(ToolKind::clear));
  s.tap(k.button(ToolKind::undo));
  s.tap(k.button(ToolKind::undo));
  return s;
}

void a_restored_journal_draws_and_undoes_as_before(void**) {
  const std::string path = furrow_test::group_dir() + "/journal";
  Kiosk live;
  std::string error;
  {
    std::unique_ptr<Journal> j = Journal::open(path, scene_of(live), error);
    if (!j) fail_msg("%s", error.c_str());
    live.journal = j.get();
    live.play(busy_visit(live));
    j->flush();
    live.journal = nullptr;
  }
  using Kind = VisitAction::Kind;
  assert_int_equal(live.count(Kind::stroke), 3);
  assert_int_equal(live.count(Kind::stamp), 1);
  assert_int_equal(live.count(Kind::undo), 3);
  assert_int_equal(live.count(Kind::redo), 1);
  assert_int_equal(live.count(Kind::clear), 1);

  Kiosk restored;
  std::unique_ptr<Journal> j = Journal::open(path, scene_of(restored), error);
  if (!j) fail_msg("%s", error.c_str());
  assert_int_equal(j->actions_read(), live.actions.size());
  restore_journal(*j, restored.tools.visit());
  restored.tools.history().lay_ink(restored.session.canvas());
  restored.tools.changed();
  assert_true(restored.hash() == live.hash());
  assert_int_equal(restored.tools.history().entries(), live.tools.history().entries());
  assert_int_equal(restored.tools.history().undoable(), live.tools.history().undoable());
  assert_true(restored.tools.state().can_redo);

  // Undo twice (the stamp, then the second stroke), redo once: the same pictures in both.
  for (ToolKind step : {ToolKind::undo, ToolKind::undo, ToolKind::redo, ToolKind::redo, ToolKind::redo}) {
    const uint64_t before = live.hash();
    PenScript s;
    s.tap(live.button(step));
    live.play(s);
    restored.play(s);
    assert_true(restored.hash() == live.hash());
    assert_true(live.hash() != before);
  }
}

void a_frame_button_undoes_and_a_pad_clear_can_be_undone(void**) {
  Kiosk only_first;
  PenScript a;
  first_stroke(a);
  only_first.play(a);

  Kiosk k;
  PenScript b;
  first_stroke(b);
  second_stroke(b);
  const uint64_t blank_hash = Kiosk().hash();
  b.pad_button(1);  // undo
  k.play(b, "button:1=undo,button:2=redo,button:3=clear");
  assert_true(k.hash() == only_first.hash());
  PenScript c;
  c.pad_button(3);  // clear: no second press asked
  k.play(c, "button:1=undo,button:2=redo,button:3=clear");
  assert_true(k.hash() == blank_hash);
  PenScript d;
  d.pad_button(1);  // the clear undone
  k.play(d, "button:1=undo,button:2=redo,button:3=clear");
  assert_true(k.hash() == only_first.hash());
  using Kind = VisitAction::Kind;
  assert_int_equal(k.count(Kind::undo), 2);
  assert_int_equal(k.count(Kind::clear), 1);
}

// The kiosk loop on the dummy driver, two models listed, a scripted pen on the simulated clock.
struct LoopRun {
  uint64_t hash = 0;
  size_t shown = 0;
  size_t entries_per_model[2] = {0, 0};
};

// Where the model targets are: the strip of a kiosk with two models at this size.
const Rect& model_button(int model) {
  static const ToolStrip strip(size, setup(2).strip);
  return strip.find(ToolId{ToolKind::model, model})->rect;
}

LoopRun run_loop(const PenScript& script, int64_t idle_timeout_us = 600 * second) {
  std::unique_ptr<Display> display = furrow_test::open_dummy_window(size.width, size.height);
  std::string error;
  Session session(Model::load(first_model), size, default_view);
  session.add_model(Model::load(second_model), default_view);
  if (!display->create_frame(size.width, size.height, error)) fail_msg("%s", error.c_str());
  VisitorTools tools(session.canvas(), size, setup(2));
  StampPainter stamps(session.canvas(), session.model(), tools);
  FeederOptions o;
  o.hooks = tools.feeder_hooks();
  hal::ReplayOptions ro;
  ro.pace = hal::ReplayPace::realtime;
  ro.max_pause_us = 0;
  PenConnection pen(hal::make_replay_source(script.recording(), ro), size, o);
  KioskLoopOptions lo;
  lo.exit_when_done = true;
  lo.threads = 2;
  lo.idle_timeout_us = idle_timeout_us;
  lo.tools = &tools;
  lo.stamps = &stamps;
  KioskLoop loop(*display, session, pen, lo);
  tools.set_turn_target(&loop.turner());
  tools.set_model_target(&loop);
  if (!loop.show_background()) fail_msg("the background did not render");
  loop.run();
  loop.finish();
  LoopRun r;
  r.hash = hash_of(session.canvas());
  r.shown = session.shown();
  for (size_t m = 0; m < 2; ++m) {
    Visit& v = tools.visit();
    r.entries_per_model[m] = (v.show_model(m), v.history().entries());
  }
  return r;
}

uint64_t blank_hash(const char* model) {
  Session s(Model::load(model), size, default_view);
  s.render_background(2);
  return hash_of(s.canvas());
}

void a_tap_switches_models_and_each_keeps_its_drawing(void**) {
  PenScript drawn;
  first_stroke(drawn);
  const LoopRun first = run_loop(drawn);
  assert_true(first.hash != blank_hash(first_model));
  assert_int_equal(first.shown, 0);

  PenScript to_second = drawn;
  to_second.tap(model_button(1));
  const LoopRun on_second = run_loop(to_second);
  assert_int_equal(on_second.shown, 1);
  assert_true(on_second.hash == blank_hash(second_model));

  // Drawing on the second model, then back to the first: its drawing exactly as it was.
  PenScript back = to_second;
  second_stroke(back);
  back.tap(model_button(0));
  const LoopRun returned = run_loop(back);
  assert_int_equal(returned.shown, 0);
  assert_true(returned.hash == first.hash);
  assert_int_equal(returned.entries_per_model[0], 1);
  assert_int_equal(returned.entries_per_model[1], 1);

  // And the second model's drawing comes back on it as drawn there.
  PenScript only_second;
  only_second.tap(model_button(1));
  second_stroke(only_second);
  const LoopRun second_drawn = run_loop(only_second);
  PenScript again = back;
  again.tap(model_button(1));
  const LoopRun second_again = run_loop(again);
  assert_int_equal(second_again.shown, 1);
  assert_true(second_again.hash == second_drawn.hash);
  assert_true(second_drawn.hash != blank_hash(second_model));
}

void the_idle_reset_returns_to_the_first_model_clean(void**) {
  PenScript s;
  first_stroke(s);
  s.tap(model_button(1));
  second_stroke(s);
  s.away(5 * second, 320, 200);
  const LoopRun r = run_loop(s, 3 * second);
  assert_int_equal(r.shown, 0);
  assert_true(r.hash == blank_hash(first_model));
  assert_int_equal(r.entries_per_model[0], 0);
  assert_int_equal(r.entries_per_model[1], 0);
}

// The bookkeeping a restart does: another model's drawing apart, a view kept, all gone at reset.
void a_visit_applies_every_kind_of_action(void**) {
  using Kind = VisitAction::Kind;
  Visit v(2);
  Stroke s;
  s.points.resize(3);
  const ViewAngles turned{fx::from_int(30), fx::from_int(10)};
  for (const VisitAction& a : {VisitAction{Kind::stroke, s, 0, {}}, VisitAction{Kind::model, {}, 1, {}},
                               VisitAction{Kind::stamp, s, 0, {}}, VisitAction{Kind::stroke, s, 0, {}},
                               VisitAction{Kind::undo, {}, 0, {}}, VisitAction{Kind::view, {}, 0, turned}})
    assert_true(v.apply(a));
  assert_int_equal(v.model(), 1);
  assert_true(v.view() && *v.view() == turned);
  assert_int_equal(v.history().undoable(), 1);
  assert_true(v.history().can_redo());
  assert_false(v.apply(VisitAction{Kind::model, {}, 2, {}}));  // not listed
  assert_true(v.apply(VisitAction{Kind::model, {}, 0, {}}));
  assert_false(v.view().has_value());
  assert_int_equal(v.history().entries(), 1);
  assert_true(v.apply(VisitAction{Kind::idle_reset, {}, 0, {}}));
  assert_int_equal(v.model(), 0);
  for (size_t m = 0; m < 2; ++m) {
    v.show_model(m);
    assert_int_equal(v.history().entries(), 0);
  }
}

// Every kind of action survives the journal's bytes.
void every_action_reads_back_from_the_journal(void**) {
  using Kind = VisitAction::Kind;
  Stroke s;
  s.points.resize(2);
  s.points[1].pressure = fx::ratio(1, 3);
  const ViewAngles turned{fx::from_int(-40), fx::from_int(5)};
  const std::vector<VisitAction> actions = {
      {Kind::stroke, s, 0, {}}, {Kind::stamp, s, 0, {}}, {Kind::undo, {}, 0, {}}, {Kind::redo, {}, 0, {}},
      {Kind::clear, {}, 0, {}}, {Kind::model, {}, 3, {}}, {Kind::view, {}, 0, turned}, {Kind::idle_reset, {}, 0, {}}};
  std::string text = journal_header() + encode_scene({"builtin:sphere,builtin:torus", size, default_view});
  for (const VisitAction& a : actions) text += encode_action(a);
  const JournalContents c = read_journal_text(text);
  assert_true(c.tail_problem.empty());
  assert_int_equal(c.actions.size(), actions.size());
  for (size_t i = 0; i < actions.size(); ++i) {
    assert_true(c.actions[i].kind == actions[i].kind);
    assert_int_equal(c.actions[i].model, actions[i].model);
    assert_true(c.actions[i].view == actions[i].view);
    assert_int_equal(c.actions[i].stroke.points.size(), actions[i].stroke.points.size());
  }
  assert_true(c.actions[1].stroke.points[1].pressure == fx::ratio(1, 3));
}

// The idle reset leaves the journal holding its scene alone; what comes after is kept.
void the_idle_reset_compacts_the_journal(void**) {
  const std::string path = furrow_test::group_dir() + "/compacted";
  const JournalScene scene{first_model, size, default_view};
  Kiosk k;
  PenScript s;
  first_stroke(s);
  second_stroke(s);
  std::string error;
  {
    std::unique_ptr<Journal> j = Journal::open(path, scene, error);
    if (!j) fail_msg("%s", error.c_str());
    k.journal = j.get();
    k.play(s);
    assert_true(furrow_test::read_file(path).size() > 1000);
    k.tools.reset();
    assert_true(furrow_test::read_file(path) == journal_header() + encode_scene(scene));
    PenScript after;
    first_stroke(after);
    k.session.canvas().clear_ink();
    k.play(after);
    j->flush();
    k.journal = nullptr;
  }
  Kiosk restored;
  std::unique_ptr<Journal> j = Journal::open(path, scene, error);
  if (!j) fail_msg("%s", error.c_str());
  assert_int_equal(j->actions_read(), 1);
  restore_journal(*j, restored.tools.visit());
  restored.tools.history().lay_ink(restored.session.canvas());
  assert_true(restored.hash() == k.hash());
}

// The whole kiosk, killed by nothing but restarted on its journal: two models, a turned view,
// strokes on each, an undo; the restart shows the same model, view and picture.
void the_kiosk_restarts_on_the_model_and_view_it_showed(void**) {
  const std::string dir = furrow_test::group_dir() + "/restart";
  mkdir(dir.c_str(), 0700);
  const std::string conf = dir + "/furrow.conf", journal = dir + "/journal";
  FILE* f = std::fopen(conf.c_str(), "w");
  std::fprintf(f, "[kiosk]\nmodels = %s, %s\n", first_model, second_model);
  std::fclose(f);
  StripSpec spec;
  spec.dpi = fallback_dpi;  // what a headless display says
  spec.models = 2;
  const ToolStrip strip(size, spec);
  const auto at = [&](ToolKind kind, int index = 0) { return strip.find(ToolId{kind, index})->rect; };
  PenScript s;
  first_stroke(s);
  s.tap(at(ToolKind::model, 1));
  second_stroke(s);
  s.tap(at(ToolKind::undo));
  s.tap(at(ToolKind::redo));
  s.tap(at(ToolKind::model, 0));
  s.tap(at(ToolKind::turn));
  s.line(300, 200, 360, 210);
  s.tap(at(ToolKind::turn));
  third_stroke(s);
  write_recording(s.recording(), dir + "/visit.fpen", "fpen");
  write_recording(PenScript().recording(), dir + "/nothing.fpen", "fpen");
  const auto kiosk = [&](const char* recording) {
    const furrow_test::RunResult r = furrow_test::run_furrow({"kiosk", "--config", conf, "--journal", journal, "--size", "640x400",
                                                              "--replay", dir + "/" + recording, "--exit-when-done",
                                                              "--snapshot", dir + "/shot.png"});
    if (r.status != 0) fail_msg("kiosk: %s", r.err.c_str());
    return furrow_test::hash_line(r.out);
  };
  const std::string live = kiosk("visit.fpen");
  const JournalContents c = read_journal_text(furrow_test::read_file(journal));
  size_t models = 0, views = 0, redos = 0;
  for (const VisitAction& a : c.actions) {
    models += a.kind == VisitAction::Kind::model;
    views += a.kind == VisitAction::Kind::view;
    redos += a.kind == VisitAction::Kind::redo;
  }
  assert_int_equal(models, 2);
  assert_int_equal(views, 1);
  assert_int_equal(redos, 1);
  const std::string restarted = kiosk("nothing.fpen");
  assert_string_equal(restarted.c_str(), live.c_str());
  // Not the unturned first model's picture: the turn and the strokes came back.
  Session plain(Model::load(first_model), size, default_view);
  plain.render_background(2);
  assert_true(restarted != hash_hex(hash_of(plain.canvas())));
}

// The settings' list at start: a model that does not load is named and left out, the kiosk
// draws on with the others; none loading is one line and exit 1; --model overrides the list.
void listed_models_that_do_not_load_are_named(void**) {
  const std::string dir = furrow_test::group_dir();
  const auto config = [&](const char* name, const char* models) {
    const std::string path = dir + "/" + name;
    FILE* f = std::fopen(path.c_str(), "w");
    std::fprintf(f, "[pen]\nrotate = 0\n[kiosk]\nmodels = %s\n", models);
    std::fclose(f);
    return path;
  };
  const std::vector<std::string> run{"kiosk", "--demo", "--exit-when-done", "--size", "160x120", "--snapshot", dir + "/shot.png"};
  std::vector<std::string> args = run;
  args.insert(args.end(), {"--config", config("some.conf", "builtin:sphere, builtin:vase")});
  const furrow_test::RunResult some = furrow_test::run_furrow(args);
  assert_int_equal(some.status, 0);
  assert_true(furrow_test::contains(some.err, "some.conf: models: builtin:vase: unknown builtin model"));
  assert_true(furrow_test::contains(some.err, "(left out)"));
  args = run;
  args.insert(args.end(), {"--config", config("none.conf", "builtin:vase")});
  furrow_test::expect_one_line_error(furrow_test::run_furrow(args), "none.conf: models: none of the listed models loads", 1);
  args.insert(args.end(), {"--model", "builtin:sphere"});
  const furrow_test::RunResult given = furrow_test::run_furrow(args);
  assert_int_equal(given.status, 0);
  assert_true(given.err.empty());
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(a_restored_journal_draws_and_undoes_as_before),
      cmocka_unit_test(a_frame_button_undoes_and_a_pad_clear_can_be_undone),
      cmocka_unit_test(a_tap_switches_models_and_each_keeps_its_drawing),
      cmocka_unit_test(the_idle_reset_returns_to_the_first_model_clean),
      cmocka_unit_test(a_visit_applies_every_kind_of_action),
      cmocka_unit_test(every_action_reads_back_from_the_journal),
      cmocka_unit_test(the_idle_reset_compacts_the_journal),
      cmocka_unit_test(listed_models_that_do_not_load_are_named),
      cmocka_unit_test(the_kiosk_restarts_on_the_model_and_view_it_showed),
  };
  return cmocka_run_group_tests(tests, furrow_test::make_group_dir, furrow_test::remove_group_dir);
}
