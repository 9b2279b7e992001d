// How smooth and how late a filtered pen is, measured on a recording: what bench_gesture prints
// and test_gestures holds to the goal (jitter down 3x, at most a sample period of lag).
//
// Each sample goes through gesture::PenGestures (map to a 1920x1080 screen, 1€ filter) and the
// filtered point it ends at is compared with the same sample unfiltered, in millimetres on the
// tablet. Runs are stretches in proximity with one tip state (a filter restarts between them).
// - jitter: RMS length of the second difference over the samples of a run whose raw speed has
//   been below slow_mm_s for slow_for samples (hovering, or moving slowly; not the samples
//   where a filter is still catching up with a jump), taken for uneven intervals as twice the
//   distance of p[i] from the line between p[i-1] and p[i+1] at t[i] (p[i+1] - 2 p[i] + p[i-1]
//   when the intervals are even: tablets drop a report now and then, and a moving point would
//   otherwise count as jitter);
// - lag: at samples whose raw speed is at least drawing_mm_s, the distance of the filtered point
//   behind the raw one divided by the raw speed, in milliseconds; its mean.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "gesture/gesture.hpp"
#include "hal/replay/replay.hpp"

namespace pen_metrics {

inline constexpr double slow_mm_s = 10;
inline constexpr double drawing_mm_s = 40;
inline constexpr int slow_for = 8;

struct Trace {
  std::vector<double> x, y;  // mm
  std::vector<int64_t> t;
  std::vector<int> run;  // samples of one run share a number
};

// The points PenGestures ends each in-proximity sample at.
inline Trace trace(const furrow::hal::Recording& r, const furrow::gesture::GestureFilters& filters) {
  using namespace furrow;
  const calib::PenToScreen map(gesture::full_area(r.info), 1920, 1080);
  gesture::PenGestures g(r.info, map, filters);
  // The screen keeps the tablet's units square; millimetres follow each axis's resolution.
  const double mm_per_px_x = 1.0 / double(g.pixels_per_mm());
  const double mm_per_px_y = r.info.y.resolution > 0 && r.info.x.resolution > 0
                                 ? mm_per_px_x * r.info.x.resolution / r.info.y.resolution
                                 : mm_per_px_x;
  Trace out;
  int run = 0;
  bool was_in = false, was_down = false;
  int64_t last_t = 0;
  for (const hal::PenSample& s : r.samples) {
    g.feed(s, [](const gesture::GestureEvent&) {});
    if (!s.in_proximity) {
      was_in = false;
      continue;
    }
    if (!was_in || s.tip_down != was_down || s.t_us - last_t > gesture::OneEuroFilter::max_gap_us) ++run;
    was_in = true;
    was_down = s.tip_down;
    last_t = s.t_us;
    out.x.push_back(double(g.last().x) * mm_per_px_x);
    out.y.push_back(double(g.last().y) * mm_per_px_y);
    out.t.push_back(s.t_us);
    out.run.push_back(run);
  }
  return out;
}

struct Figures {
  double jitter_raw = 0, jitter = 0;  // mm RMS
  double lag_ms = 0;
  double period_ms = 0;  // median sample interval
  int slow_samples = 0, drawing_samples = 0;
  double reduction() const { return jitter > 0 ? jitter_raw / jitter : 0; }
};

// `raw` and `filtered` are traces of one recording (the same samples).
inline Figures compare(const Trace& raw, const Trace& filtered) {
  Figures f;
  double sum_raw = 0, sum = 0, lag = 0;
  std::vector<int64_t> dts;
  const size_t n = std::min(raw.x.size(), filtered.x.size());
  int slow_run = 0;  // samples in a row slower than slow_mm_s
  for (size_t i = 1; i + 1 < n; ++i) {
    if (raw.run[i - 1] != raw.run[i] || raw.run[i + 1] != raw.run[i]) {
      slow_run = 0;
      continue;
    }
    const int64_t dt_us = raw.t[i + 1] - raw.t[i - 1];
    if (dt_us <= 0) continue;
    dts.push_back(raw.t[i] - raw.t[i - 1]);
    const double vx = (raw.x[i + 1] - raw.x[i - 1]) * 1e6 / double(dt_us);
    const double vy = (raw.y[i + 1] - raw.y[i - 1]) * 1e6 / double(dt_us);
    const double speed = std::hypot(vx, vy);
    slow_run = speed < slow_mm_s ? slow_run + 1 : 0;
    if (slow_run > slow_for) {
      const double u = double(raw.t[i] - raw.t[i - 1]) / double(dt_us);
      const auto d2 = [&](const Trace& tr) {
        const double lx = tr.x[i - 1] + (tr.x[i + 1] - tr.x[i - 1]) * u, ly = tr.y[i - 1] + (tr.y[i + 1] - tr.y[i - 1]) * u;
        return 2 * std::hypot(tr.x[i] - lx, tr.y[i] - ly);
      };
      sum_raw += d2(raw) * d2(raw);
      sum += d2(filtered) * d2(filtered);
      ++f.slow_samples;
    } else if (speed >= drawing_mm_s) {
      lag += std::hypot(filtered.x[i] - raw.x[i], filtered.y[i] - raw.y[i]) / speed * 1000.0;
      ++f.drawing_samples;
    }
  }
  if (f.slow_samples) {
    f.jitter_raw = std::sqrt(sum_raw / f.slow_samples);
    f.jitter = std::sqrt(sum / f.slow_samples);
  }
  if (f.drawing_samples) f.lag_ms = lag / f.drawing_samples;
  if (!dts.empty()) {
    std::nth_element(dts.begin(), dts.begin() + long(dts.size() / 2), dts.end());
    f.period_ms = double(dts[dts.size() / 2]) / 1000.0;
  }
  return f;
}

// A fixed-cutoff low-pass (the 1€ filter with beta 0: a plain exponential filter) that takes
// the jitter of `r` down as much as `target` (a ratio), found by bisection on its cutoff.
inline furrow::gesture::OneEuroParams same_reduction_exponential(const furrow::hal::Recording& r, const Trace& raw,
                                                                 double target) {
  using namespace furrow;
  double lo = std::log(0.02), hi = std::log(200.0);
  gesture::GestureFilters f = gesture::GestureFilters::none();
  f.position = gesture::OneEuroParams{true, fx{}, fx{}, fx::from_int(1)};
  for (int i = 0; i < 30; ++i) {
    const double mid = (lo + hi) / 2;
    f.position.min_cutoff = fx::from_floating(std::exp(mid));
    const double got = compare(raw, trace(r, f)).reduction();
    (got > target ? lo : hi) = mid;  // a higher cutoff takes less away
  }
  f.position.min_cutoff = fx::from_floating(std::exp((lo + hi) / 2));
  return f.position;
}

}  // namespace pen_metrics
