// A turtle that walks on the surface of a volume (the paper's 3D turtle graphics).
//
// The turtle keeps a position on the surface, a unit heading in the tangent plane and the unit
// normal there. forward() uses the paper's floating step: each sub-step moves along the line
// where the tangent plane meets the plane through the current point, the heading and the
// normal, and the locator puts the new point back onto the surface along the gradient; the
// heading is then carried into the new tangent plane, so on a sphere a straight walk follows a
// great circle. A sub-step whose normal turns by more than the lift bound is walked but not
// drawn: strokes do not wrap round a silhouette.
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

class Turtle {
 public:
  explicit Turtle(const Field& field, const TurtleParams& params = {});

  // Settles `near` onto the surface and faces `heading_hint` projected into the tangent plane.
  bool place(const vec3& near, const vec3& heading_hint);
  // Turns by `radians` about the normal (positive: counter-clockwise seen from outside).
  void turn(fx radians);
  // Faces `direction` projected into the tangent plane (unchanged if it is along the normal).
  void turn_to(const vec3& direction);
  // Walks `distance` along the surface; false if the surface was lost (the turtle stops there).
  bool forward(fx distance, TurtleSink* sink);
  // Walks towards `target` (a point on or near the surface), re-aiming every sub-step, and
  // stops within one sub-step of it; false if the surface was lost.
  bool line_to(const vec3& target, TurtleSink* sink);

  void pen(bool down) { state_.pen_down = down; }
  const TurtleState& state() const { return state_; }
  void set_state(const TurtleState& s) { state_ = s; }
  const TurtleParams& params() const { return params_; }
  int steps() const { return steps_; }

 private:
  bool substep(fx length, TurtleSink* sink);
  const Field& field_;
  TurtleParams params_;
  TurtleState state_{};
  int steps_ = 0;
};

}  // namespace furrow
