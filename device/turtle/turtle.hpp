// A turtle that walks on the surface of a volume (the paper's 3D turtle graphics).
//
// The turtle keeps a position on the surface, a unit heading in the tangent plane and the unit
// normal there. forward() uses the paper's floating step: each sub-step moves along the line
// where the tangent plane meets the plane through the current point, the heading and the
// normal, and the point is put back onto the surface along the gradient; the heading is then
// carried into the new tangent plane, so on a sphere a straight walk follows a great circle. A
// sub-step whose normal turns by more than the lift bound is walked but not drawn: strokes do
// not wrap round a silhouette.
//
// Sub-steps are max_substep long where the surface bends and grow up to flat_stretch times that
// where the normal turns by less than flat_turn per sub-step (the chord of a longer sub-step
// then still lies within a small fraction of a sub-step of the surface curve); a sub-step whose
// normal turns much more than predicted is walked again shorter. The settle starts from the
// tangent move bent by the normal curvature seen on the previous sub-step and corrects along
// the previous gradient with field values only, taking one gradient (for the normal) where the
// value is within the locator's tolerance: most sub-steps cost one or two values and one
// gradient. Anything that does not settle that way goes to the full locator.
#pragma once

#include "device/fixed/fixed.hpp"
#include "device/volume/volume.hpp"

namespace furrow {

struct TurtleState {
  vec3 position{};
  vec3 heading{};  // unit, tangent
  vec3 normal{};   // unit, outward
  bool pen_down = true;
};

struct TurtleParams {
  fx max_substep = fx::ratio(1, 64);  // world units; curvature is followed at this scale
  int flat_stretch = 4;               // sub-steps grow up to this many max_substep where flat
  fx flat_turn = fx::ratio(1, 16);    // |normal change| per sub-step (about radians) called flat
  fx lift_cos = fx::ratio(85, 100);   // cos of the largest normal turn drawn in one sub-step
  LocatorParams locator{};
};

// Receives every point the turtle reaches; `drawn` says whether the piece from the previous
// point to this one is inked.
class TurtleSink {
 public:
  virtual ~TurtleSink() = default;
  virtual void moved(const vec3& point, const vec3& normal, bool drawn) = 0;
};

// What the settles cost, for benchmarks and tests.
struct TurtleCounters {
  uint64_t values = 0;      // field values taken by the cheap settle
  uint64_t gradients = 0;   // field gradients taken by the cheap settle
  uint64_t locator = 0;     // settles handed to the full locator (rescaled retries included)
  uint64_t rescaled = 0;    // sub-steps whose chord was off and that were settled again
  uint64_t shortened = 0;   // sub-steps walked again shorter (the normal turned too fast)
};

class Turtle {
 public:
  explicit Turtle(const Field& field, const TurtleParams& params = {});

  // Settles `near` onto the surface and faces `heading_hint` projected into the tangent plane.
  bool place(const vec3& near, const vec3& heading_hint);
  // Turns by `radians` about the normal (positive: counter-clockwise seen from outside).
  void turn(fx radians);
  // The same with the sine and cosine of the angle given (a motif turns by one angle often).
  void turn(fx sine, fx cosine);
  // Faces `direction` projected into the tangent plane (unchanged if it is along the normal).
  void turn_to(const vec3& direction);
  // Walks `distance` along the surface; false if the surface was lost (the turtle stops there).
  bool forward(fx distance, TurtleSink* sink);
  // Walks at most `max_substeps` sub-steps of the `left` still to go and takes them off it, so
  // a long walk can be spread over several calls (the sub-steps are the same however it is
  // split); false if the surface was lost.
  bool forward_some(fx& left, int max_substeps, TurtleSink* sink);
  // Walks towards `target` (a point on or near the surface), re-aiming every sub-step, and
  // stops within one sub-step of it; false if the surface was lost.
  bool line_to(const vec3& target, TurtleSink* sink);

  void pen(bool down) { state_.pen_down = down; }
  const TurtleState& state() const { return state_; }
  // A state from elsewhere (a start point, a popped branch): the local shape is learnt anew.
  void set_state(const TurtleState& s);
  const TurtleParams& params() const { return params_; }
  int steps() const { return steps_; }
  const TurtleCounters& counters() const { return counters_; }

 private:
  struct Settled {
    vec3 point, normal;
    fx gradient_length;
    fx residual;  // the field value left at the point
  };
  bool settle(const vec3& predicted, Settled& out);
  bool settle_with_locator(const vec3& near, Settled& out);
  // One sub-step of `len` (retried shorter if the normal turns too fast); the length walked.
  bool substep(fx len, TurtleSink* sink, fx* walked = nullptr);
  fx next_substep_length(fx left) const;
  void forget_shape();

  const Field& field_;
  TurtleParams params_;
  TurtleState state_{};
  int steps_ = 0;
  // What the last sub-step saw of the surface: |grad f| and f at the position, the normal curvature
  // along the heading (signed, per world unit: bends the next prediction) and how fast the
  // normal turns per world unit (sizes the next sub-step).
  fx gradient_length_ = fx::from_int(1);
  fx residual_{};  // the field value left at the position (within tolerance)
  fx bend_{};
  fx turn_rate_{};
  bool shape_known_ = false;
  TurtleCounters counters_{};
};

}  // namespace furrow
