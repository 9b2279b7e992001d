// Turning the object: a drag on the background (or with the turn tool) orbits the camera about
// the object. Yaw follows the horizontal drag freely; pitch follows the vertical drag and is
// held within +-orbit_max_pitch so the object cannot be turned out of sight. The drag is in
// screen pixels; a full screen width turns the object half round.
//
// While the drag goes on the view is shown coarse (a background rendered at a fraction of the
// resolution and enlarged, the ink laid again from the skeletons), and refined to full quality
// once the pen stops or lifts.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "device/canvas/canvas.hpp"
#include "device/stroke/stroke.hpp"
#include "host/display/display.hpp"
#include "host/values.hpp"

namespace furrow::host {

// Pitch stays within this many degrees of level (the object's top and bottom can be seen, the
// object cannot be lost over the pole).
inline constexpr int orbit_max_pitch = 60;

// The view a drag gives: pure arithmetic on angles, no rendering (the kiosk loop renders).
class OrbitDrag {
 public:
  // `start`: the view when the pen went down; `width`: the screen width in pixels (sets the
  // degrees per pixel: 180 across the screen).
  void begin(ViewAngles start, int width, int x, int y);
  // The pen moved to (x, y); returns the view for it.
  ViewAngles drag(int x, int y);
  // The pen lifted at (x, y); returns the final view. Inactive afterwards.
  ViewAngles end(int x, int y);
  bool active() const { return active_; }
  ViewAngles view() const { return view_; }

  // The view `start` turned by a drag of (dx, dy) pixels on a screen `width` pixels wide,
  // yaw wrapped to [-180, 180), pitch clamped to +-orbit_max_pitch.
  static ViewAngles turned(ViewAngles start, int width, int dx, int dy);

 private:
  ViewAngles start_{}, view_{};
  int width_ = 1, x0_ = 0, y0_ = 0;
  bool active_ = false;
};

// What the tool strip's turn tool calls: the kiosk's turning, in screen pixels. Implemented by
// the kiosk loop's orbit job.
// The strokes in force (an undone one is not), laid again on each view.
using StrokeList = std::vector<const Stroke*>;

class Turner {
 public:
  virtual ~Turner() = default;
  virtual void turn_begin(int x, int y) = 0;
  virtual void turn_drag(int x, int y) = 0;
  // Returns the view the turn was released at.
  virtual ViewAngles turn_end(int x, int y) = 0;
  virtual bool turning() const = 0;
};

// The framing a turn keeps: the object stays where it is on screen and as large, only the eye
// goes round it.
struct OrbitFraming {
  vec3 target{};
  fx distance{}, view_height{};
  Projection projection = Projection::perspective;

  // The framing of `camera` about the centre of `bounds` (at its depth along the view).
  static OrbitFraming of(const Camera& camera, const Box& bounds);
  Camera camera(ViewAngles view, int width, int height) const;
};

// Shows the object turned: coarse frames while the pen drags (the background rendered at
// 1/preview_factor of the resolution on each side, the strokes laid on it from their skeletons
// at widths scaled alike, enlarged to the screen), then the full-quality view on the canvas.
class OrbitView {
 public:
  static constexpr int preview_factor = 4;
  // `canvas` must outlive the view; its camera gives the framing kept while turning.
  explicit OrbitView(Canvas& canvas);

  // A coarse frame of `view`, canvas-sized (width * height, 0xFFRRGGBB). Its storage lives
  // until settle.
  const uint32_t* preview(ViewAngles view, const StrokeList& strokes, int threads);
  // The same frame handed over a band of rows at a time (`rows` is row `begin`'s first pixel,
  // valid during the call), so no canvas-sized copy is held: the kiosk's way, 8 MB less at 1080p.
  using BandSink = std::function<void(const uint32_t* rows, int begin, int end)>;
  void preview_bands(ViewAngles view, const StrokeList& strokes, int threads, const BandSink& sink);
  // The framing taken again from the canvas (another object shown on it).
  void reframe();
  // The canvas turned to `view` at full quality: background rendered again, strokes laid again
  // from their skeletons (hidden parts hidden), the whole frame dirty.
  void settle(ViewAngles view, const StrokeList& strokes, int threads);

 private:
  Canvas& canvas_;
  OrbitFraming framing_;
  std::unique_ptr<Canvas> coarse_;
  std::vector<uint32_t> enlarged_;  // preview's whole frame
  std::vector<uint32_t> band_;      // preview_bands' rows
};

// The kiosk's turning: a Turner over the canvas, the finished strokes and the display. Drags
// only move the view; frame() (once a turn of the loop) shows it: a coarse frame while the pen
// moves, the full view once it has rested rest_us with the tip still down, or at once on
// release. A touch that does not move the view renders nothing.
class KioskTurn final : public Turner {
 public:
  static constexpr int64_t rest_us = 100'000;
  // `strokes` gives the visitor's finished strokes (laid again on every view; asked each time,
  // as the pen's connection may be made anew); `start`: the angles the canvas's camera was made
  // with.
  using Strokes = std::function<StrokeList()>;
  KioskTurn(Canvas& canvas, ViewAngles start, Strokes strokes, Display& display, int threads);
  void turn_begin(int x, int y) override;
  void turn_drag(int x, int y) override;
  ViewAngles turn_end(int x, int y) override;
  bool turning() const override { return drag_.active(); }
  // The loop's turn at `now_us`: the coarse frame of a moved view, or the full one after a rest.
  void frame(int64_t now_us);
  // The pen rests mid-drag: the full view now (the next drag goes coarse again).
  void refine();
  ViewAngles view() const { return view_; }
  // Back to `view` at full quality (the idle reset's clean view).
  void reset(ViewAngles view);
  // Full-quality views rendered (on release, after a rest, on reset) and coarse frames shown:
  // what turning cost.
  int full_views() const { return full_views_; }
  int coarse_frames() const { return coarse_frames_; }
  // The canvas shows another object, in `view` (its background rendered by the caller): turns
  // go round it from now on.
  void restart(ViewAngles view);

 private:
  void show_full();
  Canvas& canvas_;
  Strokes strokes_;
  Display& display_;
  int threads_;
  OrbitView orbit_;
  OrbitDrag drag_;
  ViewAngles view_{};
  ViewAngles shown_{};    // the view the canvas holds at full quality
  ViewAngles previewed_{};  // the view of the coarse frame on screen
  bool coarse_shown_ = false;
  int64_t moved_us_ = 0;  // when frame() last showed a moved view
  int full_views_ = 0, coarse_frames_ = 0;
};

}  // namespace furrow::host
