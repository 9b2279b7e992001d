// Pen to screen: the whole kiosk loop (the pen source, gestures, the turtle's strokes, a
// frame's budget of hatching, uploads, presents) timed from each pen sample to the present that
// shows it, for each way to the screen (SDL's renderer with a streaming texture, or the window's
// surface and its dirty rectangles) and each size. Then what one present costs on each path, in
// the process's CPU time (steadier than wall time on a shared machine, and it counts a
// renderer's own threads).
//
//   build/bin/bench_kiosk [--size WxH]... [--present texture|surface]... [--seconds S]
//                         [--model SPEC] [--no-hatch] [--presents N]
//
// The pen is the bundled demo replayed at its recorded pace (200 Hz), its first S seconds
// (default 12), with a timer descriptor the loop waits on, as it waits on a tablet's. A sample is
// due when the recording says; it arrives when the loop reads it. Latencies leave out the wait for
// the refresh slot (presents keep to 60 Hz): a sample counts from the later of its due time (or
// its read) and the opening of the slot its frame waited for, to the present call's return.
//
// On SDL's offscreen driver by default (SDL_VIDEODRIVER=offscreen when neither it nor DISPLAY is
// set); under xvfb-run the window is a real X11 window:
//   xvfb-run -a -s "-screen 0 1920x1080x24" build/bin/bench_kiosk --size 1920x1080 --present surface
// one size and path a process: under Xvfb a second window in the same process could not reach
// the server ("x11 not available").
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "hal/replay/replay.hpp"
#include "host/display/display.hpp"
#include "host/hatch_options.hpp"
#include "host/kiosk/kiosk_loop.hpp"
#include "host/kiosk/pen_connection.hpp"
#include "host/model.hpp"
#include "host/motif_file.hpp"
#include "host/platform.hpp"
#include "host/recordings.hpp"
#include "host/session.hpp"

using namespace furrow;
using namespace furrow::host;

namespace {

struct Arrival {
  int64_t due_us, read_us;
};

// The demo at its recorded pace, with a descriptor that turns readable when a sample is due.
class TimedReplay final : public hal::PenSource {
 public:
  explicit TimedReplay(hal::Recording r) : first_t_(r.samples.empty() ? 0 : r.samples.front().t_us) {
    hal::ReplayOptions o;
    o.pace = hal::ReplayPace::realtime;
    inner_ = hal::make_replay_source(std::move(r), o);
    timer_ = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  }
  ~TimedReplay() override { close(timer_); }
  const hal::PenDeviceInfo& info() const override { return inner_->info(); }
  const std::string& error() const override { return inner_->error(); }
  int poll_fd() const override { return timer_; }
  int64_t next_due_us() const override { return inner_->next_due_us(); }
  hal::SourceState read(std::vector<hal::PenSample>& out, int64_t now_us) override {
    uint64_t expirations;
    while (::read(timer_, &expirations, sizeof expirations) > 0) {
    }
    if (origin_ < 0) origin_ = now_us;
    const size_t before = out.size();
    state_ = inner_->read(out, now_us);
    for (size_t i = before; i < out.size(); ++i) arrivals_.push_back({origin_ + out[i].t_us - first_t_, now_us});
    arm(inner_->next_due_us());
    return state_;
  }
  const std::vector<Arrival>& arrivals() const { return arrivals_; }
  bool finished() const { return state_ == hal::SourceState::finished; }

 private:
  void arm(int64_t due_us) {
    itimerspec t{};
    if (due_us >= 0) {
      t.it_value.tv_sec = due_us / 1000000;
      t.it_value.tv_nsec = (due_us % 1000000) * 1000 + 1;
    }
    timerfd_settime(timer_, TFD_TIMER_ABSTIME, &t, nullptr);
  }
  std::unique_ptr<hal::PenSource> inner_;
  int64_t first_t_, origin_ = -1;
  int timer_;
  hal::SourceState state_ = hal::SourceState::active;
  std::vector<Arrival> arrivals_;
};

// Each present shows every sample read before it.
class Latencies final : public LoopObserver {
 public:
  explicit Latencies(const TimedReplay& source) : source_(source) {}
  void presented(int64_t slot_us, int64_t done_us) override {
    const std::vector<Arrival>& a = source_.arrivals();
    for (; shown_ < a.size(); ++shown_) {
      from_read_.push_back(double(done_us - std::max(a[shown_].read_us, slot_us)));
      from_due_.push_back(double(done_us - std::max(a[shown_].due_us, slot_us)));
      with_slot_.push_back(double(done_us - a[shown_].due_us));
    }
    ++presents_;
  }
  void nothing_to_show() override {
    unseen_ += source_.arrivals().size() - shown_;
    shown_ = source_.arrivals().size();
  }
  bool enough() const override { return source_.finished() && shown_ == source_.arrivals().size(); }
  size_t unseen_ = 0;  // samples that changed nothing on screen
  std::vector<double> from_read_, from_due_, with_slot_;
  uint64_t presents_ = 0;

 private:
  const TimedReplay& source_;
  size_t shown_ = 0;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(p * double(v.size() - 1) + 0.5))];
}

struct Config {
  std::vector<Size> sizes;
  std::vector<PresentPath> paths;
  int64_t seconds = 12;
  std::string model = "builtin:seashell";  // the demo is drawn for it
  bool hatch = true;
  int presents = 300;
};

const char* path_name(PresentPath p) { return p == PresentPath::surface ? "surface" : p == PresentPath::texture ? "texture" : "auto"; }

std::unique_ptr<Display> open_display(Size size, PresentPath path) {
  DisplayOptions o;
  o.fullscreen = false;
  o.window_width = size.width;
  o.window_height = size.height;
  o.present = path;
  o.present_headless = true;
  std::string error;
  std::unique_ptr<Display> d = Display::open(o, error);
  if (!d || !d->create_frame(size.width, size.height, error)) {
    std::fprintf(stderr, "bench_kiosk: %s\n", error.c_str());
    std::exit(1);
  }
  return d;
}

void run_loop(const Config& c, Size size, PresentPath path) {
  hal::Recording demo = embedded_demo();
  const int64_t end = demo.samples.front().t_us + c.seconds * 1000000;
  demo.samples.erase(std::remove_if(demo.samples.begin(), demo.samples.end(), [&](const hal::PenSample& s) { return s.t_us > end; }),
                     demo.samples.end());
  std::unique_ptr<Display> display = open_display(size, path);
  Model model = Model::load(c.model);
  const ViewAngles view = model.preferred_view();
  Session session(std::move(model), size, view);
  auto timed = std::make_unique<TimedReplay>(std::move(demo));
  const TimedReplay& source = *timed;
  PenConnection pen(std::move(timed), size);
  Latencies watch(source);
  KioskLoopOptions lo;
  lo.real_time = true;
  lo.observer = &watch;
  KioskLoop loop(*display, session, pen, lo);
  if (!loop.show_background()) return;
  const Motif gosper = load_motif("gosper", false);
  HatchOptionText text{HatchOptionNames::kiosk, "gosper"};
  text.count = 1000000;  // painting all the while
  if (c.hatch) loop.start_hatching(gosper, resolve_hatch_params(text, session.model()));
  const DisplayStats before = display->stats();
  const int64_t t0 = monotonic_us();
  loop.run();
  const double seconds = double(monotonic_us() - t0) / 1e6;
  const DisplayStats& after = display->stats();
  std::printf("%-9s %-9s %-8s %4dx%-4d %5zu %6.1f/s | %6.2f %6.2f %6.2f | %6.2f %6.2f %6.2f | %6.2f | %7.2f %6.2f %s\n",
              display->driver().c_str(), display->renderer_name().c_str(), path_name(display->path()), size.width, size.height,
              watch.from_due_.size(), double(watch.presents_) / seconds, percentile(watch.from_read_, 0.5) / 1000,
              percentile(watch.from_read_, 0.99) / 1000, percentile(watch.from_read_, 1) / 1000,
              percentile(watch.from_due_, 0.5) / 1000, percentile(watch.from_due_, 0.99) / 1000,
              percentile(watch.from_due_, 1) / 1000, percentile(watch.with_slot_, 0.5) / 1000,
              double(after.present_us - before.present_us) / 1000 / double(watch.presents_ ? watch.presents_ : 1),
              double(after.pixels_sent - before.pixels_sent) / 1e6 / double(watch.presents_ ? watch.presents_ : 1),
              loop.painter() ? (std::to_string(loop.painter()->progress().motifs_done) + " motifs").c_str() : "no hatching");
}

// The process's CPU time: a renderer may draw on threads of its own (Mesa's llvmpipe does).
int64_t process_cpu_ns() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return int64_t(t.tv_sec) * 1000000000 + t.tv_nsec;
}

// One present after a stroke's typical change (a 24x24 rectangle), in thread CPU time and wall.
void present_cost(const Config& c, Size size, PresentPath path) {
  std::unique_ptr<Display> display = open_display(size, path);
  std::vector<uint32_t> frame(size_t(size.width) * size.height, 0xffe8e2d6u);
  display->upload_all(frame.data());
  display->present();
  std::vector<double> cpu, wall;
  DirtyRects dirty;
  for (int i = 0; i < c.presents; ++i) {
    const int x = (i * 37) % (size.width - 24), y = (i * 53) % (size.height - 24);
    for (int r = 0; r < 24; ++r) std::fill_n(&frame[size_t(y + r) * size.width + x], 24, 0xff2b2f3au - uint32_t(i));
    dirty.add(Rect{x, y, x + 24, y + 24});
    const int64_t c0 = process_cpu_ns(), w0 = monotonic_us();
    display->upload(frame.data(), dirty);
    display->present();
    cpu.push_back(double(process_cpu_ns() - c0) / 1000);
    wall.push_back(double(monotonic_us() - w0));
  }
  std::printf("%-9s %-9s %-8s %4dx%-4d | %9.1f %9.1f | %9.1f %9.1f\n", display->driver().c_str(), display->renderer_name().c_str(),
              path_name(display->path()), size.width, size.height, percentile(cpu, 0.5), percentile(cpu, 0.99),
              percentile(wall, 0.5), percentile(wall, 0.99));
}

int64_t thread_cpu_ns() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return int64_t(t.tv_sec) * 1000000000 + t.tv_nsec;
}

// What one turn of hatching costs the loop's thread, at the budget it paints with while the pen
// is in range and at the whole frame's.
void increment_cost(const Config& c, Size size) {
  Model model = Model::load(c.model);
  const ViewAngles view = model.preferred_view();
  Session session(std::move(model), size, view);
  session.render_background();
  const Motif gosper = load_motif("gosper", false);
  HatchOptionText text{HatchOptionNames::kiosk, "gosper"};
  text.count = 1000000;
  HatchParams params = resolve_hatch_params(text, session.model());
  fit_hatch_to_view(params, session.model(), session.camera());
  HatchPainter painter(session.canvas(), gosper.lsystem, params);
  for (int budget : {HatchPainter::frame_budget / 4, HatchPainter::frame_budget}) {
    std::vector<double> cpu;
    for (int i = 0; i < c.presents; ++i) {
      const int64_t c0 = thread_cpu_ns();
      painter.run(budget);
      cpu.push_back(double(thread_cpu_ns() - c0) / 1000);
      session.canvas().dirty().clear();
    }
    std::printf("%4dx%-4d budget %4d sub-steps | %9.1f %9.1f %9.1f\n", size.width, size.height, budget, percentile(cpu, 0.5),
                percentile(cpu, 0.99), percentile(cpu, 1));
  }
}

bool parse_args(int argc, char** argv, Config& c) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool more = i + 1 < argc;
    if (a == "--size" && more) {
      Size s;
      if (std::sscanf(argv[++i], "%dx%d", &s.width, &s.height) != 2) return false;
      c.sizes.push_back(s);
    } else if (a == "--present" && more) {
      const std::string p = argv[++i];
      if (p != "texture" && p != "surface" && p != "auto") return false;
      c.paths.push_back(p == "texture" ? PresentPath::texture : p == "surface" ? PresentPath::surface : PresentPath::automatic);
    } else if (a == "--seconds" && more) {
      c.seconds = std::atoll(argv[++i]);
    } else if (a == "--presents" && more) {
      c.presents = std::atoi(argv[++i]);
    } else if (a == "--model" && more) {
      c.model = argv[++i];
    } else if (a == "--no-hatch") {
      c.hatch = false;
    } else {
      return false;
    }
  }
  if (c.sizes.empty()) c.sizes = {{1920, 1080}, {1280, 800}};
  if (c.paths.empty()) c.paths = {PresentPath::texture, PresentPath::surface};
  return c.seconds > 0 && c.presents > 0;
}

}  // namespace

int main(int argc, char** argv) {
  Config c;
  if (!parse_args(argc, argv, c)) {
    std::fprintf(stderr, "usage: bench_kiosk [--size WxH]... [--present texture|surface|auto]... [--seconds S] [--model SPEC] "
                         "[--no-hatch] [--presents N]\n");
    return 2;
  }
  // One driver for every run: SDL would fall back to another one quietly if X11 failed.
  if (!std::getenv("SDL_VIDEODRIVER")) setenv("SDL_VIDEODRIVER", std::getenv("DISPLAY") ? "x11" : "offscreen", 1);
  double load[1] = {0};
  getloadavg(load, 1);
  std::printf("sample to present, ms (the wait for the refresh slot left out); %s, hatching %s, %lld s of the demo; "
              "load average %.1f\n",
              c.model.c_str(), c.hatch ? "gosper all the while" : "off", (long long)c.seconds, load[0]);
  std::printf("%-9s %-9s %-8s %-9s %5s %8s | %-20s | %-20s | %6s | %-14s\n", "driver", "renderer", "path", "size", "samp",
              "presents", "read->present p50 p99 max", "due->present p50 p99 max", "w/slot", "present ms Mpx");
  for (Size s : c.sizes)
    for (PresentPath p : c.paths) run_loop(c, s, p);
  std::printf("\none present after a 24x24 change, %d presents, microseconds\n", c.presents);
  std::printf("%-9s %-9s %-8s %-9s | %-19s | %-19s\n", "driver", "renderer", "path", "size", "process CPU p50 p99", "wall p50 p99");
  for (Size s : c.sizes)
    for (PresentPath p : c.paths) present_cost(c, s, p);
  if (c.hatch) {
    std::printf("\none turn of hatching (gosper), %d turns, thread CPU microseconds\n", c.presents);
    std::printf("%-9s %-17s | %9s %9s %9s\n", "size", "budget", "p50", "p99", "max");
    for (Size s : c.sizes) increment_cost(c, s);
  }
  return 0;
}
