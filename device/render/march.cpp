// The ray march: the slab test, and the one march behind march() (the canvas, the framing probe)
// and every pixel ray of the renderers.
#include "device/render/render.hpp"
#include "device/render/render_internal.hpp"

namespace furrow {
using namespace render_detail;
namespace {

// Secant root of the line through (ta, fa > 0) and (tb, fb <= 0), clamped to [lo, hi].
fx secant(fx ta, fx fa, fx tb, fx fb, fx lo, fx hi) {
  const int64_t den = int64_t(fa.raw) - fb.raw;
  fx t = tb;
  if (den > 0) t = fx::saturate(int64_t(ta.raw) + (int64_t(tb.raw) - ta.raw) * fa.raw / den);
  return clamp(t, lo, hi);
}

}  // namespace

bool ray_box(const Ray& r, const Box& b, fx& t_near, fx& t_far) {
  fx tn{}, tf = fx::max();
  const fx o[3] = {r.origin.x, r.origin.y, r.origin.z};
  const fx d[3] = {r.dir.x, r.dir.y, r.dir.z};
  const fx lo[3] = {b.lo.x, b.lo.y, b.lo.z};
  const fx hi[3] = {b.hi.x, b.hi.y, b.hi.z};
  for (int i = 0; i < 3; ++i) {
    if (d[i].raw == 0) {
      if (o[i] < lo[i] || o[i] > hi[i]) return false;
      continue;
    }
    fx t1 = (lo[i] - o[i]) / d[i], t2 = (hi[i] - o[i]) / d[i];
    if (t1 > t2) {
      const fx s = t1; t1 = t2; t2 = s;
    }
    tn = fmax(tn, t1);
    tf = fmin(tf, t2);
    if (tn > tf) return false;
  }
  t_near = tn;
  t_far = tf;
  return true;
}

SurfaceHit render_detail::march_refined(const Field& field, const SafeDistance& safe_distance, const Ray& r, fx t_min, fx t_max,
                         fx min_step, fx tolerance, bool settle_with_gradient) {
  SurfaceHit out;
  Hit& h = out.hit;
  if (t_max < t_min) return out;
  min_step = fmax(min_step, raw(1));
  tolerance = fmax(tolerance, raw(1));
  fx t = t_min;
  fx f = field.value(point_at(r, t));
  int evaluations = 1;
  if (f.raw <= 0) {
    h.hit = true;
    h.t = t;
    h.point = point_at(r, t);
    h.steps = evaluations;
    return out;
  }
  for (;;) {
    const fx free = safe_distance(f);
    const fx safe_end = t + free;
    if (safe_end > t_max) break;
    const fx t_next = fmin(safe_end + min_step, t_max);
    const fx f_next = field.value(point_at(r, t_next));
    ++evaluations;
    if (f_next.raw <= 0) {
      // The first crossing lies in [lo, hi]; (ta, fa) is the last sample outside.
      const int before_refine = evaluations;
      fx lo = safe_end, hi = t_next, ta = t, fa = f, fb = f_next;
      fx estimate = secant(ta, fa, hi, fb, lo, hi);
      bool bisect = false;
      bool first = settle_with_gradient;
      for (int i = 0; i < 40 && hi - lo > tolerance; ++i) {
        const fx width = hi - lo;
        fx m = bisect ? lo + half_of(hi - lo) : estimate;
        if (m <= lo || m >= hi) m = lo + half_of(hi - lo);
        vec3 g;
        const fx fm = first ? field.value_gradient(point_at(r, m), g) : field.value(point_at(r, m));
        ++evaluations;
        if (fm.raw > 0) {
          ta = m;
          fa = fm;
          lo = fmin(fmax(lo, m + safe_distance(fm)), hi);
        } else {
          hi = m;
          fb = fm;
        }
        if (first) {
          first = false;
          const int64_t slope = int64_t(g.x.raw) * r.dir.x.raw + int64_t(g.y.raw) * r.dir.y.raw +
                                int64_t(g.z.raw) * r.dir.z.raw;  // grad . dir in Q32, < 0 entering
          // Only where the ray meets the surface at more than ~1 degree, and f(m) is small (as
          // it is inside a bracket a step wide; the guard keeps the shift below from overflowing).
          if (slope < -(int64_t(1) << 26) && fm.raw < (1 << 24) && fm.raw > -(1 << 24)) {
            const int64_t step = int64_t(fm.raw) * (int64_t(1) << 32) / -slope;  // raw units along the ray
            const fx landing = fx::saturate(int64_t(m.raw) + step);
            if ((step < 0 ? -step : step) <= half_of(tolerance).raw && landing >= lo && landing <= hi) {
              h.hit = true;
              h.t = landing;
              h.point = point_at(r, h.t);
              // The sample at m served as the gradient: it is not counted as a value.
              h.refine_steps = evaluations - 1 - before_refine;
              h.steps = evaluations - 1;
              out.has_gradient = true;
              out.gradient = g;
              return out;
            }
          }
        }
        const fx next = secant(ta, fa, hi, fb, lo, hi);
        // A secant step that moves the estimate by less than half the tolerance has converged
        // (on a smooth surface its error is far smaller than the move).
        const bool converged = !bisect && fabs(next - m) <= half_of(tolerance);
        estimate = next;
        if (converged) break;
        // A secant step that leaves most of the bracket on one side is followed by bisection.
        bisect = (hi - lo) > half_of(width);
      }
      h.hit = true;
      h.t = estimate;
      h.point = point_at(r, h.t);
      h.refine_steps = evaluations - before_refine;
      h.steps = evaluations;
      return out;
    }
    if (t_next >= t_max || evaluations >= march_max_evaluations) break;
    t = t_next;
    f = f_next;
  }
  h.steps = evaluations;
  return out;
}

Hit march(const Field& field, const Ray& r, fx t_min, fx t_max, fx min_step, fx tolerance) {
  return march_refined(field, SafeDistance(field.lipschitz()), r, t_min, t_max, min_step, tolerance, false).hit;
}

}  // namespace furrow
