// Ink benchmark at 1920x1080: per-segment raster cost of the fixed-point device code against a
// float reference of the same rasteriser (same shape, coverage, depth test and per-stroke
// blending), compositing cost per rectangle (fixed against float), and the whole pen-sample
// path (the pieces of one sample + compositing their rectangle) with its tail latency.
// Strokes: the recorded pen streams in shared/data/evemu, cut into pieces of at most 3 px as
// the canvas does, width 2..8 px from pressure; plus synthetic strokes of fixed width.
//
//   bench_ink [repeats]      (default 5)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <time.h>

#include "device/ink/ink.hpp"
#include "tests/support/fixed_double.hpp"
#include "tests/support/evemu.hpp"

#ifndef FURROW_SHARED_DATA
#define FURROW_SHARED_DATA "../shared/data"
#endif

using namespace furrow;
using furrow_test::to_fx;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int W = 1920, H = 1080;

double ns_since(Clock::time_point t0) { return std::chrono::duration<double, std::nano>(Clock::now() - t0).count(); }
// CPU time of this thread: excludes the time the scheduler gives to other processes, which on
// a shared two-core machine dominates the wall-clock tail.
double thread_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e9 + double(ts.tv_nsec);
}
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(p * double(v.size() - 1) + 0.5))];
}

// --- float reference rasteriser -----------------------------------------------------------------

struct FVertex {
  float x, y, depth, width;
  uint32_t color;
};
FVertex to_float(const InkVertex& v) {
  return {float(v.x.raw / 65536.0), float(v.y.raw / 65536.0), float(v.depth.raw / 65536.0), float(v.width.raw / 65536.0), v.color};
}

// Values here are never negative, so rounding is an add and a truncation (std::lround is a
// library call and would make the float side look slower than it needs to be).
inline uint32_t round_positive(float v) { return uint32_t(v + 0.5f); }

class FloatInk {
 public:
  void resize(int w, int h) {
    w_ = w, h_ = h;
    px_.assign(size_t(w) * h, 0);
    mark_.assign(size_t(w) * h, 0);
    serial_ = 0;
    open_ = false;
  }
  void clear() { resize(w_, h_); }
  void begin_stroke() { open_ = false; }
  const uint32_t* pixels() const { return px_.data(); }

  Rect draw(const FVertex& a, const FVertex& b, const int32_t* depth, float tol) {
    if (!open_ || a.x != end_x_ || a.y != end_y_) ++serial_, open_ = true;
    end_x_ = b.x, end_y_ = b.y;
    Piece p{a.x, a.y, b.x, b.y, std::clamp(a.width, 0.f, 16384.f), std::clamp(b.width, 0.f, 16384.f), a.depth, b.depth, {}, {}};
    for (int i = 0; i < 4; ++i) p.ca[i] = float((a.color >> (24 - 8 * i)) & 255), p.cb[i] = float((b.color >> (24 - 8 * i)) & 255);
    if (p.wa <= 0 && p.wb <= 0) return {};
    if ((p.wa < 1) != (p.wb < 1)) {
      const float t = (1 - p.wa) / (p.wb - p.wa);
      Piece first = p, second = p;
      first.bx = second.ax = p.ax + (p.bx - p.ax) * t;
      first.by = second.ay = p.ay + (p.by - p.ay) * t;
      first.wb = second.wa = 1;
      first.db = second.da = p.da + (p.db - p.da) * t;
      for (int i = 0; i < 4; ++i) first.cb[i] = second.ca[i] = p.ca[i] + (p.cb[i] - p.ca[i]) * t;
      return rect_union(piece(first, depth, tol), piece(second, depth, tol));
    }
    return piece(p, depth, tol);
  }

 private:
  struct Piece {
    float ax, ay, bx, by, wa, wb, da, db;
    float ca[4], cb[4];  // a r g b, straight
  };

  Rect piece(const Piece& s, const int32_t* depth, float tol) {
    const float ra = std::max(s.wa, 1.f) / 2, rb = std::max(s.wb, 1.f) / 2, rmax = std::max(ra, rb);
    const float dx = s.bx - s.ax, dy = s.by - s.ay, len = std::sqrt(dx * dx + dy * dy);
    const bool one_disc = len == 0 || std::fabs(ra - rb) >= len;
    const float cx = ra >= rb ? s.ax : s.bx, cy = ra >= rb ? s.ay : s.by;
    const float ux = len > 0 ? dx / len : 0, uy = len > 0 ? dy / len : 0;
    const float sn = one_disc ? 0 : (ra - rb) / len, cs = std::sqrt(1 - sn * sn);
    const bool thin = std::min(s.wa, s.wb) < 1;
    const float reach = rmax + 0.5f + 0.02f;
    const int y0 = std::max(0, int(std::ceil(std::min(s.ay, s.by) - reach - 0.5f)));
    const int y1 = std::min(h_ - 1, int(std::floor(std::max(s.ay, s.by) + reach - 0.5f)));
    const bool a_top = s.ay <= s.by;
    const float tx = a_top ? s.ax : s.bx, ty = a_top ? s.ay : s.by, bx = a_top ? s.bx : s.ax, by = a_top ? s.by : s.ay;
    const uint32_t serial = serial_ << 8;
    Rect changed{INT32_MAX, INT32_MAX, -1, -1};
    // The same prefetch of the piece's rows as the device code, so the ratio compares arithmetic.
    if (y1 - y0 < 48) {
      const int x_lo = std::max(0, int(std::floor(std::min(s.ax, s.bx) - reach)));
      const int x_hi = std::min(w_ - 1, int(std::floor(std::max(s.ax, s.bx) + reach)));
      for (int y = y0; y <= y1 && x_lo <= x_hi; ++y)
        for (int x = x_lo; x <= x_hi + 15; x += 16) {
          const size_t i = size_t(y) * w_ + std::min(x, x_hi);
          __builtin_prefetch(px_.data() + i, 1);
          __builtin_prefetch(mark_.data() + i, 1);
          if (depth) __builtin_prefetch(depth + i, 0);
        }
    }
    for (int y = y0; y <= y1; ++y) {
      const float yc = y + 0.5f;
      float sx0, sx1;
      if (by == ty) {
        sx0 = std::min(tx, bx), sx1 = std::max(tx, bx);
      } else {
        const float lo = std::max(yc - reach, ty), hi = std::min(yc + reach, by);
        if (lo > hi) continue;
        const float xl = tx + (lo - ty) * (bx - tx) / (by - ty), xh = tx + (hi - ty) * (bx - tx) / (by - ty);
        sx0 = std::min(xl, xh), sx1 = std::max(xl, xh);
      }
      const int x0 = std::max(0, int(std::ceil(sx0 - reach - 0.5f)));
      const int x1 = std::min(w_ - 1, int(std::floor(sx1 + reach - 0.5f)));
      const float py = yc - s.ay;
      for (int x = x0; x <= x1; ++x) {
        const float px = x + 0.5f - s.ax;
        const float u = px * ux + py * uy, v = std::fabs(py * ux - px * uy);
        float sd;
        if (one_disc) {
          sd = std::sqrt((x + 0.5f - cx) * (x + 0.5f - cx) + (yc - cy) * (yc - cy)) - rmax;
        } else {
          const float k = cs * u - sn * v;
          if (k < 0)
            sd = std::sqrt(px * px + py * py) - ra;
          else if (k > cs * len)
            sd = std::sqrt((px - dx) * (px - dx) + (py - dy) * (py - dy)) - rb;
          else
            sd = cs * v + sn * u - ra;
        }
        const float cover = std::clamp(0.5f - sd, 0.f, 1.f);
        if (cover <= 0) continue;
        const float t = len > 0 ? std::clamp(u / len, 0.f, 1.f) : 0.f;
        const size_t i = size_t(y) * w_ + x;
        if (depth) {
          if (depth[i] == INT32_MAX) continue;
          if (float(depth[i] / 65536.0) < s.da + (s.db - s.da) * t - tol) continue;
        }
        float strength = cover;
        if (thin) strength *= std::max(0.f, std::min(1.f, s.wa + (s.wb - s.wa) * t));
        float c[4];
        for (int k = 0; k < 4; ++k) c[k] = s.ca[k] + (s.cb[k] - s.ca[k]) * t;
        const uint32_t alpha = round_positive(c[0] * strength);
        const uint32_t before = (mark_[i] & 0xffffff00u) == serial ? (mark_[i] & 255u) : 0u;
        if (alpha <= before) continue;
        mark_[i] = serial | alpha;
        const float step = float(alpha - before) / float(255 - before);
        const uint32_t old = px_[i];
        const float src[4] = {255 * step, c[1] * step, c[2] * step, c[3] * step};
        uint32_t out = 0;
        for (int k = 0; k < 4; ++k) {
          const float d = float((old >> (24 - 8 * k)) & 255);
          out |= round_positive(std::min(255.f, src[k] + d * (1 - step))) << (24 - 8 * k);
        }
        if (out == old) continue;
        px_[i] = out;
        changed.x0 = std::min(changed.x0, x), changed.x1 = std::max(changed.x1, x + 1);
        changed.y0 = std::min(changed.y0, y), changed.y1 = std::max(changed.y1, y + 1);
      }
    }
    return changed.x1 < 0 ? Rect{} : changed;
  }

  int w_ = 0, h_ = 0;
  std::vector<uint32_t> px_, mark_;
  uint32_t serial_ = 0;
  bool open_ = false;
  float end_x_ = 0, end_y_ = 0;
};

void composite_float(const uint32_t* bg, const uint32_t* ink, uint32_t* frame, const Rect& r) {
  if (r.y1 - r.y0 <= 64 && r.x1 - r.x0 <= 256)  // the device code's prefetch, for a fair ratio
    for (int y = r.y0; y < r.y1; ++y)
      for (int x = r.x0; x < r.x1 + 15; x += 16) {
        const size_t i = size_t(y) * W + std::min(x, r.x1 - 1);
        __builtin_prefetch(ink + i, 0);
        __builtin_prefetch(bg + i, 0);
        __builtin_prefetch(frame + i, 1);
      }
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const size_t i = size_t(y) * W + x;
      const uint32_t p = ink[i];
      const float keep = 1 - float(p >> 24) / 255.f;
      uint32_t out = 0;
      for (int s = 0; s < 32; s += 8)
        out |= round_positive(std::min(255.f, float((p >> s) & 255) + float((bg[i] >> s) & 255) * keep)) << s;
      frame[i] = out;
    }
}

// --- workloads -----------------------------------------------------------------------------------

struct PenPoint {
  double x, y, pressure;
  bool down;
};

// The pen at each frame of a real recording, on the W x H frame; down where the pressure is > 0.
std::vector<PenPoint> load_evemu(const std::string& path, double max_x, double max_y, double max_p) {
  std::vector<furrow_test::EvemuPenPoint> frames;
  std::string error;
  if (!furrow_test::evemu_pen_points(path, max_x, max_y, max_p, W, H, frames, error)) {
    std::fprintf(stderr, "bench_ink: %s\n", error.c_str());
    std::exit(1);
  }
  std::vector<PenPoint> pts;
  for (const auto& f : frames) pts.push_back({f.x, f.y, f.pressure, f.pressure > 0});
  return pts;
}

struct Segment {
  InkVertex a, b;
};
// The pieces of one pen sample (what the canvas draws between two samples).
using SampleWork = std::vector<Segment>;
struct Stroke {
  std::vector<SampleWork> samples;
};

std::vector<int32_t> make_depth() {
  // A large ellipsoid filling most of the frame; no surface in the corners.
  std::vector<int32_t> d(size_t(W) * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double ex = (x + 0.5 - W / 2.0) / (W * 0.56), ey = (y + 0.5 - H / 2.0) / (H * 0.56);
      const double r2 = ex * ex + ey * ey;
      d[size_t(y) * W + x] = r2 >= 1 ? INT32_MAX : to_fx(10 - 2 * std::sqrt(1 - r2)).raw;
    }
  return d;
}

double depth_at(const std::vector<int32_t>& depth, double x, double y) {
  const int ix = std::clamp(int(x), 0, W - 1), iy = std::clamp(int(y), 0, H - 1);
  const int32_t d = depth[size_t(iy) * W + ix];
  return d == INT32_MAX ? 10.0 : d / 65536.0;
}

// Sample-to-sample moves cut into pieces of at most 3 px; widths 2..8 px from pressure.
std::vector<Stroke> strokes_from_pen(const std::vector<PenPoint>& pts, const std::vector<int32_t>& depth, Rgba color) {
  std::vector<Stroke> out;
  bool in_stroke = false;
  PenPoint last{};
  for (const PenPoint& p : pts) {
    if (!p.down) {
      in_stroke = false;
      continue;
    }
    if (!in_stroke) {
      out.push_back({});
      in_stroke = true;
      last = p;
      continue;
    }
    const double dist = std::hypot(p.x - last.x, p.y - last.y);
    const int n = std::max(1, int(std::ceil(dist / 3)));
    SampleWork work;
    for (int i = 0; i < n; ++i) {
      const double t0 = double(i) / n, t1 = double(i + 1) / n;
      auto vert = [&](double t) {
        const double x = last.x + (p.x - last.x) * t, y = last.y + (p.y - last.y) * t;
        const double pr = last.pressure + (p.pressure - last.pressure) * t;
        return InkVertex{to_fx(x), to_fx(y), to_fx(depth_at(depth, x, y) - 0.01), to_fx(2 + 6 * pr), color};
      };
      work.push_back({vert(t0), vert(t1)});
    }
    out.back().samples.push_back(std::move(work));
    last = p;
  }
  return out;
}

// Smooth random walks: pieces of 2..3 px, fixed width.
std::vector<Stroke> synthetic_strokes(double width, int strokes, int pieces, const std::vector<int32_t>& depth, uint32_t seed) {
  std::vector<Stroke> out;
  uint64_t s = seed;
  auto rnd = [&] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return double(s >> 11) / double(1ull << 53);
  };
  for (int k = 0; k < strokes; ++k) {
    Stroke st;
    double x = 300 + rnd() * (W - 600), y = 200 + rnd() * (H - 400), heading = rnd() * 6.283;
    SampleWork work;
    for (int i = 0; i < pieces; ++i) {
      heading += (rnd() - 0.5) * 0.6;
      const double step = 2 + rnd();
      const double nx = x + std::cos(heading) * step, ny = y + std::sin(heading) * step;
      work.push_back({InkVertex{to_fx(x), to_fx(y), to_fx(depth_at(depth, x, y) - 0.01), to_fx(width), 0xe0284070u},
                      InkVertex{to_fx(nx), to_fx(ny), to_fx(depth_at(depth, nx, ny) - 0.01), to_fx(width), 0xe0284070u}});
      x = nx, y = ny;
      if (work.size() == 4) st.samples.push_back(std::move(work)), work.clear();
    }
    out.push_back(std::move(st));
  }
  return out;
}

struct SegmentTiming {
  double fixed_ns = 0, float_ns = 0;            // thread CPU time
  double fixed_wall_ns = 0, float_wall_ns = 0;  // wall clock
  size_t segments = 0;
  int max_diff = 0;
  double differing = 0;  // fraction of inked pixels whose channels differ by more than 1
};

// Median cost per segment over chunks of 64 consecutive segments, fixed and float alternating
// chunk by chunk so both see the same machine state.
SegmentTiming time_segments(const std::vector<Stroke>& strokes, const std::vector<int32_t>& depth, int repeats) {
  InkLayer fixed_layer;
  FloatInk float_layer;
  fixed_layer.resize(W, H);
  float_layer.resize(W, H);
  std::vector<double> fixed_chunks, float_chunks, fixed_wall, float_wall;
  std::vector<const Segment*> all;
  std::vector<size_t> stroke_starts;
  for (const Stroke& st : strokes) {
    stroke_starts.push_back(all.size());
    for (const SampleWork& w : st.samples)
      for (const Segment& s : w) all.push_back(&s);
  }
  const fx tol = to_fx(0.05);
  constexpr size_t chunk = 64;
  for (int r = 0; r < repeats; ++r) {
    fixed_layer.clear();
    float_layer.clear();
    size_t next_start = 0;
    for (size_t i = 0; i < all.size(); i += chunk) {
      const size_t end = std::min(all.size(), i + chunk);
      size_t starts_before = next_start;
      double wf = 0, tf = 0, wg = 0, tg = 0;
      auto run_fixed = [&] {
        const double c0 = thread_ns();
        const auto t0 = Clock::now();
        for (size_t j = i, k = starts_before; j < end; ++j) {
          if (k < stroke_starts.size() && stroke_starts[k] == j) fixed_layer.begin_stroke(), ++k;
          fixed_layer.draw_segment(all[j]->a, all[j]->b, depth.data(), tol);
        }
        wf = ns_since(t0), tf = thread_ns() - c0;
      };
      auto run_float = [&] {
        const double c0 = thread_ns();
        const auto t0 = Clock::now();
        for (size_t j = i, k = starts_before; j < end; ++j) {
          if (k < stroke_starts.size() && stroke_starts[k] == j) float_layer.begin_stroke(), ++k;
          float_layer.draw(to_float(all[j]->a), to_float(all[j]->b), depth.data(), float(tol.raw / 65536.0));
        }
        wg = ns_since(t0), tg = thread_ns() - c0;
      };
      // Both read the same depth rows: whichever runs second finds them cached, so take turns.
      if ((i / chunk) % 2 == 0) {
        run_fixed();
        run_float();
      } else {
        run_float();
        run_fixed();
      }
      while (next_start < stroke_starts.size() && stroke_starts[next_start] < end) ++next_start;
      if (end - i == chunk) {
        fixed_chunks.push_back(tf / chunk), float_chunks.push_back(tg / chunk);
        fixed_wall.push_back(wf / chunk), float_wall.push_back(wg / chunk);
      }
    }
  }
  SegmentTiming out;
  out.fixed_ns = percentile(fixed_chunks, 0.5);
  out.float_ns = percentile(float_chunks, 0.5);
  out.fixed_wall_ns = percentile(fixed_wall, 0.5);
  out.float_wall_ns = percentile(float_wall, 0.5);
  out.segments = all.size();
  size_t inked = 0, differ = 0;
  for (size_t i = 0; i < size_t(W) * H; ++i) {
    const uint32_t a = fixed_layer.pixels()[i], b = float_layer.pixels()[i];
    if (a == 0 && b == 0) continue;
    ++inked;
    int d = 0;
    for (int s = 0; s < 32; s += 8) d = std::max(d, std::abs(int((a >> s) & 255) - int((b >> s) & 255)));
    out.max_diff = std::max(out.max_diff, d);
    differ += d > 1;
  }
  out.differing = inked ? double(differ) / double(inked) : 0;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 5;
  if (repeats <= 0) {
    std::fprintf(stderr, "bench_ink: repeats must be a positive number, got '%s'\n", argv[1]);
    return 1;
  }
  const std::string evemu = std::string(FURROW_SHARED_DATA) + "/evemu/";
  const std::vector<int32_t> depth = make_depth();

  std::vector<Stroke> pen;
  for (auto& s : strokes_from_pen(load_evemu(evemu + "Wacom_Intuos4_6x9.stylus-drag.events", 44704, 27940, 2047), depth, 0xff2b2f3au)) pen.push_back(s);
  for (auto& s : strokes_from_pen(load_evemu(evemu + "Wacom_Cintiq_12WX.events", 53020, 33440, 1023), depth, 0xc0a03020u)) pen.push_back(s);
  for (auto& s : strokes_from_pen(load_evemu(evemu + "UC-LOGIC_Tablet_WP5540U_Pen.events", 32767, 32767, 1023), depth, 0xff204080u)) pen.push_back(s);
  size_t pen_samples = 0;
  for (const Stroke& s : pen) pen_samples += s.samples.size();

  std::printf("ink benchmark, %dx%d, depth test on, %d repeats\n\n", W, H, repeats);
  std::printf("per segment, ns (median over chunks of 64 segments); thread CPU time | wall clock:\n");
  std::printf("  %-34s %8s %8s %8s %6s %8s %8s %8s %8s\n", "workload", "segments", "fixed", "float", "fx/fl", "fx wall", "fl wall",
              "max diff", ">1 level");
  struct Named {
    const char* name;
    std::vector<Stroke> strokes;
  };
  std::vector<Named> loads;
  loads.push_back({"recorded pen, 2..8 px by pressure", pen});
  loads.push_back({"synthetic, 2 px", synthetic_strokes(2, 200, 200, depth, 1)});
  loads.push_back({"synthetic, 5 px", synthetic_strokes(5, 200, 200, depth, 2)});
  loads.push_back({"synthetic, 8 px", synthetic_strokes(8, 200, 200, depth, 3)});
  loads.push_back({"synthetic, 0.6 px (faint)", synthetic_strokes(0.6, 200, 200, depth, 4)});
  for (const Named& l : loads) {
    const SegmentTiming t = time_segments(l.strokes, depth, repeats);
    std::printf("  %-34s %8zu %8.0f %8.0f %6.2f %8.0f %8.0f %8d %7.2f%%\n", l.name, t.segments, t.fixed_ns, t.float_ns,
                t.fixed_ns / t.float_ns, t.fixed_wall_ns, t.float_wall_ns, t.max_diff, 100 * t.differing);
  }

  // Compositing per rectangle, fixed against float, at random places.
  {
    InkLayer ink;
    ink.resize(W, H);
    for (const Stroke& s : loads[2].strokes)
      for (const SampleWork& w : s.samples)
        for (const Segment& g : w) ink.draw_segment(g.a, g.b, nullptr, fx{});
    // Translucent ink everywhere so no pixel takes the fast paths of alpha 0 or 255.
    for (int i = 0; i < 60; ++i) ink.draw_segment(InkVertex{to_fx(0), to_fx(i * 18.0), fx{}, to_fx(18), 0x80405060u}, InkVertex{to_fx(W), to_fx(i * 18.0 + 9), fx{}, to_fx(18), 0x80405060u}, nullptr, fx{});
    std::vector<uint32_t> bg(size_t(W) * H), frame(size_t(W) * H);
    for (size_t i = 0; i < bg.size(); ++i) bg[i] = 0xff000000u | uint32_t(i * 2654435761u >> 8);
    std::printf("\ncomposite per rectangle at random places, translucent ink everywhere (median; thread CPU time | wall):\n");
    std::printf("  %-12s %10s %10s %6s %11s %10s %10s\n", "rect", "fixed us", "float us", "fx/fl", "fixed ns/px", "fx wall", "fl wall");
    for (const int side : {8, 16, 64, 256, 0}) {
      const int rw = side ? side : W, rh = side ? side : H;
      // Small rectangles are timed in batches so the clock's own cost does not count.
      const int batch = side == 0 ? 1 : (side >= 256 ? 2 : (side >= 64 ? 20 : 200));
      const int samples = side == 0 ? 4 * repeats : 20 * repeats;
      std::vector<double> tf, tg, wf, wg;
      uint32_t s = 7;
      std::vector<Rect> rects(static_cast<size_t>(batch), Rect{});
      for (int c = 0; c < samples; ++c) {
        for (Rect& r : rects) {
          s = s * 1103515245u + 12345u;
          const int x = side ? int(s >> 8) % (W - rw) : 0, y = side ? int(s >> 4) % (H - rh) : 0;
          r = Rect{x, y, x + rw, y + rh};
        }
        auto run_fixed = [&] {
          const double c0 = thread_ns();
          const auto t0 = Clock::now();
          for (const Rect& r : rects) composite(bg.data(), ink, frame.data(), r);
          wf.push_back(ns_since(t0) / batch);
          tf.push_back((thread_ns() - c0) / batch);
        };
        auto run_float = [&] {
          const double c0 = thread_ns();
          const auto t0 = Clock::now();
          for (const Rect& r : rects) composite_float(bg.data(), ink.pixels(), frame.data(), r);
          wg.push_back(ns_since(t0) / batch);
          tg.push_back((thread_ns() - c0) / batch);
        };
        // The same rectangles for both: whichever runs second finds them cached, so take turns.
        if (c % 2 == 0) {
          run_fixed();
          run_float();
        } else {
          run_float();
          run_fixed();
        }
      }
      const double mf = percentile(tf, 0.5), mg = percentile(tg, 0.5);
      char label[32];
      std::snprintf(label, sizeof label, "%dx%d", rw, rh);
      std::printf("  %-12s %10.2f %10.2f %6.2f %11.2f %10.2f %10.2f\n", label, mf / 1000, mg / 1000, mf / mg, mf / (double(rw) * rh),
                  percentile(wf, 0.5) / 1000, percentile(wg, 0.5) / 1000);
    }
  }

  // The pen-sample path: the pieces of one sample, then compositing their rectangle.
  {
    InkLayer ink;
    ink.resize(W, H);
    std::vector<uint32_t> bg(size_t(W) * H, 0xffd0d0d0u), frame(size_t(W) * H);
    const fx tol = to_fx(0.05);
    auto run = [&](const std::vector<Stroke>& strokes, const char* name) {
      std::vector<double> us, cpu_us;
      size_t pieces = 0, samples = 0;
      for (int r = 0; r < repeats; ++r) {
        ink.clear();
        for (const Stroke& st : strokes) {
          ink.begin_stroke();
          for (const SampleWork& w : st.samples) {
            const double c0 = thread_ns();
            const auto t0 = Clock::now();
            Rect touched{};
            for (const Segment& g : w) touched = rect_union(touched, ink.draw_segment(g.a, g.b, depth.data(), tol));
            composite(bg.data(), ink, frame.data(), touched);
            us.push_back(ns_since(t0) / 1000);
            cpu_us.push_back((thread_ns() - c0) / 1000);
            pieces += w.size();
            ++samples;
          }
        }
      }
      std::printf("  %-38s %6.1f %8.1f %8.1f %8.1f %8.1f %8.1f %8.1f\n", name, double(pieces) / double(samples), percentile(us, 0.5),
                  percentile(us, 0.99), *std::max_element(us.begin(), us.end()), percentile(cpu_us, 0.5), percentile(cpu_us, 0.99),
                  *std::max_element(cpu_us.begin(), cpu_us.end()));
    };
    std::printf("\npen sample path (raster its pieces + composite their rect), us; wall clock | thread CPU time:\n  %-38s %6s %8s %8s %8s %8s %8s %8s\n",
                "workload", "pieces", "median", "p99", "max", "cpu med", "cpu p99", "cpu max");
    run(pen, "recorded pen, 2..8 px");
    // A fast stroke: 60 px between samples (20 pieces of 3 px), 8 px wide.
    std::vector<Stroke> fast(1);
    for (int k = 0; k < 200; ++k) {
      SampleWork w;
      for (int i = 0; i < 20; ++i) {
        const double x0 = 100 + k * 8.5 + i * 0.4, y0 = 540 + 300 * std::sin((k * 20 + i) * 0.01);
        const double x1 = 100 + k * 8.5 + (i + 1) * 0.4, y1 = 540 + 300 * std::sin((k * 20 + i + 1) * 0.01);
        w.push_back({InkVertex{to_fx(x0), to_fx(y0), to_fx(depth_at(depth, x0, y0) - 0.01), to_fx(8), 0xff2b2f3au},
                     InkVertex{to_fx(x1), to_fx(y1), to_fx(depth_at(depth, x1, y1) - 0.01), to_fx(8), 0xff2b2f3au}});
      }
      fast[0].samples.push_back(std::move(w));
    }
    run(fast, "fast stroke, 20 pieces/sample, 8 px");
    // The canvas's worst case: 2^7 pieces of 3 px in one sample, 8 px wide.
    std::vector<Stroke> worst(1);
    for (int k = 0; k < 40; ++k) {
      SampleWork w;
      double x = 200 + k * 30, y = 150;
      for (int i = 0; i < 128; ++i) {
        const double nx = x + 0.6 * std::sin(i * 0.2), ny = y + 2.9;
        w.push_back({InkVertex{to_fx(x), to_fx(y), to_fx(depth_at(depth, x, y) - 0.01), to_fx(8), 0xff2b2f3au},
                     InkVertex{to_fx(nx), to_fx(ny), to_fx(depth_at(depth, nx, ny) - 0.01), to_fx(8), 0xff2b2f3au}});
        x = nx, y = ny;
      }
      worst[0].samples.push_back(std::move(w));
    }
    run(worst, "worst case, 128 pieces/sample, 8 px");
  }
  std::printf("\n(%zu recorded pen samples)\n", pen_samples);
  return 0;
}
