#include "device/turtle/turtle.hpp"

namespace furrow {
namespace {

vec3 tangent_part(const vec3& v, const vec3& n) { return v - n * dot(v, n); }

}  // namespace

Turtle::Turtle(const Field& field, const TurtleParams& params) : field_(field), params_(params) {}

void Turtle::forget_shape() {
  shape_known_ = false;
  bend_ = fx{};
  turn_rate_ = fx{};
  residual_ = fx{};
}

void Turtle::set_state(const TurtleState& s) {
  state_ = s;
  forget_shape();
}

bool Turtle::place(const vec3& near, const vec3& heading_hint) {
  const Located at = locate(field_, near, params_.locator);
  if (!at.ok) return false;
  state_.position = at.point;
  state_.normal = at.normal;
  state_.heading = vec3{};
  forget_shape();
  gradient_length_ = fx::from_int(1);
  turn_to(heading_hint);
  if (state_.heading == vec3{}) {
    // Any tangent will do when the hint is along the normal.
    const vec3 axis = fabs(at.normal.x) < fx::ratio(9, 10) ? vec3{fx::from_int(1), {}, {}} : vec3{{}, fx::from_int(1), {}};
    state_.heading = normalize(tangent_part(axis, at.normal));
  }
  return true;
}

void Turtle::turn(fx radians) {
  if (radians.raw == 0) return;
  fx s, c;
  sincos(radians, s, c);
  turn(s, c);
}

void Turtle::turn(fx sine, fx cosine) {
  const vec3& h = state_.heading;
  const vec3 side = cross(state_.normal, h);
  state_.heading = normalize(tangent_part(h * cosine + side * sine, state_.normal));
}

void Turtle::turn_to(const vec3& direction) {
  const vec3 t = tangent_part(direction, state_.normal);
  const vec3 h = normalize(t);
  // Keep the old heading when the direction has (almost) no tangent part.
  if (length(t) > fx::from_raw(4)) state_.heading = h;
}

bool Turtle::settle_with_locator(const vec3& near, Settled& out) {
  ++counters_.locator;
  const Located at = locate(field_, near, params_.locator);
  if (!at.ok) return false;
  out.point = at.point;
  out.normal = at.normal;
  out.gradient_length = fx::from_int(1);  // not measured; only sizes the next correction
  out.residual = fx{};
  return true;
}

// The cheap settle. Near the surface, corrections -f / |grad| along the previous gradient (the
// normal a sub-step back) converge in one or two values, since the normal has turned little;
// the gradient is taken once, where the value is within tolerance, for the normal. Whatever
// is far off or does not settle goes to the full locator.
bool Turtle::settle(const vec3& predicted, Settled& out) {
  const fx lip = field_.lipschitz().raw > 0 ? field_.lipschitz() : fx::from_int(1);
  const fx tolerance = params_.locator.tolerance.raw > 0 ? params_.locator.tolerance : fx::from_raw(1);
  const fx f_tolerance = fmax(tolerance * lip, fx::from_raw(1));
  vec3 q = predicted;
  fx f = field_.value(q);
  ++counters_.values;
  for (int round = 0; round < 4; ++round) {
    if (fabs(f) <= f_tolerance) {
      const vec3 g = field_.gradient(q);
      ++counters_.gradients;
      const vec3 n = normalize(g);
      if (n == vec3{}) break;
      out.point = q;
      out.normal = n;
      out.gradient_length = length(g);
      out.residual = f;
      return true;
    }
    const fx move = f / gradient_length_;
    if (fabs(move) > params_.max_substep) break;  // far from where it should be: not a correction
    q = q - state_.normal * move;
    f = field_.value(q);
    ++counters_.values;
  }
  return settle_with_locator(q, out);
}

fx Turtle::next_substep_length(fx left) const {
  const fx base = params_.max_substep;
  fx s = base;
  if (shape_known_ && params_.flat_stretch > 1) {
    const fx top = base * params_.flat_stretch;
    // The longest sub-step over which the normal, turning as fast as on the last one, turns
    // by flat_turn at most.
    s = turn_rate_ * top <= params_.flat_turn ? top : fmax(base, params_.flat_turn / turn_rate_);
  }
  if (left <= s) return left;
  // Two even pieces rather than a full one and a sliver that costs as much.
  if (left < s * 2) return left / 2 + fx::from_raw(left.raw & 1);
  return s;
}

bool Turtle::substep(fx len, TurtleSink* sink, fx* walked) {
  const vec3 p = state_.position;
  const vec3 n0 = state_.normal;
  const vec3 h0 = state_.heading;
  Settled at{};
  fx chord_length{};
  fx turned{};
  for (int attempt = 0;; ++attempt) {
    // The tangent move bent by the normal curvature of the last sub-step: the surface falls
    // away from the tangent plane by about bend * len^2 / 2; and the little the last settle
    // left (within tolerance) taken off, so the prediction aims at the surface itself.
    const fx drop = (shape_known_ ? bend_ * len * len / 2 : fx{}) + residual_ / gradient_length_;
    if (!settle(p + h0 * len - n0 * drop, at)) return false;
    // A settle pulled sideways (at a crease) shortens or lengthens the chord; one rescaled
    // retry keeps the distance walked close to the distance asked.
    vec3 chord = at.point - p;
    chord_length = length(chord);
    if (chord_length.raw > 0 && fabs(chord_length - len) > len / 64) {
      ++counters_.rescaled;
      Settled again;
      if (settle_with_locator(p + chord * (len / chord_length), again)) {
        at = again;
        chord = at.point - p;
        chord_length = length(chord);
      }
    }
    turned = length(at.normal - n0);
    // Bounded by the normal change: a long sub-step over a bend it did not foresee is walked
    // again at the length that bend allows.
    if (len > params_.max_substep && turned > params_.flat_turn * 2 && attempt < 2) {
      ++counters_.shortened;
      len = fmax(params_.max_substep, len * params_.flat_turn / turned);
      continue;
    }
    break;
  }
  if (chord_length.raw > 0) {
    bend_ = dot(at.normal - n0, h0) / chord_length;
    turn_rate_ = turned / chord_length;
    shape_known_ = true;
  }
  gradient_length_ = at.gradient_length;
  residual_ = at.residual;
  const bool drawn = state_.pen_down && dot(n0, at.normal) >= params_.lift_cos;
  vec3 heading = normalize(tangent_part(h0, at.normal));
  if (heading == vec3{}) heading = normalize(tangent_part(at.point - p, at.normal));
  state_.position = at.point;
  state_.normal = at.normal;
  if (!(heading == vec3{})) state_.heading = heading;
  ++steps_;
  if (walked) *walked = len;
  if (sink) sink->moved(state_.position, state_.normal, drawn);
  return true;
}

bool Turtle::forward_some(fx& left, int max_substeps, TurtleSink* sink) {
  for (int i = 0; i < max_substeps && left.raw > 0; ++i) {
    fx walked{};
    if (!substep(next_substep_length(left), sink, &walked)) return false;
    left -= walked;
  }
  return true;
}

bool Turtle::forward(fx distance, TurtleSink* sink) {
  fx left = distance;
  while (left.raw > 0)
    if (!forward_some(left, 1 << 20, sink)) return false;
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
