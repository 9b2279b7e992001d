// Hatching with motifs: the paper's painting procedure.
//
// For each motif the painter picks a start point on the visible surface from a Sobol'
// sequence, sets up the master coordinate system there (origin on the surface, z along the
// gradient, x along a reference direction: the projected view-up, or the principal curvature
// direction), scales the motif to the asked size and rotates it, then lets the surface turtle
// walk the motif's commands. Tone (from the angle between normal and view, or the light)
// controls width, colour, density or a threshold, so hatching gathers in the dark and near
// silhouettes. Work runs in bounded increments so the kiosk stays responsive and a visitor can
// stop it: the budget counts turtle sub-steps, a long walk is cut between sub-steps, and the
// other work (start points, turns, compositing) is charged in sub-step equivalents, so one
// increment's time follows its budget. Each motif is composited (and marked dirty) when it
// ends, so what is composited is the motifs' own boxes, not the box round all of them.
#pragma once

#include <cstdint>

#include "device/canvas/canvas.hpp"
#include "device/fixed/fixed.hpp"
#include "device/lsystem/lsystem.hpp"
#include "device/sobol/sobol.hpp"
#include "device/stroke/stroke.hpp"
#include "device/turtle/turtle.hpp"

namespace furrow {

enum class HatchReference : uint8_t { view_up, curvature };

// A motif drawn by hand: turn then walk, per piece (lengths in motif units).
struct PolylineStep {
  fx turn;     // radians, counter-clockwise seen from outside
  fx forward;  // motif units
};

// The brush (pen, noise on step and heading, dashes, tone) and where and how many motifs go.
// The tone's width mode sets each motif's width from the darkness at its start point.
struct HatchParams : Brush {
  HatchParams() { tone = ToneMode::width; }
  int count = 200;                    // motifs to paint
  int order = 3;                      // L-system order
  fx motif_size = fx::ratio(1, 4);    // world extent of one motif's larger side
  fx rotation{};                      // radians added to every motif's orientation
  fx rotation_jitter{};               // each motif turned by up to +- this (radians)
  uint32_t seed = 0;
  HatchReference reference = HatchReference::view_up;
  fx threshold = fx::ratio(1, 2);     // threshold mode: hatch where darkness is above this
  TurtleParams turtle{};
  int attempts_per_motif = 8;         // start points tried before a motif is skipped
  // A stamp: the motifs start with their master frame at this surface point (the paper's
  // interactive placement) rather than at scattered start points.
  bool placed = false;
  vec3 place_point{}, place_normal{};
};

struct HatchProgress {
  int motifs_done = 0;
  int motifs_skipped = 0;  // no visible start point (or the tone rejected every candidate)
  uint64_t turtle_steps = 0;
  bool finished = false;
};

class HatchPainter final : private TurtleSink {
 public:
  static constexpr int max_stack = 64;
  // Budget of one kiosk frame. On the 2-core kiosk machine an increment of it takes about
  // 2.2 ms (p99 about 2.6 ms) on the Figure 4 workload, which it paints in 108 increments:
  // 1.8 s at 60 frames a second (docs/performance/turtle.md).
  static constexpr int frame_budget = 3500;

  // The L-system is walked at params.order; `lsys` must outlive the painter.
  HatchPainter(Canvas& canvas, const LSystem& lsys, const HatchParams& params);
  // The painter keeps a reference to its L-system: a temporary would be gone by the first run().
  HatchPainter(Canvas& canvas, const LSystem&& lsys, const HatchParams& params) = delete;
  // A hand-drawn motif instead; `steps` must outlive the painter.
  HatchPainter(Canvas& canvas, const PolylineStep* steps, int count, const HatchParams& params);

  // Runs until `step_budget` turtle sub-steps (or their equivalent in other work) are done or
  // everything is painted; returns a rectangle holding every pixel it changed (already
  // composited and in canvas.dirty()).
  Rect run(int step_budget);
  void cancel() { progress_.finished = true; }
  const HatchProgress& progress() const { return progress_; }
  const TurtleCounters& turtle_counters() const { return turtle_.counters(); }
  bool finished() const { return progress_.finished; }
  // Motif extent in motif units (the larger side of its planar bounding box).
  fx motif_extent() const { return extent_; }

 private:
  void moved(const vec3& point, const vec3& normal, bool drawn) override;
  void measure_extent();
  void find_target();
  int64_t start_motif();  // its cost in eighths of a sub-step; in_motif_ tells whether one was found
  void begin_motif_at(const vec3& point, const vec3& normal, fx dark);
  bool step_command();   // false when the motif is done
  void start_repeat();
  void end_motif();
  vec3 reference_direction(const vec3& point, const vec3& normal) const;

  Canvas& canvas_;
  const LSystem* lsys_ = nullptr;
  const PolylineStep* poly_ = nullptr;
  int poly_count_ = 0;
  HatchParams params_;
  Turtle turtle_;
  BrushPen pen_;  // noise, dashes, tone
  Sobol sobol_;
  LSystemWalker walker_;
  HatchProgress progress_{};
  Rect target_{};  // screen box of the object: start points are drawn inside it
  fx extent_ = fx::from_int(1);
  fx step_{};        // world length of one motif unit
  fx turn_angle_{};  // the L-system's angle in radians
  fx turn_sin_{}, turn_cos_ = fx::from_int(1);
  int repeats_ = 0;  // a motif without rules is walked this many more times
  fx net_turn_{};    // heading change over one pass of the motif
  fx pass_end_x_{}, pass_end_y_{};  // where one pass ends, in motif units from where it starts
  fx pending_turn_{};  // applied before the next command
  bool in_motif_ = false;
  fx walk_left_{};      // distance still to walk of the current draw or move command
  Rect changed_{};      // composited during the current run()
  int64_t work_{};      // spent in the current run(), eighths of a sub-step
  int poly_pos_ = 0;
  int repeats_left_ = 0;  // further passes of a motif without rules
  TurtleState stack_[max_stack];
  int stack_top_ = 0;
  fx pressure_{};     // width from tone for the current motif
};

}  // namespace furrow
