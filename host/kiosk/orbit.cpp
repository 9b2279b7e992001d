#include "host/kiosk/orbit.hpp"

#include <algorithm>

#include "host/background_job.hpp"

namespace furrow::host {

ViewAngles OrbitDrag::turned(ViewAngles start, int width, int dx, int dy) {
  const int w = width < 1 ? 1 : width;
  // 180 degrees across the screen: a drag of the whole width shows the object's back. The
  // surface under the pen follows it: a drag to the right moves the eye to the left (yaw
  // down), a drag downwards raises the eye. Drags are clamped to two screens, so the ratio
  // cannot leave fx's range.
  auto degrees = [w](int d) {
    const int64_t c = d > 2 * w ? 2 * w : (d < -2 * w ? -2 * w : d);
    return fx::ratio(180 * c, w);
  };
  fx yaw = start.yaw - degrees(dx);
  fx pitch = start.pitch + degrees(dy);
  const fx full = fx::from_int(360), half = fx::from_int(180);
  while (yaw >= half) yaw -= full;
  while (yaw < -half) yaw += full;
  const fx limit = fx::from_int(orbit_max_pitch);
  if (pitch > limit) pitch = limit;
  if (pitch < -limit) pitch = -limit;
  return {yaw, pitch};
}

void OrbitDrag::begin(ViewAngles start, int width, int x, int y) {
  start_ = view_ = start;
  width_ = width;
  x0_ = x;
  y0_ = y;
  active_ = true;
}

ViewAngles OrbitDrag::drag(int x, int y) {
  if (active_) view_ = turned(start_, width_, x - x0_, y - y0_);
  return view_;
}

ViewAngles OrbitDrag::end(int x, int y) {
  drag(x, y);
  active_ = false;
  return view_;
}

}  // namespace furrow::host

namespace furrow::host {

OrbitFraming OrbitFraming::of(const Camera& camera, const Box& bounds) {
  OrbitFraming f;
  f.projection = camera.projection();
  f.distance = fmax(dot(bounds.center() - camera.eye(), camera.forward()), fx::ratio(1, 256));
  f.target = camera.eye() + camera.forward() * f.distance;
  // focal = distance * height / view_height (perspective), height / view_height (orthographic).
  const fx height = fx::from_int(camera.height());
  f.view_height = f.projection == Projection::perspective ? f.distance * (height / camera.focal())
                                                          : height / camera.focal();
  return f;
}

Camera OrbitFraming::camera(ViewAngles view, int width, int height) const {
  return Camera::orbit(target, distance, view.yaw, view.pitch, view_height, width, height, projection);
}

namespace {

// Lays each stroke on `canvas` with its widths scaled by 1/scale (the coarse frame's pixels
// are larger).
void lay_strokes(Canvas& canvas, const StrokeList& strokes, int scale) {
  Stroke scaled;
  for (const Stroke* stroke : strokes) {
    const Stroke& s = *stroke;
    if (scale == 1) {
      lay_stroke(canvas, s);
      continue;
    }
    scaled.brush = s.brush;
    scaled.seed = s.seed;
    scaled.points.assign(s.points.begin(), s.points.end());
    scaled.brush.style.min_width = s.brush.style.min_width / scale;
    scaled.brush.style.max_width = s.brush.style.max_width / scale;
    lay_stroke(canvas, scaled);
  }
  canvas.flush();  // once for all the strokes
}

void render_all(Canvas& canvas, int threads) {
  BackgroundJob job(canvas, threads);
  job.wait();
}

}  // namespace

OrbitView::OrbitView(Canvas& canvas) : canvas_(canvas), framing_(OrbitFraming::of(canvas.camera(), canvas.field().bounds())) {}

void OrbitView::reframe() {
  coarse_.reset();
  framing_ = OrbitFraming::of(canvas_.camera(), canvas_.field().bounds());
}

// Rows enlarged per band of preview_bands: a band of 32 rows at 1080p is 240 KiB.
constexpr int preview_band_rows = 32;

void OrbitView::preview_bands(ViewAngles view, const StrokeList& strokes, int threads, const BandSink& sink) {
  const int w = canvas_.width(), h = canvas_.height();
  const int cw = (w + preview_factor - 1) / preview_factor, ch = (h + preview_factor - 1) / preview_factor;
  const Camera cam = framing_.camera(view, cw, ch);
  if (!coarse_) {
    CanvasLimits limits;
    limits.max_skeleton_points = 1 << 14;
    coarse_ = std::make_unique<Canvas>(canvas_.field(), cam, limits);
  } else {
    coarse_->set_camera(cam);
  }
  render_all(*coarse_, threads);
  lay_strokes(*coarse_, strokes, preview_factor);
  const uint32_t* src = coarse_->framebuffer();
  band_.resize(size_t(w) * preview_band_rows);
  for (int y0 = 0; y0 < h; y0 += preview_band_rows) {
    const int y1 = std::min(h, y0 + preview_band_rows);
    for (int y = y0; y < y1; ++y) {
      const uint32_t* row = src + size_t(y / preview_factor) * cw;
      uint32_t* out = band_.data() + size_t(y - y0) * w;
      for (int x = 0; x < w; ++x) out[x] = row[x / preview_factor];
    }
    sink(band_.data(), y0, y1);
  }
}

const uint32_t* OrbitView::preview(ViewAngles view, const StrokeList& strokes, int threads) {
  const int w = canvas_.width();
  enlarged_.resize(size_t(w) * size_t(canvas_.height()));
  preview_bands(view, strokes, threads, [&](const uint32_t* rows, int begin, int end) {
    std::copy(rows, rows + size_t(end - begin) * size_t(w), enlarged_.begin() + ptrdiff_t(begin) * w);
  });
  return enlarged_.data();
}

void OrbitView::settle(ViewAngles view, const StrokeList& strokes, int threads) {
  coarse_.reset();
  std::vector<uint32_t>().swap(enlarged_);
  std::vector<uint32_t>().swap(band_);
  canvas_.set_camera(framing_.camera(view, canvas_.width(), canvas_.height()));
  render_all(canvas_, threads);
  lay_strokes(canvas_, strokes, 1);
}

KioskTurn::KioskTurn(Canvas& canvas, ViewAngles start, Strokes strokes, Display& display, int threads)
    : canvas_(canvas),
      strokes_(std::move(strokes)),
      display_(display),
      threads_(threads),
      orbit_(canvas),
      view_(start),
      shown_(start),
      previewed_(start) {}

void KioskTurn::turn_begin(int x, int y) { drag_.begin(view_, canvas_.width(), x, y); }

void KioskTurn::turn_drag(int x, int y) {
  if (drag_.active()) drag_.drag(x, y);
}

void KioskTurn::frame(int64_t now_us) {
  if (!drag_.active()) return;
  const ViewAngles v = drag_.view();
  const bool moved = coarse_shown_ ? !(v == previewed_) : !(v == shown_);
  if (moved) {
    orbit_.preview_bands(v, strokes_(), threads_,
                         [this](const uint32_t* rows, int begin, int end) { display_.upload_shown_only(rows, begin, end); });
    previewed_ = v;
    coarse_shown_ = true;
    ++coarse_frames_;
    moved_us_ = now_us;
  } else if (coarse_shown_ && now_us - moved_us_ >= rest_us) {
    refine();
  }
}

ViewAngles KioskTurn::turn_end(int x, int y) {
  if (!drag_.active()) return view_;
  view_ = drag_.end(x, y);
  if (coarse_shown_ || !(view_ == shown_)) show_full();
  return view_;
}

void KioskTurn::refine() {
  if (coarse_shown_) show_full();
}

void KioskTurn::reset(ViewAngles view) {
  drag_ = OrbitDrag{};
  view_ = view;
  show_full();
}

void KioskTurn::restart(ViewAngles view) {
  drag_ = OrbitDrag{};
  view_ = view;
  coarse_shown_ = false;
  shown_ = previewed_ = view;
  orbit_.reframe();
}

void KioskTurn::show_full() {
  const ViewAngles v = drag_.active() ? drag_.view() : view_;
  orbit_.settle(v, strokes_(), threads_);
  display_.upload(canvas_.framebuffer(), canvas_.dirty());
  shown_ = previewed_ = v;
  coarse_shown_ = false;
  ++full_views_;
}

}  // namespace furrow::host
