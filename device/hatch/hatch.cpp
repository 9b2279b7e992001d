#include "device/hatch/hatch.hpp"

namespace furrow {
namespace {

// Stands in for the L-system when the motif is a hand-drawn polyline.
const LSystem& empty_lsystem() {
  static const LSystem none;
  return none;
}

vec3 tangent_part(const vec3& v, const vec3& n) { return v - n * dot(v, n); }

// What run() charges against its budget, in eighths of a turtle sub-step (instruction counts
// of the Figure 4 workload, docs/performance/turtle.md): a start point tried (a ray cast, the
// tone and the reference direction), a command that walks nothing (a turn, a push or a pop),
// and the pixels of a motif's composite.
constexpr int64_t substep_cost = 8;   // a sub-step of max_substep
constexpr int64_t settle_cost = 5;    // of which the settle (the rest is its ink)
constexpr int64_t start_attempt_cost = 18;
constexpr int64_t background_attempt_cost = 1;  // the pixel shows no object: no ray is cast
constexpr int64_t command_cost = 1;
constexpr int64_t composite_pixels_per_eighth = 96;

// Dashes and gaps are cut at sub-step ends: keep the stretched sub-steps a quarter of the
// shorter of them at most, so dashes keep their length.
TurtleParams turtle_params(const HatchParams& p) {
  TurtleParams t = p.turtle;
  if (p.dash.raw > 0 && t.max_substep.raw > 0) {
    const fx shortest = p.gap.raw > 0 ? fmin(p.dash, p.gap) : p.dash;
    const int32_t fits = (shortest / (t.max_substep * 4)).to_int_floor();
    if (t.flat_stretch > fits) t.flat_stretch = fits < 1 ? 1 : fits;
  }
  return t;
}

}  // namespace

HatchPainter::HatchPainter(Canvas& canvas, const LSystem& lsys, const HatchParams& params)
    : canvas_(canvas), lsys_(&lsys), params_(params), turtle_(canvas.field(), turtle_params(params)),
      pen_(params, params.seed), sobol_(3, params.seed), walker_(lsys, params.order) {
  turn_angle_ = lsys.angle_radians();
  sincos(turn_angle_, turn_sin_, turn_cos_);
  // A motif without rules (the meander) is its own every order: it is repeated instead.
  const LSystemCounts counts = lsys.counts(params.order);
  if (counts.symbols == lsys.counts(0).symbols && params.order > 1 && counts.draws + counts.moves > 0)
    repeats_ = params.order - 1;
  measure_extent();
  find_target();
}

HatchPainter::HatchPainter(Canvas& canvas, const PolylineStep* steps, int count, const HatchParams& params)
    : canvas_(canvas), poly_(steps), poly_count_(count), params_(params), turtle_(canvas.field(), turtle_params(params)),
      pen_(params, params.seed), sobol_(3, params.seed), walker_(empty_lsystem(), 0) {
  measure_extent();
  find_target();
}

// Start points are drawn over the object's box on screen, not the whole screen, so a small
// object does not waste most of them on the background.
void HatchPainter::find_target() {
  const Rect box = canvas_.object_box();
  target_ = box.empty() ? Rect{0, 0, canvas_.width(), canvas_.height()} : box;
}

// Walks the motif once in the plane to learn its size, so any order scales to motif_size.
void HatchPainter::measure_extent() {
  fx x{}, y{}, heading{};
  fx lo_x{}, hi_x{}, lo_y{}, hi_y{};
  struct Planar { fx x, y, heading; };
  Planar stack[max_stack];
  int top = 0;
  auto advance = [&](fx len) {
    fx s, c;
    sincos(heading, s, c);
    x += c * len;
    y += s * len;
    lo_x = fmin(lo_x, x); hi_x = fmax(hi_x, x);
    lo_y = fmin(lo_y, y); hi_y = fmax(hi_y, y);
  };
  if (poly_) {
    for (int i = 0; i < poly_count_; ++i) {
      heading += poly_[i].turn;
      advance(poly_[i].forward);
    }
  } else {
    LSystemWalker w(*lsys_, params_.order);
    TurtleCommand cmd;
    while (w.next(cmd)) {
      switch (cmd.op) {
        case TurtleOp::draw:
        case TurtleOp::move: advance(fx::from_int(1)); break;
        case TurtleOp::turn_left: heading += turn_angle_; break;
        case TurtleOp::turn_right: heading -= turn_angle_; break;
        case TurtleOp::turn_back: heading += fx_pi; break;
        case TurtleOp::push: if (top < max_stack) stack[top++] = {x, y, heading}; break;
        case TurtleOp::pop: if (top > 0) { --top; x = stack[top].x; y = stack[top].y; heading = stack[top].heading; } break;
      }
      // Keep the heading bounded so long walks never saturate it.
      if (heading > fx_pi) heading -= fx_two_pi;
      if (heading < -fx_pi) heading += fx_two_pi;
    }
  }
  net_turn_ = heading;
  pass_end_x_ = x;
  pass_end_y_ = y;
  extent_ = fmax(fmax(hi_x - lo_x, hi_y - lo_y), fx::from_int(1));
  step_ = params_.motif_size / extent_;
}

vec3 HatchPainter::reference_direction(const vec3& point, const vec3& normal) const {
  const Camera& cam = canvas_.camera();
  vec3 t1 = tangent_part(cam.up(), normal);
  if (length(t1) < fx::ratio(1, 100)) t1 = tangent_part(cam.right(), normal);
  t1 = normalize(t1);
  if (params_.reference == HatchReference::view_up) return t1;
  // Principal curvature direction: the eigenvector with the larger |eigenvalue| of the
  // shape operator restricted to the tangent plane, from finite differences of the gradient.
  const vec3 t2 = cross(normal, t1);
  const Field& f = canvas_.field();
  const fx h = fmax(f.gradient_step() * 2, fx::ratio(1, 128));
  const vec3 g1 = f.gradient(point + t1 * h) - f.gradient(point - t1 * h);
  const vec3 g2 = f.gradient(point + t2 * h) - f.gradient(point - t2 * h);
  const fx a = dot(t1, g1), b = (dot(t1, g2) + dot(t2, g1)) / 2, c = dot(t2, g2);
  if (fabs(a - c) + fabs(b) < fx::from_raw(16)) return t1;  // umbilic: any direction
  const fx theta = atan2(b * 2, a - c) / 2;
  fx s, co;
  sincos(theta, s, co);
  return normalize(t1 * co + t2 * s);
}

int64_t HatchPainter::start_motif() {
  const int w = target_.x1 - target_.x0, h = target_.y1 - target_.y0;
  int64_t cost = 0;
  for (int attempt = 0; attempt < params_.attempts_per_motif; ++attempt) {
    fx u[3];
    sobol_.next(u);
    const fx px = u[0] * w + fx::from_int(target_.x0), py = u[1] * h + fx::from_int(target_.y0);
    const int ix = px.to_int_floor(), iy = py.to_int_floor();
    const bool on_object = ix >= 0 && iy >= 0 && ix < canvas_.width() && iy < canvas_.height() &&
                           canvas_.surface_depth(ix, iy).raw != depth_none;
    cost += on_object ? start_attempt_cost : background_attempt_cost;
    vec3 point, normal;
    if (!on_object || !canvas_.pick(px, py, point, normal)) continue;
    const fx dark = pen_.darkness(canvas_, point, normal);
    if (params_.tone == ToneMode::density && u[2] >= dark) continue;
    if (params_.tone == ToneMode::threshold && dark <= params_.threshold) continue;
    TurtleState st;
    st.position = point;
    st.normal = normal;
    st.heading = reference_direction(point, normal);
    st.pen_down = true;
    turtle_.set_state(st);
    turtle_.turn(params_.rotation + pen_.noise(params_.rotation_jitter));
    PenStyle style = params_.style;
    pressure_ = params_.tone == ToneMode::width ? dark : fx::ratio(1, 2);
    // Lighter where the surface is lit, full colour in the dark.
    if (params_.tone == ToneMode::color) style.color = pen_.toned_color(dark);
    canvas_.path_begin(style);
    pen_.jump(canvas_, point, normal, pressure_, true);
    walker_.restart();
    poly_pos_ = 0;
    repeats_left_ = repeats_;
    pending_turn_ = fx{};
    stack_top_ = 0;
    walk_left_ = fx{};
    in_motif_ = true;
    return cost;
  }
  return cost;
}

// Draw and move commands only set up the walk (walk_left_); run() walks it sub-step by
// sub-step so an increment can end in the middle of a long one.
bool HatchPainter::step_command() {
  if (poly_) {
    if (poly_pos_ >= poly_count_) return false;
    turtle_.turn(poly_[poly_pos_].turn);
    turtle_.turn(pen_.noise(params_.heading_noise));
    turtle_.pen(true);
    const fx len = poly_[poly_pos_++].forward * step_;
    walk_left_ = len + len * pen_.noise(params_.step_noise);
    return true;
  }
  if (pending_turn_.raw != 0) {
    turtle_.turn(pending_turn_);
    pending_turn_ = fx{};
  }
  TurtleCommand cmd;
  if (!walker_.next(cmd)) {
    if (repeats_left_ <= 0) return false;
    --repeats_left_;
    start_repeat();
    walker_.restart();
    return true;
  }
  switch (cmd.op) {
    case TurtleOp::draw:
    case TurtleOp::move: {
      turtle_.turn(pen_.noise(params_.heading_noise));
      turtle_.pen(cmd.op == TurtleOp::draw);
      walk_left_ = step_ + step_ * pen_.noise(params_.step_noise);
      if (walk_left_.raw <= 0) turtle_.pen(true);
      return true;
    }
    case TurtleOp::turn_left: turtle_.turn(turn_sin_, turn_cos_); return true;
    case TurtleOp::turn_right: turtle_.turn(-turn_sin_, turn_cos_); return true;
    case TurtleOp::turn_back: turtle_.turn(fx_pi); return true;
    case TurtleOp::push:
      if (stack_top_ < max_stack) stack_[stack_top_++] = turtle_.state();
      return true;
    case TurtleOp::pop:
      if (stack_top_ > 0) {
        turtle_.set_state(stack_[--stack_top_]);
        const TurtleState& s = turtle_.state();
        pen_.jump(canvas_, s.position, s.normal, pressure_, false);
      }
      return true;
  }
  return true;
}

// A motif without rules is repeated along the way: each pass starts one motif width further
// along the first pass's heading than the one before, whatever its brackets did to the turtle.
// A closed motif (the meander ends where it began) draws the way there, so its repeats make a
// band; an open one moves there without drawing, so its repeats continue its line.
void HatchPainter::start_repeat() {
  const fx to_x = extent_ - pass_end_x_, to_y = -pass_end_y_;
  const fx closed_within = fx::ratio(1, 64);
  if (fabs(pass_end_x_) < closed_within && fabs(pass_end_y_) < closed_within) {
    turtle_.turn(-net_turn_);
    turtle_.pen(true);
    walk_left_ = extent_ * step_;
    return;
  }
  const fx distance = length(vec3{to_x, to_y, fx{}});
  const fx direction = distance < closed_within ? fx{} : atan2(to_y, to_x);
  turtle_.turn(direction - net_turn_);
  turtle_.pen(false);
  walk_left_ = distance < closed_within ? fx{} : distance * step_;
  pending_turn_ = -direction;  // face the first pass's heading once there
}

// A motif is composited as soon as it ends: its own box is small, while the box round all the
// motifs of an increment (they start far apart) can be most of the screen.
void HatchPainter::end_motif() {
  in_motif_ = false;
  walk_left_ = fx{};
  ++progress_.motifs_done;
  const Rect r = canvas_.flush();
  changed_ = rect_union(changed_, r);
  work_ += r.area() / composite_pixels_per_eighth;
}

void HatchPainter::moved(const vec3& point, const vec3& normal, bool drawn) {
  pen_.lay(canvas_, point, normal, drawn, pressure_);
}

Rect HatchPainter::run(int step_budget) {
  changed_ = Rect{};
  if (progress_.finished) return canvas_.flush();
  work_ = 0;
  const int64_t limit = int64_t(step_budget > 0 ? step_budget : 1) * substep_cost;
  const int start = turtle_.steps();
  while (work_ < limit) {
    if (walk_left_.raw > 0) {
      const int before = turtle_.steps();
      const fx left_before = walk_left_;
      const int allowed = int((limit - work_ + substep_cost - 1) / substep_cost);
      const bool ok = turtle_.forward_some(walk_left_, allowed, this);
      // A sub-step costs a settle and the raster of its piece, which grows with its length:
      // charged as the base sub-steps it spans, at least one.
      const int64_t taken = turtle_.steps() - before;
      const fx walked = left_before - (walk_left_.raw > 0 ? walk_left_ : fx{});
      const int64_t spans = turtle_.params().max_substep.raw > 0 ? walked.raw / turtle_.params().max_substep.raw : 0;
      work_ += taken * settle_cost + (spans > taken ? spans : taken) * (substep_cost - settle_cost);
      if (!ok) {
        end_motif();  // the surface was lost: the motif ends where it got to
      } else if (walk_left_.raw <= 0) {
        walk_left_ = fx{};
        turtle_.pen(true);
      }
      continue;
    }
    if (!in_motif_) {
      if (progress_.motifs_done + progress_.motifs_skipped >= params_.count) {
        progress_.finished = true;
        break;
      }
      work_ += start_motif();
      if (!in_motif_) ++progress_.motifs_skipped;
      continue;
    }
    if (!step_command()) {
      end_motif();
    } else if (walk_left_.raw <= 0) {
      work_ += command_cost;  // a walk is charged by its sub-steps
    }
  }
  progress_.turtle_steps += uint64_t(turtle_.steps() - start);
  changed_ = rect_union(changed_, canvas_.flush());
  return changed_;
}

}  // namespace furrow
