// furrow-make-demo: writes the bundled demo recording (data/demo.fpen), or with --full-drawing
// a visitor who draws until the kiosk's drawing is at its memory bound (the worst case the
// kiosk's memory is measured with, docs/PERFORMANCE.md).
//
// A scripted visitor on a medium Wacom-like tablet paints across the middle of the object:
// five hatching waves, a spiral, a small flower with a stem and a leaf, and a looping flourish,
// with the pressure swelling in at the start of each stroke and tapering out at its end, at a
// steady 200 Hz and a relaxed hand speed (about 10 cm/s), hovering between strokes, leaving
// proximity once in the middle and again at the end.
//
// Every value is computed with integers (a Q30 sine of our own and the core's integer square
// root, no libm), so the tool writes the same bytes on every machine; a test regenerates the
// file and compares it with the committed one.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "device/fixed/fixed.hpp"
#include "hal/replay/replay.hpp"

namespace {

using furrow::hal::PenDeviceInfo;
using furrow::hal::PenSample;
using furrow::hal::PenTool;

constexpr int64_t one = int64_t(1) << 30;        // Q30 one
constexpr int64_t sample_period_us = 5000;      // 200 Hz
constexpr int64_t ms_per_sample = 5;
// Script units to device units (see Visitor::on_tablet).
constexpr int64_t script_scale_num = 4, script_scale_den = 5;

const PenDeviceInfo demo_device = [] {
  PenDeviceInfo d;
  d.name = "Furrow demo pen (Wacom Intuos-like, 224 x 140 mm)";
  d.x = {0, 44704, 200};
  d.y = {0, 27940, 200};
  d.pressure = {0, 8191, 0};
  d.tilt_x = {-64, 63, 1};
  d.tilt_y = {-64, 63, 1};
  return d;
}();

// Angles are binary: 2^32 is one full turn, so they wrap by themselves.
constexpr int64_t turn = int64_t(1) << 32;

// sin of a binary angle, Q30: Taylor series up to x^19 on one quarter turn (error ~1e-9).
int64_t sin_q30(int64_t angle) {
  const uint32_t a = uint32_t(angle & (turn - 1));
  const uint32_t quadrant = a >> 30;
  int64_t frac = a & (uint32_t(one) - 1);
  if (quadrant & 1) frac = one - frac;
  const int64_t x = (frac * furrow::q30_half_pi) >> 30;  // radians
  const int64_t x2 = (x * x) >> 30;
  int64_t t = one;
  for (int64_t k = 9; k >= 1; --k) t = one - ((x2 * t) >> 30) / ((2 * k) * (2 * k + 1));
  const int64_t s = (x * t) >> 30;
  return (quadrant & 2) ? -s : s;
}
int64_t cos_q30(int64_t angle) { return sin_q30(angle + turn / 4); }

// a * b for Q30 b, rounded to nearest (ties up).
int64_t mulq(int64_t a, int64_t b) { return (a * b + (one >> 1)) >> 30; }

// u^2 (3 - 2u): eases in and out.
int64_t smoothstep(int64_t u) {
  if (u <= 0) return 0;
  if (u >= one) return one;
  return mulq(mulq(u, u), 3 * one - 2 * u);
}

// Fractions of a turn.
constexpr int64_t turns(int64_t num, int64_t den) { return turn * num / den; }
// u (Q30) times num/den turns, without the overflow of forming turns(num, den) * u first.
constexpr int64_t turns_at(int64_t u, int64_t num, int64_t den) { return u * 4 * num / den; }

struct Point {
  int64_t x = 0, y = 0;
};
Point operator+(Point a, Point b) { return {a.x + b.x, a.y + b.y}; }
Point operator-(Point a, Point b) { return {a.x - b.x, a.y - b.y}; }
Point lerp(Point a, Point b, int64_t u) { return {a.x + mulq(b.x - a.x, u), a.y + mulq(b.y - a.y, u)}; }
Point polar(int64_t r, int64_t angle) { return {mulq(r, cos_q30(angle)), mulq(r, sin_q30(angle))}; }
int64_t length(Point p) { return int64_t(furrow::isqrt64(uint64_t(p.x * p.x + p.y * p.y))); }
// `d` scaled to length `len` (device units).
Point with_length(Point d, int64_t len) {
  const int64_t l = length(d);
  return l == 0 ? Point{} : Point{d.x * len / l, d.y * len / l};
}
Point perpendicular(Point d) { return {d.y, -d.x}; }  // a quarter turn towards the screen's top for d = (1, 0)

// The curves: u in [0, one] to a point in device units.

// A line from a to b with a sine wave across it.
auto wave(Point a, Point b, int64_t amplitude, int64_t periods_num, int64_t periods_den, int64_t phase) {
  return [=](int64_t u) {
    const Point across = perpendicular(b - a);
    // The amplitude breathes a little along the line, as a hand's does.
    const int64_t amp = mulq(amplitude, one - one / 5 + mulq(one / 5, sin_q30(turns_at(u, 3, 4) + phase)));
    const int64_t off = mulq(amp, sin_q30(turns_at(u, periods_num, periods_den) + phase));
    return lerp(a, b, u) + with_length(across, off);
  };
}

// An Archimedean spiral from the centre out; the angle runs with sqrt(u) so the pen moves at
// an even speed along it instead of crawling round the middle.
auto spiral(Point centre, int64_t r_min, int64_t r_max, int64_t total_turns_num, int64_t total_turns_den,
            int64_t start_angle) {
  return [=](int64_t u) {
    const int64_t s = int64_t(furrow::isqrt64(uint64_t(u) << 30));
    const int64_t r = r_min + mulq(r_max - r_min, s);
    return centre + polar(r, start_angle + turns_at(s, total_turns_num, total_turns_den));
  };
}

// Five round petals drawn as loops out of the centre and back in one stroke, the first one
// pointing along `rotation`.
auto flower(Point centre, int64_t radius, int64_t rotation) {
  return [=](int64_t u) {
    const int64_t scaled = u * 5;
    const int64_t k = scaled >> 30 < 4 ? scaled >> 30 : 4;  // which petal
    const int64_t s = scaled - (k << 30);                  // where in it
    // Petals of slightly different lengths look drawn rather than plotted.
    const int64_t r = mulq(radius, one - one / 10 + mulq(one / 10, sin_q30(turns(3 * k, 5))));
    const int64_t out = mulq(r, sin_q30(turns_at(s, 1, 2)));
    const int64_t side = mulq(mulq(r, one * 2 / 5), sin_q30(turns_at(s, 1, 1)));
    const int64_t dir = rotation + turns(k, 5);
    return centre + polar(out, dir) + polar(side, dir + turns(1, 4));
  };
}

auto circle(Point centre, int64_t radius, int64_t turns_num, int64_t turns_den, int64_t start_angle) {
  return [=](int64_t u) { return centre + polar(radius, start_angle + turns_at(u, turns_num, turns_den)); };
}

auto bezier(Point p0, Point p1, Point p2) {
  return [=](int64_t u) { return lerp(lerp(p0, p1, u), lerp(p1, p2, u), u); };
}

// A leaf from `base` to base + tip along one side and back along the other: a lens, pointed
// at both ends, `width` across at its widest.
auto leaf(Point base, Point tip, int64_t width) {
  return [=](int64_t u) {
    const int64_t a = turns_at(u, 1, 1);
    const int64_t along = (one - cos_q30(a)) / 2;
    const int64_t bulge = mulq(mulq(2 * width, along), one - along);
    const int64_t across = u < one / 2 ? bulge : -bulge;
    return base + Point{mulq(tip.x, along), mulq(tip.y, along)} + with_length(perpendicular(tip), across);
  };
}

// Cursive loops along a gently waving baseline from a to b (a prolate trochoid).
auto flourish(Point a, Point b, int64_t loop_radius, int64_t loops) {
  return [=](int64_t u) {
    const Point dir = b - a;
    const int64_t phi = turns_at(u, loops, 1);
    const int64_t r = mulq(loop_radius, one - one / 8 + mulq(one / 4, sin_q30(turns_at(u, 1, 1))));
    const int64_t back = -mulq(r, sin_q30(phi));
    const int64_t up = mulq(r, one - cos_q30(phi)) + mulq(300, sin_q30(turns_at(u, 1, 2)));
    return lerp(a, b, u) + with_length(dir, back) + with_length(perpendicular(dir), up);
  };
}

// The visitor: turns moves and strokes into 200 Hz samples.
class Visitor {
 public:
  std::vector<PenSample> samples;
  int strokes = 0;

  // The pen comes into proximity at `at`.
  void enter(Point at) {
    pos_ = at;
    in_range_ = true;
    sample(pos_, 0, false);
  }

  // The pen leaves proximity: one last report, then nothing for `ms`.
  void leave(int ms) {
    PenSample s = base_sample(pos_);
    s.tool = PenTool::none;
    s.in_proximity = false;
    s.tilt_x = s.tilt_y = 0;
    samples.push_back(s);
    in_range_ = false;
    t_us_ += sample_period_us + int64_t(ms) * 1000;
  }

  // Moves in the air along a slight arc, easing in and out.
  void hover_to(Point to, int ms) {
    const Point from = pos_;
    const int64_t n = ms / ms_per_sample;
    const Point bow = with_length(perpendicular(to - from), length(to - from) / 14);
    for (int64_t i = 1; i <= n; ++i) {
      const int64_t u = smoothstep(one * i / n);
      const int64_t lift = sin_q30(turns_at(one * i / n, 1, 2));
      sample(lerp(from, to, u) + Point{mulq(bow.x, lift), mulq(bow.y, lift)}, 0, false);
    }
    pos_ = to;
  }

  // Holds the pen in the air.
  void pause(int ms) {
    for (int64_t i = 0; i < ms / ms_per_sample; ++i) sample(pos_, 0, false);
  }

  // Puts the tip down at curve(0), follows the curve in `ms` and lifts it at curve(1).
  // peak_permille: the strongest pressure, in thousandths of the full range.
  template <typename Curve>
  void stroke(Curve curve, int ms, int peak_permille, int64_t swell_phase) {
    const int64_t n = ms / ms_per_sample;
    // Speed: a ramp up over the first eighth and down over the last, never quite stopping.
    const int64_t ramp = n / 8 < 3 ? 3 : n / 8;
    std::vector<int64_t> along(size_t(n) + 1, 0);
    for (int64_t i = 0; i < n; ++i) {
      const int64_t in = smoothstep((2 * i + 1) * one / (2 * ramp));
      const int64_t out = smoothstep((2 * (n - i) - 1) * one / (2 * ramp));
      const int64_t speed = (one / 6 + mulq(one - one / 6, mulq(in, out))) >> 14;  // Q16
      along[size_t(i) + 1] = along[size_t(i)] + speed;
    }
    const int64_t peak = int64_t(demo_device.pressure.max) * peak_permille / 1000;
    const int64_t attack = n / 5 < 14 ? (n / 5 < 2 ? 2 : n / 5) : 14;  // about 70 ms
    const int64_t release = n * 28 / 100 < 2 ? 2 : n * 28 / 100;
    Point last = curve(0);
    for (int64_t i = 0; i <= n; ++i) {
      const int64_t u = along[size_t(i)] * one / along[size_t(n)];
      const int64_t tau = one * i / n;
      int64_t p = mulq(peak, one / 8 + mulq(one - one / 8, smoothstep(one * i / attack)));
      p = mulq(p, one / 20 + mulq(one - one / 20, smoothstep(one * (n - i) / release)));
      p = mulq(p, one - one / 8 + mulq(one / 8, sin_q30(turns_at(tau, 3, 2) + swell_phase)));
      if (p < 40) p = 40;  // the tip is down: the tablet reports some pressure
      last = curve(u);
      sample(last, int32_t(p), true);
    }
    // The lift: the hand carries on a little as the tip comes off.
    const Point before = curve(along[size_t(n) - 1] * one / along[size_t(n)]);
    pos_ = last + (last - before);
    sample(pos_, 0, false);
    ++strokes;
  }

  int64_t now_us() const { return t_us_; }

 private:
  // The script is drawn in its own units around the tablet's centre; here it is scaled down to
  // keep well inside the object's outline.
  static Point on_tablet(Point p) {
    return {(demo_device.x.min + demo_device.x.max) / 2 + p.x * script_scale_num / script_scale_den,
            (demo_device.y.min + demo_device.y.max) / 2 + p.y * script_scale_num / script_scale_den};
  }

  PenSample base_sample(Point p) {
    PenSample s;
    const Point d = on_tablet(p);
    s.t_us = t_us_;
    s.x = int32_t(clamp(d.x, demo_device.x.min, demo_device.x.max));
    s.y = int32_t(clamp(d.y, demo_device.y.min, demo_device.y.max));
    // The pen leans to the right and towards the visitor, swaying slowly.
    const int64_t sec = t_us_ / 1000;  // ms
    s.tilt_x = int32_t(27 + mulq(5, sin_q30(turns(sec, 7300))));
    s.tilt_y = int32_t(15 + mulq(4, sin_q30(turns(sec, 5100) + turns(1, 3))));
    s.tool = PenTool::pen;
    return s;
  }

  void sample(Point p, int32_t pressure, bool tip) {
    // A little tremor and sensor noise, from a fixed-seed generator.
    rng_ = rng_ * 1664525u + 1013904223u;
    PenSample s = base_sample(p);
    s.x = int32_t(clamp(s.x + int64_t((rng_ >> 16) % 5) - 2, demo_device.x.min, demo_device.x.max));
    s.y = int32_t(clamp(s.y + int64_t((rng_ >> 24) % 5) - 2, demo_device.y.min, demo_device.y.max));
    s.pressure = pressure;
    s.in_proximity = in_range_;
    s.tip_down = tip;
    samples.push_back(s);
    t_us_ += sample_period_us;
  }

  static int64_t clamp(int64_t v, int64_t lo, int64_t hi) { return v < lo ? lo : (v > hi ? hi : v); }

  int64_t t_us_ = 0;
  Point pos_{};
  bool in_range_ = false;
  uint32_t rng_ = 0x2545f491u;
};

// The script. Positions are offsets from the tablet's centre, which the default mapping puts at
// the centre of the screen where the object is. Scaled onto the tablet, every stroke stays
// within about 8800 device units (44 mm) of it: within three quarters of the object's radius
// on a 16:9 screen, and less on squarer ones.
Visitor perform() {
  Visitor v;
  v.enter(Point{11000, 9000});

  // Hatching waves across the upper middle, all drawn left to right like a hand hatches.
  Point start = Point{-9200, -5800};
  v.hover_to(start, 520);
  for (int64_t k = 0; k < 5; ++k) {
    const Point a = Point{-9200 + 150 * k, -5800 + 1250 * k};
    const Point b = Point{8600 + 100 * k, -4900 + 1250 * k};
    v.stroke(wave(a, b, 620 + 40 * k, 7, 4, turns(k * 9, 100)), int(760 - 20 * k), int(620 + 30 * k), turns(k, 5));
    if (k < 4) v.hover_to(Point{-9200 + 150 * (k + 1), -5800 + 1250 * (k + 1)}, 300);
  }
  v.pause(350);

  // A spiral, lower left.
  const Point spiral_centre = Point{-5000, 3500};
  const auto sp = spiral(spiral_centre, 150, 2400, 11, 4, turns(1, 8));
  v.hover_to(sp(0), 450);
  v.stroke(sp, 2800, 700, turns(1, 3));

  // The visitor lifts the pen away for a moment.
  v.hover_to(spiral_centre + Point{1500, -3400}, 250);
  v.leave(600);

  // A flower with a centre, a stem and a leaf, lower right.
  const Point flower_centre = Point{5000, 3300};
  const int64_t up = turns(3, 4);  // screen y grows downwards
  const auto fl = flower(flower_centre, 2300, up);
  v.enter(flower_centre + Point{900, -4200});
  v.hover_to(fl(0), 400);
  v.stroke(fl, 2600, 680, turns(1, 2));
  const auto middle = circle(flower_centre, 330, 6, 5, turns(1, 2));
  v.hover_to(middle(0), 220);
  v.stroke(middle, 450, 820, 0);
  const auto stem = bezier(flower_centre + Point{0, 700}, flower_centre + Point{650, 2800}, flower_centre + Point{-450, 4300});
  v.hover_to(stem(0), 260);
  v.stroke(stem, 620, 640, turns(1, 4));
  const Point stem_middle = stem(one / 2);
  const auto lf = leaf(stem_middle, Point{-1900, -1000}, 560);
  v.hover_to(lf(0), 200);
  v.stroke(lf, 700, 600, turns(2, 3));
  v.pause(300);

  // A looping flourish along the bottom, like an underline signed with a flourish.
  const auto fr = flourish(Point{-8200, 7800}, Point{2200, 7400}, 700, 6);
  v.hover_to(fr(0), 650);
  v.stroke(fr, 3200, 660, turns(1, 6));

  // Away, out of range.
  v.hover_to(Point{12500, 10500}, 600);
  v.leave(0);
  return v;
}

// A visitor who hatches the middle of the object with 300 wavy strokes (at 1920x1080 each
// about 290 pixels across, more than the drawing's bound holds), turns the object with a drag
// from the background, tries one more stroke, hovers 2 s and leaves for 5 s (an idle reset on
// a short timeout).
Visitor perform_full_drawing() {
  Visitor v;
  v.enter(Point{-7000, -8000});
  for (int64_t k = 0; k < 300; ++k) {
    const int64_t y = -6500 + (k * 290) % 10000;
    const Point a{k % 2 ? 4200 : -4200, y}, b{k % 2 ? -4200 : 4200, y + 300};
    v.hover_to(a, 100);
    v.stroke(wave(a, b, 300, 12, 1, turns(k, 7)), 500, 650, turns(k, 5));
  }
  v.hover_to(Point{-20000, 0}, 400);
  v.stroke(bezier(Point{-20000, 0}, Point{-17000, 200}, Point{-14000, 0}), 400, 600, 0);
  v.hover_to(Point{-3000, 2000}, 300);
  v.stroke(wave(Point{-3000, 2000}, Point{3000, 2000}, 300, 6, 1, 0), 300, 650, 0);
  v.pause(2000);
  v.leave(5000);
  v.enter(Point{12500, 10500});
  v.leave(0);
  return v;
}

int usage(FILE* to) {
  std::fputs(
      "usage: furrow-make-demo [--full-drawing] OUTPUT.fpen\n"
      "Writes the bundled demo pen recording (the repository keeps it as data/demo.fpen); with\n"
      "--full-drawing, a visitor who draws until the kiosk's drawing is at its memory bound.\n",
      to);
  return to == stdout ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) return usage(stdout);
  const bool full = argc == 3 && std::strcmp(argv[1], "--full-drawing") == 0;
  if ((argc != 2 && !full) || argv[argc - 1][0] == '\0' || argv[argc - 1][0] == '-') return usage(stderr);
  const std::string path = argv[argc - 1];

  const Visitor v = full ? perform_full_drawing() : perform();
  furrow::hal::RecordingWriter writer;
  std::string error;
  if (!writer.open(path, demo_device, error)) {
    std::fprintf(stderr, "furrow-make-demo: %s\n", error.c_str());
    return 1;
  }
  writer.write_comment(full ? "A visitor who fills the drawing: written by furrow-make-demo --full-drawing (tools/make_demo_recording.cpp)."
                            : "The bundled demo: written by furrow-make-demo (tools/make_demo_recording.cpp); regenerate it, do not edit it.");
  for (const PenSample& s : v.samples) writer.write(s);
  if (!writer.close(error)) {
    std::fprintf(stderr, "furrow-make-demo: %s\n", error.c_str());
    return 1;
  }
  const int64_t ms = (v.samples.back().t_us - v.samples.front().t_us) / 1000;
  std::printf("furrow-make-demo: wrote %zu samples, %d strokes, %lld.%03lld s to %s\n", v.samples.size(), v.strokes,
              static_cast<long long>(ms / 1000), static_cast<long long>(ms % 1000), path.c_str());
  return 0;
}
