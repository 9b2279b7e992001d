#include "device/turtle/turtle.hpp"

namespace furrow {
namespace {

vec3 tangent_part(const vec3& v, const vec3& n) { return v - n * dot(v, n); }

}  // namespace

Turtle::Turtle(const Field& field, const TurtleParams& params) : field_(field), params_(params) {}

bool Turtle::place(const vec3& near, const vec3& heading_hint) {
  const Located at = locate(field_, near, params_.locator);
  if (!at.ok) return false;
  state_.position = at.point;
  state_.normal = at.normal;
  state_.heading = vec3{};
  turn_to(heading_hint);
  if (state_.heading == vec3{}) {
    // Any tangent will do when the hint is along the normal.
    const vec3 axis = fabs(at.normal.x) < fx::ratio(9, 10) ? vec3{fx::from_int(1), {}, {}} : vec3{{}, fx::from_int(1), {}};
    state_.heading = normalize(tangent_part(axis, at.normal));
  }
  return true;
}

void Turtle::turn(fx radians) {
  fx s, c;
  sincos(radians, s, c);
  const vec3& h = state_.heading;
  const vec3 side = cross(state_.normal, h);
  state_.heading = normalize(tangent_part(h * c + side * s, state_.normal));
}

void Turtle::turn_to(const vec3& direction) {
  const vec3 t = tangent_part(direction, state_.normal);
  const vec3 h = normalize(t);
  // Keep the old heading when the direction has (almost) no tangent part.
  if (length(t) > fx::from_raw(4)) state_.heading = h;
}

bool Turtle::substep(fx len, TurtleSink* sink) {
  const vec3 p = state_.position;
  Located at = locate(field_, p + state_.heading * len, params_.locator);
  if (!at.ok) return false;
  // The locator pulls the point towards the surface, shortening the chord on convex parts;
  // one rescaled retry keeps the distance walked close to the distance asked.
  const vec3 chord = at.point - p;
  const fx c = length(chord);
  if (c.raw > 0 && fabs(c - len) > len / 64) {
    const Located again = locate(field_, p + chord * (len / c), params_.locator);
    if (again.ok) at = again;
  }
  const bool drawn = state_.pen_down && dot(state_.normal, at.normal) >= params_.lift_cos;
  vec3 heading = normalize(tangent_part(state_.heading, at.normal));
  if (heading == vec3{}) heading = normalize(tangent_part(at.point - p, at.normal));
  state_.position = at.point;
  state_.normal = at.normal;
  if (!(heading == vec3{})) state_.heading = heading;
  ++steps_;
  if (sink) sink->moved(state_.position, state_.normal, drawn);
  return true;
}

bool Turtle::forward(fx distance, TurtleSink* sink) {
  fx left = distance;
  const fx step = params_.max_substep;
  while (left.raw > 0) {
    const fx s = fmin(left, step);
    if (!substep(s, sink)) return false;
    left -= s;
  }
  return true;
}

bool Turtle::line_to(const vec3& target, TurtleSink* sink) {
  const fx step = params_.max_substep;
  // A walk on a closed surface reaches any target within a bounded number of sub-steps; the
  // cap keeps a target off the surface from trapping the turtle.
  const fx start = length(target - state_.position);
  const int cap = 8 + 4 * (start / step).to_int_floor();
  for (int i = 0; i < cap; ++i) {
    const vec3 to = target - state_.position;
    const fx dist = length(to);
    if (dist <= step) {
      if (dist.raw > 0) {
        turn_to(to);
        return substep(dist, sink);
      }
      return true;
    }
    turn_to(to);
    if (!substep(step, sink)) return false;
  }
  return false;
}

}  // namespace furrow
