#include "firmware/scene.hpp"

#include "device/hatch/hatch.hpp"
#include "device/lsystem/lsystem.hpp"
#include "device/stroke/stroke.hpp"

namespace furrow::firmware {
namespace {

// Pen samples in thousandths of the image's width and height, and pressure in thousandths.
struct Sample {
  int16_t x, y, pressure;
};

constexpr Sample wave[] = {{300, 560, 250}, {330, 540, 350}, {360, 530, 450}, {390, 535, 550}, {420, 550, 650},
                           {450, 560, 700}, {480, 555, 750}, {510, 540, 800}, {540, 525, 850}, {570, 520, 900},
                           {600, 525, 900}, {630, 535, 850}, {660, 530, 800}, {690, 515, 700}, {720, 500, 600}};
constexpr Sample fall[] = {{450, 260, 900}, {458, 300, 880}, {470, 340, 860}, {480, 380, 840}, {488, 420, 820},
                           {495, 460, 800}, {500, 500, 780}, {506, 540, 760}, {512, 580, 740}, {516, 620, 720},
                           {519, 660, 700}, {521, 700, 680}, {522, 740, 660}, {523, 780, 640}};
constexpr Sample rub[] = {{400, 625, 1000}, {440, 620, 1000}, {480, 615, 1000}, {520, 612, 1000}, {560, 610, 1000},
                          {600, 606, 1000}, {620, 604, 1000}};

// The pen's samples come every 5 ms (a 200 Hz tablet).
constexpr int64_t sample_interval_us = 5000;

struct PenStroke {
  const Sample* samples;
  int count;
  PenStyle style;
};

constexpr PenStyle ink{0xff2b2f3a, fx::ratio(6, 10), fx::from_int(5), false};
constexpr PenStyle rust{0xff9a3b1c, fx::ratio(8, 10), fx::from_int(4), false};
constexpr PenStyle eraser{0xff000000, fx::from_int(3), fx::from_int(6), true};
constexpr PenStroke strokes[] = {{wave, int(sizeof wave / sizeof wave[0]), ink},
                              {fall, int(sizeof fall / sizeof fall[0]), rust},
                              {rub, int(sizeof rub / sizeof rub[0]), eraser}};

// Sub-steps of about a pixel and a half where the shell is, as the program's strokes and
// motifs take them.
fx view_substep(const Canvas& canvas) {
  const Box b = canvas.field().bounds();
  const Camera& cam = canvas.camera();
  return fmax(cam.pixel_size_at(dot(b.center() - cam.eye(), cam.forward())) * 3 / 2, fx::ratio(1, 2048));
}

// The strokes are walked by the turtle as the program walks a pen's; no skeleton is kept.
StrokeParams stroke_params(const Canvas& canvas) {
  StrokeParams p;
  p.turtle.max_substep = view_substep(canvas);
  p.max_points = 0;
  return p;
}

// The motifs: few and small, so the whole scene stays a matter of seconds on the board.
HatchParams motif_params(const Canvas& canvas) {
  HatchParams p;
  p.count = 10;
  p.order = 2;
  p.seed = 5;
  p.tone = ToneMode::width;
  const Box b = canvas.field().bounds();
  const fx side = fmax(fmax(b.hi.x - b.lo.x, b.hi.y - b.lo.y), b.hi.z - b.lo.z);
  p.motif_size = fx::ratio(10, 100) * side;
  p.style.min_width = fx::ratio(6, 10);
  p.style.max_width = fx::ratio(20, 10);
  p.turtle.max_substep = view_substep(canvas);
  return p;
}

}  // namespace

const Field& scene_field() { return *builtin_model("seashell"); }

Camera scene_camera(int width, int height) {
  return Camera::framing(scene_field(), fx::from_int(30), fx::from_int(20), width, height, Projection::perspective);
}

CanvasLimits scene_limits(int band_rows) {
  CanvasLimits limits;
  limits.max_skeleton_points = 0;
  limits.band_rows = band_rows;
  limits.max_ink_steps = 1024;
  return limits;
}

void draw_scene(Canvas& canvas) {
  StrokeWalker walker(canvas, stroke_params(canvas));
  uint32_t seed = 0;
  for (const PenStroke& s : strokes) {
    Brush brush;
    brush.style = s.style;
    walker.begin(brush, seed++);
    for (int i = 0; i < s.count; ++i)
      walker.to(fx::ratio(int64_t(s.samples[i].x) * canvas.width(), 1000),
                fx::ratio(int64_t(s.samples[i].y) * canvas.height(), 1000), fx::ratio(s.samples[i].pressure, 1000),
                int64_t(i) * sample_interval_us);
    walker.end();
  }
  LSystem hilbert;
  if (builtin_lsystem("hilbert", hilbert)) return;
  HatchPainter painter(canvas, hilbert, motif_params(canvas));
  while (!painter.finished()) painter.run(HatchPainter::frame_budget);
}

uint64_t finish_frame(Canvas& canvas, RenderStats* stats) {
  FrameHash hash;
  if (!canvas.banded()) {
    hash.add(canvas.framebuffer(), size_t(canvas.width()) * size_t(canvas.height()));
    return hash.value();
  }
  for (int band = 0; band < canvas.band_count(); ++band) {
    const Rect rows = canvas.render_band(band, stats);
    for (int y = rows.y0; y < rows.y1; ++y) hash.add(canvas.frame_row(y), size_t(canvas.width()));
  }
  return hash.value();
}

}  // namespace furrow::firmware
