// Months, not minutes: the headless kiosk loop fed with recordings looped at full speed (the
// bundled demo and the Wacom recordings of ../shared/data/evemu, rescaled to one tablet), with
// the visitor's tools and their history, an undo every few strokes and a redo after every other
// undo, and the pen away long enough for an idle reset every few passes. Reports the resident
// memory after the first pass (every buffer touched) and at the end, and along the way.
//
//   build/bin/bench_soak [--events N] [--size WxH] [--model SPEC] [--idle-every PASSES]
//                        [--undo-every STROKES]
//
// Defaults: 10 million pen events, 1920x1080, the seashell (the demo is drawn for it), an idle
// reset every 4 passes (0: never, so the drawing reaches its bound and stays there), an undo
// every 5 strokes. Under the ASan build a shorter run
// (--events 200000) ends with LeakSanitizer's report.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "hal/replay/replay.hpp"
#include "host/display/display.hpp"
#include "host/kiosk/kiosk_loop.hpp"
#include "host/kiosk/pen_connection.hpp"
#include "host/kiosk/tools.hpp"
#include "host/model.hpp"
#include "host/recordings.hpp"
#include "host/session.hpp"

using namespace furrow;
using namespace furrow::host;

namespace {

double resident_mb() {
  long pages = 0, resident = 0;
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (f) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

int32_t rescale(int32_t v, const hal::AxisRange& from, const hal::AxisRange& to) {
  const int64_t span = int64_t(from.max) - from.min;
  if (span <= 0) return to.min;
  return int32_t(to.min + (int64_t(v) - from.min) * (int64_t(to.max) - to.min) / span);
}

// The recording's samples in the units of `info`'s tablet.
hal::Recording in_units_of(hal::Recording r, const hal::PenDeviceInfo& info) {
  for (hal::PenSample& s : r.samples) {
    s.x = rescale(s.x, r.info.x, info.x);
    s.y = rescale(s.y, r.info.y, info.y);
    s.pressure = rescale(s.pressure, r.info.pressure, info.pressure);
  }
  r.info = info;
  r.pad_events.clear();
  return r;
}

// The recordings one after another, again and again, each started a little after the last one
// ended; every idle_every passes the pause is longer than the idle timeout.
class LoopedRecordings final : public hal::PenSource {
 public:
  LoopedRecordings(std::vector<hal::Recording> recordings, uint64_t events, int idle_every, int64_t idle_gap_us)
      : recordings_(std::move(recordings)), limit_(events), idle_every_(idle_every), idle_gap_us_(idle_gap_us) {}
  const hal::PenDeviceInfo& info() const override { return recordings_.front().info; }
  const std::string& error() const override { return error_; }
  int64_t next_due_us() const override {
    if (events_ >= limit_) return -1;
    return inner_ ? inner_->next_due_us() : next_start_us_;
  }
  hal::SourceState read(std::vector<hal::PenSample>& out, int64_t now_us) override {
    if (events_ >= limit_) return hal::SourceState::finished;
    if (!inner_) {
      if (now_us < next_start_us_) return hal::SourceState::active;
      inner_ = hal::make_replay_source(recordings_[next_ % recordings_.size()], hal::ReplayPace::realtime);
      ++next_;
    }
    const size_t before = out.size();
    const hal::SourceState state = inner_->read(out, now_us);
    events_ += out.size() - before;
    if (state == hal::SourceState::finished) {
      inner_.reset();
      ++passes_;
      const bool idle = idle_every_ > 0 && passes_ % uint64_t(idle_every_) == 0;
      next_start_us_ = now_us + (idle ? idle_gap_us_ : 50'000);
    } else if (state == hal::SourceState::failed) {
      error_ = inner_->error();
      return state;
    }
    return events_ >= limit_ ? hal::SourceState::finished : hal::SourceState::active;
  }
  uint64_t events() const { return events_; }
  uint64_t passes() const { return passes_; }

 private:
  std::vector<hal::Recording> recordings_;
  std::unique_ptr<hal::PenSource> inner_;
  uint64_t limit_, events_ = 0, passes_ = 0;
  size_t next_ = 0;
  int idle_every_;
  int64_t idle_gap_us_, next_start_us_ = 0;
  std::string error_;
};

// The resident memory after the first pass of the recordings (every buffer touched), and every
// 5% of the events.
class Watch final : public LoopObserver, public IdleListener {
 public:
  explicit Watch(const LoopedRecordings& source) : source_(source) {}
  void presented(int64_t, int64_t) override {}
  bool enough() const override {
    if (source_.passes() != seen_passes_) {
      seen_passes_ = source_.passes();
      if (seen_passes_ == 1) after_first_mb_ = resident_mb();
      const uint64_t step = source_.events() * 20 / limit_;  // in twentieths
      if (step > printed_steps_) {
        printed_steps_ = step;
        std::printf("  %3d%%  %10llu events  %5llu passes  %4llu idle resets  resident %.1f MB\n", int(step * 5),
                    (unsigned long long)source_.events(), (unsigned long long)seen_passes_,
                    (unsigned long long)idle_resets_, resident_mb());
        std::fflush(stdout);
      }
    }
    return false;
  }
  void idle_reset() override { ++idle_resets_; }
  uint64_t limit_ = 1;
  mutable uint64_t seen_passes_ = 0, printed_steps_ = 0;
  mutable double after_first_mb_ = 0;
  uint64_t idle_resets_ = 0;

 private:
  const LoopedRecordings& source_;
};

std::vector<hal::Recording> soak_recordings() {
  std::vector<hal::Recording> out;
  out.push_back(embedded_demo());
  const std::string shared = FURROW_SHARED_DATA "/evemu/";
  for (const char* name : {"Wacom_Intuos4_6x9.stylus-drag.events", "Wacom_Intuos4_6x9.stylus-move.events",
                           "Wacom_Intuos4_6x9.stylus-tap.events", "Wacom_Cintiq_12WX.events",
                           "UC-LOGIC_Tablet_WP5540U_Pen.events"}) {
    try {
      out.push_back(in_units_of(import_recording(shared + name, ImportFiles{}).recording, out.front().info));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_soak: %s%s: %s (left out)\n", shared.c_str(), name, e.what());
    }
  }
  return out;
}

struct Config {
  uint64_t events = 10'000'000;
  Size size{1920, 1080};
  std::string model = "builtin:seashell";
  int idle_every = 4;
  int undo_every = 5;
};

Config parse(int argc, char** argv) {
  Config c;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--events" && v) c.events = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--size" && v && std::sscanf(argv[++i], "%dx%d", &c.size.width, &c.size.height) == 2) continue;
    else if (a == "--model" && v) c.model = argv[++i];
    else if (a == "--idle-every" && v) c.idle_every = std::atoi(argv[++i]);
    else if (a == "--undo-every" && v) c.undo_every = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "bench_soak: unknown or incomplete option '%s'\n", a.c_str());
      std::exit(2);
    }
  }
  if (c.events == 0 || c.size.width <= 0 || c.size.height <= 0) {
    std::fprintf(stderr, "bench_soak: --events and --size must be positive\n");
    std::exit(2);
  }
  return c;
}

int run(const Config& c) {
  const double at_start_mb = resident_mb();
  setenv("SDL_VIDEODRIVER", "dummy", 0);
  DisplayOptions d;
  d.window_width = c.size.width;
  d.window_height = c.size.height;
  std::string error;
  std::unique_ptr<Display> display = Display::open(d, error);
  if (!display || !display->create_frame(c.size.width, c.size.height, error)) {
    std::fprintf(stderr, "bench_soak: %s\n", error.c_str());
    return 1;
  }
  Model model = Model::load(c.model);
  const ViewAngles view = model.preferred_view();
  // As the kiosk sets them up (cmd_kiosk.cpp): its canvas limits, its stroke bound, one owner
  // of the strokes.
  Session session(std::move(model), c.size, view, kiosk_canvas_limits());
  VisitorTools tools(session.canvas(), c.size, ToolsSetup{});
  FeederOptions drawing;
  drawing.hooks = tools.feeder_hooks();
  drawing.max_stroke_points = kiosk_stroke_points;
  drawing.kept_strokes_budget_bytes = 0;
  // An undo every undo_every strokes, and a redo after every other undo.
  uint64_t strokes = 0, undos = 0, redos = 0;
  const auto done = drawing.hooks.stroke_done;
  drawing.hooks.stroke_done = [&](const Stroke& s) {
    if (done) done(s);
    if (c.undo_every <= 0 || ++strokes % uint64_t(c.undo_every) != 0) return;
    if (tools.history().undo(session.canvas())) ++undos;
    if (undos % 2 == 0 && tools.history().redo(session.canvas())) ++redos;
  };
  const int64_t idle_gap_us = int64_t(default_idle_timeout_s + 5) * 1'000'000;
  auto looped = std::make_unique<LoopedRecordings>(soak_recordings(), c.events, c.idle_every, idle_gap_us);
  LoopedRecordings& source = *looped;
  PenConnection pen(std::move(looped), c.size, drawing);
  Watch watch(source);
  watch.limit_ = c.events;
  KioskLoopOptions o;
  o.exit_when_done = true;
  o.observer = &watch;
  o.idle_listener = &watch;
  o.tools = &tools;
  KioskLoop loop(*display, session, pen, o);
  if (!loop.show_background()) return 1;
  const double after_background_mb = resident_mb();
  const std::string idle = c.idle_every > 0 ? "an idle reset every " + std::to_string(c.idle_every) + " passes" : "no idle reset";
  std::printf("soak: %s at %dx%d, %llu pen events from the demo and %zu other recordings, %s, undo every %d strokes\n",
              c.model.c_str(), c.size.width, c.size.height, (unsigned long long)c.events, soak_recordings().size() - 1,
              idle.c_str(), c.undo_every);
  std::fflush(stdout);
  loop.run();
  loop.finish();
  const double at_end_mb = resident_mb();
  const StrokeFeeder* f = pen.feeder();
  std::printf("events %llu  passes %llu  strokes %llu  undos %llu  redos %llu  idle resets %llu\n",
              (unsigned long long)source.events(), (unsigned long long)source.passes(),
              (unsigned long long)(f ? f->strokes() : 0), (unsigned long long)undos, (unsigned long long)redos,
              (unsigned long long)watch.idle_resets_);
  std::printf("kept: drawing %.2f MB of its %.2f MB bound (%llu strokes refused there), feeder %.2f MB, canvas skeleton %d points\n",
              double(tools.visit().bytes()) / (1 << 20), double(tools.visit().budget()) / (1 << 20),
              (unsigned long long)tools.refused(), double(f ? f->kept_strokes_bytes() : 0) / (1 << 20),
              session.canvas().skeleton_size());
  std::printf("resident: %.1f MB before the display, %.1f MB after the background, %.1f MB after the first pass, "
              "%.1f MB at the end: growth %+.2f MB since the first pass\n",
              at_start_mb, after_background_mb, watch.after_first_mb_, at_end_mb, at_end_mb - watch.after_first_mb_);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_soak: %s\n", e.what());
    return 1;
  }
}
