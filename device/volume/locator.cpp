// The locator: settles a point onto the surface f = 0 along the gradient.
//
// Newton steps p -= f grad / |grad|^2 converge fast near the surface of a distance-like field;
// each is clamped to max_step so a bad gradient cannot throw the point across the object, and a
// step that does not reduce |f| is halved a few times before giving up. Once a step crosses the
// surface the two points bracket it, and the root is refined along that segment (regula falsi
// with the Illinois fix, falling back to bisection), which cannot diverge.
#include "device/volume/volume.hpp"

namespace furrow {
namespace {

// Smallest gradient the locator trusts: below this a Newton step means nothing.
constexpr int64_t min_gradient2 = int64_t(1) << 16;  // |grad|^2 >= 2^-16 (|grad| >= 1/256), Q32

bool sign_differs(fx a, fx b) { return (a.raw < 0) != (b.raw < 0); }

Located finish(const Field& field, const vec3& p, int iterations) {
  Located out;
  out.iterations = iterations;
  const vec3 n = normalize(field.gradient(p));
  if (n == vec3{}) return out;  // no direction to call outward
  out.ok = true;
  out.point = p;
  out.normal = n;
  return out;
}

}  // namespace

Located locate(const Field& field, const vec3& near, const LocatorParams& params) {
  const fx lip = field.lipschitz().raw > 0 ? field.lipschitz() : fx::from_int(1);
  const fx tolerance = params.tolerance.raw > 0 ? params.tolerance : fx::from_raw(1);
  const fx f_tolerance = fmax(tolerance * lip, fx::from_raw(1));
  const fx max_step = params.max_step.raw > 0 ? params.max_step : fx::ratio(1, 8);

  vec3 p = near;
  fx f = field.value(p);
  int it = 0;
  // Newton phase: until the surface is within tolerance or a step crosses it.
  vec3 a{}, b{};
  fx fa{}, fb{};
  bool bracketed = false;
  while (!bracketed) {
    if (fabs(f) <= f_tolerance) return finish(field, p, it);
    if (it >= params.max_iterations) return Located{false, p, {}, it};
    ++it;
    const vec3 g = field.gradient(p);
    const int64_t g2 = int64_t(g.x.raw) * g.x.raw + int64_t(g.y.raw) * g.y.raw + int64_t(g.z.raw) * g.z.raw;
    if (g2 < min_gradient2) return Located{false, p, {}, it};
    // step = -f g / |g|^2, its length |f| / |g| clamped to max_step.
    const fx g_len = length(g);
    fx step_len = fabs(f) / g_len;
    if (step_len > max_step) step_len = max_step;
    vec3 dir = normalize(g);
    vec3 step = dir * (f.raw > 0 ? -step_len : step_len);
    bool moved = false;
    for (int tries = 0; tries < 5; ++tries) {
      const vec3 q = p + step;
      const fx fq = field.value(q);
      if (sign_differs(f, fq) || fq.raw == 0) {
        a = p; fa = f; b = q; fb = fq;
        bracketed = true;
        moved = true;
        break;
      }
      if (fabs(fq) < fabs(f)) {
        p = q; f = fq;
        moved = true;
        break;
      }
      if (tries == 0) {
        // No progress usually means a crease (min/max of two pieces): the gradient beyond it
        // belongs to the other piece, and their sum leads along the crease to the surface.
        const vec3 both = normalize(dir + normalize(field.gradient(q)));
        if (!(both == vec3{})) dir = both;
        step = dir * (f.raw > 0 ? -step_len : step_len);
        continue;
      }
      step = step * fx::ratio(1, 2);
    }
    if (!moved) return Located{false, p, {}, it};
  }

  // Bracket phase: a and b straddle the surface. wa and wb are the values used to interpolate;
  // Illinois halves the weight of an end that stays put twice so the bracket keeps shrinking.
  fx wa = fa, wb = fb;
  int side = 0;
  while (true) {
    if (fabs(fa) <= f_tolerance) return finish(field, a, it);
    if (fabs(fb) <= f_tolerance) return finish(field, b, it);
    const fx gap = length(b - a);
    if (gap <= tolerance) return finish(field, fabs(fa) < fabs(fb) ? a : b, it);
    if (it >= params.max_iterations) return Located{false, fabs(fa) < fabs(fb) ? a : b, {}, it};
    ++it;
    // Regula falsi point, kept inside the middle 90% so a flat end cannot stall it.
    const int64_t den = int64_t(wa.raw) - wb.raw;
    fx t = den != 0 ? fx::ratio(wa.raw, den) : fx::ratio(1, 2);
    t = clamp(t, fx::ratio(1, 20), fx::ratio(19, 20));
    const vec3 m = a + (b - a) * t;
    const fx fm = field.value(m);
    if (sign_differs(fa, fm)) {
      b = m; fb = fm; wb = fm;
      if (side == -1) wa = wa * fx::ratio(1, 2);
      side = -1;
    } else {
      a = m; fa = fm; wa = fm;
      if (side == 1) wb = wb * fx::ratio(1, 2);
      side = 1;
    }
  }
}

}  // namespace furrow
