// Brush strokes: what a visitor draws, walked over the surface by the turtle (the paper's hand
// drawing), and the brush options it shares with hatching.
//
// A stroke's screen points are cast onto the object; the hits are resampled by arc length (a
// point every `spacing` along them, whatever the pen's speed), and the turtle walks to each in
// turn: the first point places it (turnTo), each further one is a lineTo (turn to it, then
// forward by its distance, the floating step settled by the locator each sub-step). The
// turtle's sub-steps are the stroke's skeleton: 3D point, normal, pen pressure and time. The
// pen lifts where the normal turns too far in a sub-step (the turtle's rule), where the surface
// faces away from the eye, between dashes, and where the pen leaves the object or jumps across
// a depth step; the stroke goes on where it comes back.
//
// The skeleton is the stroke's truth: draw_stroke() lays a Stroke again from it, with the same
// pixels as when it was drawn live on the same view, and on another view the tone and the
// facing test are taken anew (hidden parts stay hidden). All storage is allocated by the
// walker's constructor; drawing never allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "device/canvas/canvas.hpp"
#include "device/fixed/fixed.hpp"
#include "device/turtle/turtle.hpp"

namespace furrow {

// Tone: darkness from the angle between the normal and the view (N.V), or from the
// background's light. width and color act on the ink; density and threshold choose where
// hatching motifs start (a stroke draws with them as with none).
enum class ToneMode : uint8_t { none, width, color, density, threshold };
enum class ToneSource : uint8_t { view, light };

// The turtle's drawing options that hatching and hand-drawn strokes share.
struct Brush {
  PenStyle style{};
  fx step_noise{};     // relative, each step scaled by 1 +- up to this
  fx heading_noise{};  // radians, each step turned by up to +- this
  fx dash{}, gap{};    // world lengths; dash 0 draws solid (gap 0: as long as the dash)
  ToneMode tone = ToneMode::none;
  ToneSource tone_source = ToneSource::view;
};

// A brush being laid: its noise, where its dashes are, its tone. Hatching and strokes lay their
// turtle's points through it, so the two draw alike.
class BrushPen {
 public:
  BrushPen(const Brush& brush, uint32_t seed);
  const Brush& brush() const { return brush_; }
  // Uniform in [-amplitude, amplitude), from the seed's sequence; 0 draws nothing from it.
  fx noise(fx amplitude);
  // 0 where the surface faces the eye (or is lit) to 1 where it turns away (or is dark).
  fx darkness(const Canvas& canvas, const vec3& point, const vec3& normal) const;
  // The tone's weight for a darkness: 1/4 in the light to 1 in the dark.
  static fx tone_weight(fx dark);
  // The brush colour lightened by the tone weight (colour tone).
  Rgba toned_color(fx dark) const;
  // The pen goes to `point` without drawing; the dashes restart from there when `restart_dash`.
  void jump(Canvas& canvas, const vec3& point, const vec3& normal, fx pressure, bool restart_dash);
  // The turtle reached `point`; the piece from the last point is inked when the turtle drew it,
  // a dash is on and the surface faces the eye. `color` 0: the style's.
  void lay(Canvas& canvas, const vec3& point, const vec3& normal, bool drawn, fx pressure, Rgba color = 0);

 private:
  Brush brush_;
  uint64_t rng_;
  fx dash_walked_{};  // distance into the current dash or gap
  bool dash_on_ = true;
  vec3 last_point_{};
};

// One point of a stroke's skeleton: where the turtle went, the pen's pressure and the time of
// the pen sample it was walked for. pen_down: the piece from the previous point is drawn.
// starts: a part of the stroke begins here (its start, or where the pen came back onto the
// object): the pen goes there and lays a dot, so a tap leaves a mark and a line a round start.
struct StrokePoint : SkeletonPoint {
  int64_t t_us = 0;
  bool starts = false;
};

// A finished stroke: its brush and skeleton.
struct Stroke {
  Brush brush;
  uint32_t seed = 0;  // of the brush's noise
  std::vector<StrokePoint> points;
};
// The memory a kept stroke takes: itself and its points.
inline size_t stroke_bytes(const Stroke& s) { return sizeof(Stroke) + s.points.size() * sizeof(StrokePoint); }

// The turtle of strokes lifts the pen where the normal turns by as much as the canvas's joins
// did (CanvasLimits::lift_cos): a crease the hand draws across is drawn.
inline TurtleParams stroke_turtle_params() {
  TurtleParams t;
  t.lift_cos = CanvasLimits{}.lift_cos;
  return t;
}

struct StrokeParams {
  TurtleParams turtle = stroke_turtle_params();  // sub-steps of turtle.max_substep: fit it to the view (about 1.5 pixels)
  fx spacing{};           // arc length between the points walked to; 0: turtle.max_substep
  // Consecutive hits farther apart in space than this many times their distance on the screen
  // (in pixel sizes at their depth, the screen distance taken as at least a pixel) lie across a
  // depth step: the pen lifts between them. A surface seen edge-on stretches a pixel to tens of
  // pixel sizes (37 the most on the demo's seashell); a step from a rim to what lies behind it,
  // to hundreds (84 the least).
  int jump_ratio = 64;
  int max_points = 1 << 16;  // skeleton points kept per stroke; the rest is drawn, not kept
};

class StrokeWalker final : private TurtleSink {
 public:
  StrokeWalker(Canvas& canvas, const StrokeParams& params = {});
  // `spacing`: the arc length between the points walked to for this stroke (0: the params').
  void begin(const Brush& brush, uint32_t seed = 0, fx spacing = {});
  // A pen point in pixels, pressure in [0, 1]: walked to at once (up to the last whole
  // `spacing`), composited and marked dirty.
  void to(fx px, fx py, fx pressure, int64_t t_us);
  // Walks to the last point and ends the stroke.
  void end();
  bool active() const { return active_; }
  // The stroke being drawn, or the last one once it ended.
  const Brush& brush() const { return pen_.brush(); }
  uint32_t seed() const { return seed_; }
  const std::vector<StrokePoint>& points() const { return points_; }
  // The stroke is within a pen sample's walk of max_points (the caller may go on with a new one,
  // so nothing goes unkept).
  bool full() const { return points_.capacity() > walk_margin_points && points_.size() + walk_margin_points >= points_.capacity(); }
  const Turtle& turtle() const { return turtle_; }
  static constexpr size_t walk_margin_points = 1024;

 private:
  struct Hit {
    vec3 point{};
    fx pressure{};
    int64_t t_us = 0;
    fx px{}, py{};
  };
  void moved(const vec3& point, const vec3& normal, bool drawn) override;
  void start_at(const Hit& h, const vec3& normal);
  void walk_to(const vec3& target);
  void resample_to(const Hit& h);
  bool jumps(const Hit& a, const Hit& b) const;
  void keep(const vec3& point, const vec3& normal, bool drawn, bool starts = false);

  Canvas& canvas_;
  StrokeParams params_;
  Turtle turtle_;
  BrushPen pen_;
  uint32_t seed_ = 0;
  std::vector<StrokePoint> points_;
  bool active_ = false;
  bool on_surface_ = false;  // the last pen point hit the object
  Hit last_{};               // the last hit
  fx spacing_{};             // of the current stroke
  fx since_target_{};        // arc length walked along the hits since the last point walked to
  fx pressure_{};            // of the point being walked to
  int64_t t_us_ = 0;
};

// Lays a stroke again from its skeleton on `canvas` (its own view or another); returns the
// pixels it changed (composited and marked dirty).
Rect draw_stroke(Canvas& canvas, const Stroke& stroke);
// The same without compositing: the caller's canvas.flush() composites what the strokes laid,
// once for many strokes.
void lay_stroke(Canvas& canvas, const Stroke& stroke);

}  // namespace furrow
