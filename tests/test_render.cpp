// The renderer: the camera's rays and projections agree, marched hits lie on the true surface
// (checked against double-precision analytic intersections), the accelerated renderer finds
// the same surface as the naive per-pixel march, any row split gives the same pixels, and the
// background is a light picture that ink can be drawn over.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

#include "device/render/render.hpp"
#include "tests/support/fixed_double.hpp"

using namespace furrow;
using furrow_test::to_d;
using furrow_test::to_fx;

namespace {

fx deg(int v) { return fx::from_int(v); }
fx centre(int i) { return fx::from_raw((i << 16) + 32768); }

struct D3 {
  double x, y, z;
};
D3 d3(const vec3& v) { return {to_d(v.x), to_d(v.y), to_d(v.z)}; }
double dot3(const D3& a, const D3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 sub(const D3& a, const D3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double len3(const D3& a) { return std::sqrt(dot3(a, a)); }

// The test objects (the benchmark builds the same ones).
const Sphere sphere({fx::ratio(1, 10), -fx::ratio(1, 20), fx{}}, fx::from_int(1));
const Torus torus({}, fx::ratio(7, 10), fx::ratio(3, 10));
const Sphere csg_body({}, fx::from_int(1));
const Sphere csg_bite({fx::ratio(5, 10), fx::ratio(5, 10), fx::ratio(6, 10)}, fx::ratio(6, 10));
const Csg csg_bitten(CsgOp::subtract, csg_body, csg_bite);
const Torus csg_ring({}, fx::ratio(11, 10), fx::ratio(18, 100));
const Csg csg(CsgOp::unite, csg_bitten, csg_ring);

// First intersection of the ray with the sphere (centre c, radius r) in double precision;
// false on a miss. Also gives the ray's closest approach to the centre.
bool sphere_hit(const D3& o, const D3& dir, const D3& c, double r, double& t, double& closest) {
  const D3 oc = sub(o, c);
  const double dd = dot3(dir, dir), b = dot3(oc, dir), cc = dot3(oc, oc) - r * r;
  const double disc = b * b - dd * cc;
  closest = std::sqrt(std::max(0.0, dot3(oc, oc) - b * b / dd));
  if (disc < 0) return false;
  t = (-b - std::sqrt(disc)) / dd;
  return t >= 0;
}

SurfaceBuffers render(const Field& field, const Camera& cam, bool reference = false, RenderStats* stats = nullptr) {
  SurfaceBuffers b;
  b.resize(cam.width(), cam.height());
  const bool ok = reference ? render_rows_reference(field, cam, b, 0, cam.height(), stats)
                            : render_rows(field, cam, b, 0, cam.height(), stats);
  assert_true(ok);
  return b;
}

bool same(const SurfaceBuffers& a, const SurfaceBuffers& b) {
  return a.width == b.width && a.height == b.height && a.depth == b.depth && a.normal == b.normal &&
         a.shade == b.shade && a.background == b.background;
}

// ---------------------------------------------------------------------------------------------
// Camera

void orbit_places_the_eye(void**) {
  const vec3 target{fx::from_int(1), fx::from_int(2), fx::from_int(3)};
  const fx dist = fx::from_int(5);
  struct Case {
    int yaw, pitch;
    D3 eye_dir;  // unit vector from the target to the eye
  } cases[] = {{0, 0, {0, 0, 1}},   {90, 0, {1, 0, 0}},     {180, 0, {0, 0, -1}}, {-90, 0, {-1, 0, 0}},
               {0, 90, {0, 1, 0}},  {0, -90, {0, -1, 0}},   {45, 0, {std::sqrt(0.5), 0, std::sqrt(0.5)}},
               {0, 30, {0, 0.5, std::sqrt(0.75)}}};
  for (Projection proj : {Projection::perspective, Projection::orthographic}) {
    for (const Case& c : cases) {
      const Camera cam = Camera::orbit(target, dist, deg(c.yaw), deg(c.pitch), fx::from_int(2), 400, 300, proj);
      const D3 eye = d3(cam.eye());
      assert_true(std::fabs(eye.x - (1 + 5 * c.eye_dir.x)) < 1e-3);
      assert_true(std::fabs(eye.y - (2 + 5 * c.eye_dir.y)) < 1e-3);
      assert_true(std::fabs(eye.z - (3 + 5 * c.eye_dir.z)) < 1e-3);
      const D3 fw = d3(cam.forward()), rt = d3(cam.right()), up = d3(cam.up());
      assert_true(std::fabs(dot3(fw, c.eye_dir) + 1) < 1e-4);  // looks at the target
      // An orthonormal, right-handed basis whose up has no downward tilt.
      assert_true(std::fabs(len3(fw) - 1) < 1e-4 && std::fabs(len3(rt) - 1) < 1e-4 && std::fabs(len3(up) - 1) < 1e-4);
      assert_true(std::fabs(dot3(fw, rt)) < 1e-4 && std::fabs(dot3(fw, up)) < 1e-4 && std::fabs(dot3(rt, up)) < 1e-4);
      assert_true(std::fabs(rt.y) < 1e-4);
      const D3 cr{rt.y * up.z - rt.z * up.y, rt.z * up.x - rt.x * up.z, rt.x * up.y - rt.y * up.x};
      assert_true(dot3(cr, fw) < -0.9999);  // right x up = -forward (= towards the viewer)
      // Yaw 0, pitch 0: world +x is screen right, world +y is screen up.
      if (c.yaw == 0 && c.pitch == 0) assert_true(rt.x > 0.9999 && up.y > 0.9999);
    }
  }
}

void view_height_spans_the_image(void**) {
  const vec3 target{};
  for (Projection proj : {Projection::perspective, Projection::orthographic}) {
    const Camera cam = Camera::orbit(target, fx::from_int(4), deg(20), deg(10), fx::from_int(3), 640, 480, proj);
    const Projected c = cam.project(target);
    assert_true(c.in_front);
    // (the eye is target - forward * distance in fixed point: a few raw units off the axis)
    assert_true(std::fabs(to_d(c.x) - 320) < 0.02 && std::fabs(to_d(c.y) - 240) < 0.02);
    assert_true(std::fabs(to_d(c.depth) - 4) < 1e-3);
    // Half the view height above the target is the top edge; the same distance to the right
    // is as many pixels (square pixels).
    const Projected top = cam.project(target + cam.up() * fx::ratio(3, 2));
    assert_true(std::fabs(to_d(top.x) - 320) < 1e-2 && std::fabs(to_d(top.y) - 0) < 1e-2);
    const Projected right = cam.project(target + cam.right() * fx::ratio(3, 2));
    assert_true(std::fabs(to_d(right.x) - 560) < 1e-2 && std::fabs(to_d(right.y) - 240) < 1e-2);
    // One pixel at the target is view_height / height wide.
    assert_true(std::fabs(to_d(cam.pixel_size_at(fx::from_int(4))) - 3.0 / 480) < 2e-5);
  }
}

// project(ray(px, py).origin + t * dir) gives back (px, py), and its depth is depth_of(ray, t).
// Bounds: the Q16.16 ray direction resolves angles to about 2^-16 radian, so a pixel position
// is good to (2.5 + 1 / t) raw units times the focal length in pixels (plus 1/100 pixel):
// about 0.02 pixel at 1080p and t >= 2, 0.09 pixel for a long lens at t = 1/2. Depth: 6 raw.
void ray_and_project_round_trip(void**) {
  double worst_px = 0, worst_ratio = 0;
  int32_t worst_depth = 0;
  for (Projection proj : {Projection::perspective, Projection::orthographic}) {
    for (int view = 0; view < 6; ++view) {
      const int w = 320 + 331 * view, h = 200 + 173 * view;
      const Camera cam = Camera::orbit({fx::ratio(view, 3), -fx::ratio(1, 4), fx::ratio(1, 2)}, fx::ratio(30 + 7 * view, 10),
                                       deg(-170 + 67 * view), deg(-80 + 31 * view), fx::ratio(25 + 3 * view, 10), w, h, proj);
      for (int i = 0; i < 400; ++i) {
        const fx px = fx::from_raw(int32_t((int64_t(w) << 16) * ((i * 37) % 401) / 400));
        const fx py = fx::from_raw(int32_t((int64_t(h) << 16) * ((i * 91) % 401) / 400));
        const Ray r = cam.ray(px, py);
        assert_true(std::fabs(len3(d3(r.dir)) - 1) < 3.0 / 65536);
        for (const fx t : {fx::ratio(1, 2), fx::from_int(2), fx::ratio(37, 10), fx::from_int(7)}) {
          const Projected p = cam.project(r.origin + r.dir * t);
          assert_true(p.in_front);
          const double err = std::max(std::fabs(to_d(p.x - px)), std::fabs(to_d(p.y - py)));
          const double bound = 0.01 + to_d(cam.focal()) * (2.5 + 1 / to_d(t)) / 65536;
          worst_px = std::max(worst_px, err);
          worst_ratio = std::max(worst_ratio, err / bound);
          worst_depth = std::max(worst_depth, std::abs(p.depth.raw - cam.depth_of(r, t).raw));
        }
      }
    }
  }
  std::printf("round trip: worst %.5f px (%.2f of the bound), %d raw depth\n", worst_px, worst_ratio, worst_depth);
  assert_true(worst_ratio <= 1);
  assert_true(worst_depth <= 6);
}

void perspective_rays_fan_out_and_orthographic_rays_are_parallel(void**) {
  const Camera p = Camera::orbit({}, fx::from_int(4), deg(0), deg(0), fx::from_int(2), 200, 100, Projection::perspective);
  const Camera o = Camera::orbit({}, fx::from_int(4), deg(0), deg(0), fx::from_int(2), 200, 100, Projection::orthographic);
  const Ray pl = p.ray(centre(0), centre(50)), pr = p.ray(centre(199), centre(50));
  assert_true(pl.origin == p.eye() && pr.origin == p.eye());
  // The view spans 4 x 2 world units at depth 4: the edge rays leave at about +-26.5 degrees.
  assert_true(std::fabs(to_d(pl.dir.x) + 0.4455) < 0.002 && std::fabs(to_d(pr.dir.x) - 0.4455) < 0.002);
  const Ray ol = o.ray(centre(0), centre(50)), orr = o.ray(centre(199), centre(50));
  assert_true(ol.dir == o.forward() && orr.dir == o.forward());
  // Orthographic: 200 pixels span 2 * 200 / 100 = 4 world units.
  assert_true(std::fabs(to_d(orr.origin.x - ol.origin.x) - 199 * 0.02) < 1e-4);
  // A point behind a perspective eye is not in front; an orthographic one at the eye plane is.
  assert_false(p.project({fx{}, fx{}, fx::from_int(5)}).in_front);
}

void framing_fits_the_box_and_the_object(void**) {
  for (Projection proj : {Projection::perspective, Projection::orthographic}) {
    for (int yaw : {0, 35, 120}) {
      const Box box = torus.bounds();
      const Camera cam = Camera::framing(box, deg(yaw), deg(25), 400, 240, proj);
      double max_half = 0;
      for (int i = 0; i < 8; ++i) {
        const vec3 k{(i & 1) ? box.hi.x : box.lo.x, (i & 2) ? box.hi.y : box.lo.y, (i & 4) ? box.hi.z : box.lo.z};
        const Projected p = cam.project(k);
        assert_true(p.in_front);
        max_half = std::max({max_half, std::fabs(to_d(p.x) - 200), std::fabs(to_d(p.y) - 120)});
      }
      assert_true(std::fabs(max_half - 0.85 * 120) < 1.0);
      // The object framing: the silhouette's extent is about 85% of the shorter side.
      for (const Field* field : {static_cast<const Field*>(&sphere), static_cast<const Field*>(&torus)}) {
        const Camera fc = Camera::framing(*field, deg(yaw), deg(25), 400, 240, proj);
        const SurfaceBuffers b = render(*field, fc);
        int x0 = 400, x1 = -1, y0 = 240, y1 = -1;
        for (int y = 0; y < 240; ++y)
          for (int x = 0; x < 400; ++x)
            if (b.depth[size_t(y) * 400 + x] != depth_none) {
              x0 = std::min(x0, x); x1 = std::max(x1, x); y0 = std::min(y0, y); y1 = std::max(y1, y);
            }
        const double extent = std::max(x1 - x0 + 1, y1 - y0 + 1);
        assert_true(extent > 0.80 * 240 && extent < 0.90 * 240);
        // and it is centred
        assert_true(std::fabs((x0 + x1 + 1) / 2.0 - 200) < 6 && std::fabs((y0 + y1 + 1) / 2.0 - 120) < 6);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Marching

void ray_box_slabs(void**) {
  const Box b{{-fx::from_int(1), -fx::from_int(1), -fx::from_int(1)}, {fx::from_int(1), fx::from_int(2), fx::from_int(1)}};
  fx tn, tf;
  const Ray through{{fx{}, fx{}, fx::from_int(5)}, {fx{}, fx{}, -fx::from_int(1)}};
  assert_true(ray_box(through, b, tn, tf));
  assert_int_equal(tn.raw, fx::from_int(4).raw);
  assert_int_equal(tf.raw, fx::from_int(6).raw);
  const Ray beside{{fx::from_int(2), fx{}, fx::from_int(5)}, {fx{}, fx{}, -fx::from_int(1)}};
  assert_false(ray_box(beside, b, tn, tf));
  const Ray away{{fx{}, fx{}, fx::from_int(5)}, {fx{}, fx{}, fx::from_int(1)}};
  assert_false(ray_box(away, b, tn, tf));
  const Ray inside{{fx{}, fx::from_int(1), fx{}}, {fx{}, fx::from_int(1), fx{}}};
  assert_true(ray_box(inside, b, tn, tf));
  assert_int_equal(tn.raw, 0);
  assert_int_equal(tf.raw, fx::from_int(1).raw);
  // Diagonal: enters through the x face at t = sqrt(2) * 1, leaves through y = 2.
  const fx s = fx::from_raw(46341);  // 1/sqrt(2)
  const Ray diag{{-fx::from_int(2), fx{}, fx{}}, {s, s, fx{}}};
  assert_true(ray_box(diag, b, tn, tf));
  assert_true(std::fabs(to_d(tn) - std::sqrt(2.0)) < 1e-4 && std::fabs(to_d(tf) - 2 * std::sqrt(2.0)) < 1e-4);
}

// Hits on the analytic sphere: every hit point lies within tolerance + 3 raw units of the
// true surface (and, for rays that meet the surface at more than ~11 degrees, the ray
// parameter is within the tolerance of the true one); rays that miss the sphere miss, and
// rays that pass more than min_step inside the rim hit.
void march_hits_the_analytic_sphere(void**) {
  const D3 c = d3(vec3{fx::ratio(1, 10), -fx::ratio(1, 20), fx{}});
  const Box box = sphere.bounds();
  int hits = 0, misses = 0;
  double worst_surface = 0, worst_t = 0;
  for (Projection proj : {Projection::perspective, Projection::orthographic}) {
    for (int view = 0; view < 3; ++view) {
      const Camera cam = Camera::framing(sphere, deg(40 * view - 30), deg(20 * view - 15), 160, 120, proj);
      const MarchTolerances tol = render_tolerances(sphere, cam);
      for (int py = 0; py < 120; ++py) {
        for (int px = 0; px < 160; ++px) {
          const Ray r = cam.ray(centre(px), centre(py));
          const D3 o = d3(r.origin), dir = d3(r.dir);
          double t_true = 0, closest = 0;
          const bool truth = sphere_hit(o, dir, c, 1.0, t_true, closest);
          fx tn, tf;
          const bool in_box = ray_box(r, box, tn, tf);
          const Hit h = in_box ? march(sphere, r, tn, tf, tol.min_step, tol.tolerance) : Hit{};
          if (!truth) {
            // A ray that passes outside by less than the field's rounding may still hit.
            if (closest - 1.0 > 3.0 / 65536) assert_false(h.hit);
            ++misses;
            continue;
          }
          // Deeper than min_step inside the rim: the chord is longer than a step.
          if (1.0 - closest > to_d(tol.min_step)) assert_true(h.hit);
          if (!h.hit) continue;
          ++hits;
          const D3 p = d3(h.point);
          const double off_surface = std::fabs(len3(sub(p, c)) - 1.0);
          worst_surface = std::max(worst_surface, off_surface);
          assert_true(off_surface <= to_d(tol.tolerance) + 3.0 / 65536);
          const D3 q{o.x + dir.x * t_true - c.x, o.y + dir.y * t_true - c.y, o.z + dir.z * t_true - c.z};
          const double incidence = -dot3(dir, q) / len3(q);
          if (incidence > 0.2) {
            worst_t = std::max(worst_t, std::fabs(to_d(h.t) - t_true));
            assert_true(std::fabs(to_d(h.t) - t_true) <= to_d(tol.tolerance) + 8.0 / 65536);
          }
        }
      }
    }
  }
  std::printf("sphere: %d hits, %d misses, worst %.2f raw off the surface, %.2f raw along the ray\n", hits, misses,
              worst_surface * 65536, worst_t * 65536);
  assert_true(hits > 10000 && misses > 10000);
}

void march_edge_cases(void**) {
  const Ray r{{fx{}, fx{}, fx::from_int(5)}, {fx{}, fx{}, -fx::from_int(1)}};
  const Sphere s({}, fx::from_int(1));
  // Starting inside: hit at the start.
  Hit h = march(s, r, fx::from_int(5), fx::from_int(7), fx::ratio(1, 100), fx::ratio(1, 1000));
  assert_true(h.hit);
  assert_int_equal(h.t.raw, fx::from_int(5).raw);
  // An empty interval, and an interval that ends before the surface.
  assert_false(march(s, r, fx::from_int(3), fx::from_int(2), fx::ratio(1, 100), fx::ratio(1, 1000)).hit);
  assert_false(march(s, r, fx{}, fx::ratio(39, 10), fx::ratio(1, 100), fx::ratio(1, 1000)).hit);
  // Head on: t = 4 to within the tolerance, in few evaluations (the step is f / L).
  h = march(s, r, fx{}, fx::from_int(10), fx::ratio(1, 100), fx::ratio(1, 1000));
  assert_true(h.hit);
  assert_true(std::fabs(to_d(h.t) - 4) <= 1.0 / 1000);
  assert_true(h.steps < 8);
  // A field whose Lipschitz bound is 3 (the sphere scaled by 3) takes steps of f/3 and still
  // lands on the surface.
  struct Steep final : Field {
    fx value(const vec3& p) const override { return (length(p) - fx::from_int(1)) * 3; }
    fx lipschitz() const override { return fx::from_int(3); }
    Box bounds() const override { return {{-fx::from_int(1), -fx::from_int(1), -fx::from_int(1)}, {fx::from_int(1), fx::from_int(1), fx::from_int(1)}}; }
  } steep;
  h = march(steep, r, fx{}, fx::from_int(10), fx::ratio(1, 100), fx::ratio(1, 1000));
  assert_true(h.hit && std::fabs(to_d(h.t) - 4) <= 1.0 / 1000);
}

// A thin shell (two spheres 0.02 apart) stands in for a fine feature: a step of f / L never
// passes it even when it starts far away.
void march_does_not_skip_a_thin_shell(void**) {
  const Sphere outer({}, fx::from_int(1));
  const Sphere inner({}, fx::ratio(98, 100));
  const Csg shell(CsgOp::subtract, outer, inner);
  for (int i = 0; i < 200; ++i) {
    // Rays from far away that cut the shell obliquely near its rim.
    const double a = 0.9 + 0.0005 * i;  // offset from the axis, up to the rim
    const Ray r{{to_fx(a), fx{}, fx::from_int(6)}, {fx{}, fx{}, -fx::from_int(1)}};
    const Hit h = march(shell, r, fx{}, fx::from_int(12), fx::ratio(1, 1000), fx::ratio(1, 10000));
    const bool truth = a < 1.0 - 0.0005;  // clearly inside the rim
    if (truth) {
      assert_true(h.hit);
      assert_true(std::fabs(to_d(h.t) - (6 - std::sqrt(1 - a * a))) < 2e-3);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Rendering

constexpr int RW = 200, RH = 136;

// Where one renderer hits and the other misses, the ray may only graze the surface: scanned
// finely, the field along it never goes deeper than min_step * L below zero (a sliver thinner
// than a step, which either march may step over).
void assert_only_grazing(const char* name, const Field& field, const Camera& cam, int x, int y) {
  const MarchTolerances tol = render_tolerances(field, cam);
  const Ray r = cam.ray(centre(x), centre(y));
  fx tn, tf;
  if (!ray_box(r, field.bounds(), tn, tf)) {
    std::printf("%s: (%d, %d) differs but its ray misses the box\n", name, x, y);
    fail();
  }
  int32_t deepest = INT32_MAX;
  for (int32_t t = tn.raw; t <= tf.raw; t += 8) deepest = std::min(deepest, field.value(r.origin + r.dir * fx::from_raw(t)).raw);
  const int64_t allowed = (int64_t(tol.min_step.raw) * field.lipschitz().raw) >> 16;
  if (deepest < -allowed) {
    std::printf("%s: (%d, %d) differs though the ray goes %d raw deep (allowed %lld)\n", name, x, y, -deepest,
                (long long)allowed);
    fail();
  }
}

// Every hit pixel's depth, taken back along its ray, is a point on the surface: |f| no more
// than L times the march tolerance (plus the depth's own rounding). This holds for hits
// settled by the first refinement sample's Newton step as well as for the secant ones.
void assert_hits_on_surface(const char* name, const Field& field, const Camera& cam, const SurfaceBuffers& b) {
  const MarchTolerances tol = render_tolerances(field, cam);
  const double allowed = to_d(field.lipschitz()) * (to_d(tol.tolerance) + 16.0 / 65536);
  double worst = 0;
  for (int y = 0; y < b.height; ++y) {
    for (int x = 0; x < b.width; ++x) {
      const int32_t z = b.depth[size_t(y) * b.width + x];
      if (z == depth_none) continue;
      const Ray r = cam.ray(centre(x), centre(y));
      const double along = dot3(d3(r.dir), d3(cam.forward()));
      const D3 o = d3(r.origin), dir = d3(r.dir);
      const double t = (z / 65536.0) / along;
      const vec3 p{to_fx(o.x + dir.x * t), to_fx(o.y + dir.y * t), to_fx(o.z + dir.z * t)};
      const double off = std::fabs(to_d(field.value(p)));
      worst = std::max(worst, off);
      if (off > allowed) fail_msg("%s: (%d, %d) hit is %.1f raw off the surface (allowed %.1f)", name, x, y, off * 65536, allowed * 65536);
    }
  }
  std::printf("%s: hits within %.1f raw of the surface (allowed %.1f)\n", name, worst * 65536, allowed * 65536);
}

struct View {
  const char* name;
  const Field* field;
  Projection proj;
  int yaw, pitch;
};
const View views[] = {
    {"sphere persp", &sphere, Projection::perspective, 30, 25},
    {"sphere ortho", &sphere, Projection::orthographic, -40, 10},
    {"torus persp", &torus, Projection::perspective, 20, 40},
    {"torus ortho", &torus, Projection::orthographic, 70, 60},
    {"csg persp", &csg, Projection::perspective, 35, 20},
    {"csg ortho", &csg, Projection::orthographic, -120, -15},
};

void render_matches_the_analytic_sphere(void**) {
  const D3 c = d3(vec3{fx::ratio(1, 10), -fx::ratio(1, 20), fx{}});
  for (Projection proj : {Projection::perspective, Projection::orthographic}) {
    const Camera cam = Camera::framing(sphere, deg(30), deg(25), RW, RH, proj);
    const MarchTolerances tol = render_tolerances(sphere, cam);
    const SurfaceBuffers b = render(sphere, cam);
    int disagree = 0;
    for (int y = 0; y < RH; ++y) {
      for (int x = 0; x < RW; ++x) {
        const size_t i = size_t(y) * RW + x;
        const Ray r = cam.ray(centre(x), centre(y));
        double t = 0, closest = 0;
        const bool truth = sphere_hit(d3(r.origin), d3(r.dir), c, 1.0, t, closest);
        const bool got = b.depth[i] != depth_none;
        if (truth != got) {
          // Only where the ray grazes the rim by less than a step.
          assert_true(std::fabs(1.0 - closest) <= to_d(tol.min_step));
          ++disagree;
          continue;
        }
        if (!got) {
          assert_int_equal(b.shade[i], 0);
          assert_true(b.normal[3 * i] == 0 && b.normal[3 * i + 1] == 0 && b.normal[3 * i + 2] == 0);
          continue;
        }
        // The depth is the hit point's view depth; the normal is the sphere's radial direction.
        const D3 dir = d3(r.dir), o = d3(r.origin);
        const D3 p{o.x + dir.x * t, o.y + dir.y * t, o.z + dir.z * t};
        const double true_depth = dot3(sub(p, d3(cam.eye())), d3(cam.forward()));
        const D3 q = sub(p, c);
        const double incidence = -dot3(dir, q);
        if (incidence > 0.2) assert_true(std::fabs(to_d(b.depth_at(x, y)) - true_depth) <= to_d(tol.tolerance) + 8.0 / 65536);
        const D3 n{b.normal[3 * i] / 16384.0, b.normal[3 * i + 1] / 16384.0, b.normal[3 * i + 2] / 16384.0};
        assert_true(std::fabs(len3(n) - 1) < 3e-4);
        assert_true(dot3(n, q) > 0.999);
      }
    }
    assert_true(disagree <= 4);
  }
}

// Rendering the whole view at once and in odd row splits, in any order, gives the same bits.
void any_row_split_gives_the_same_pixels(void**) {
  for (const View& v : views) {
    const Camera cam = Camera::framing(*v.field, deg(v.yaw), deg(v.pitch), RW, RH, v.proj);
    const SurfaceBuffers whole = render(*v.field, cam);
    const std::vector<std::vector<int>> splits = {
        {0, 1, 2, 3, 5, 8, 13, 21, 34, 55, 89, RH},
        {0, 7, 9, 17, 23, 24, 25, 63, 64, 65, 99, 131, RH},
        {0, 3, RH - 5, RH},
    };
    for (size_t k = 0; k < splits.size(); ++k) {
      SurfaceBuffers b;
      b.resize(RW, RH);
      // Back to front for the second split, so no range relies on its neighbours being done.
      const std::vector<int>& s = splits[k];
      for (size_t j = 0; j + 1 < s.size(); ++j) {
        const size_t q = k == 1 ? s.size() - 2 - j : j;
        assert_true(render_rows(*v.field, cam, b, s[q], s[q + 1]));
      }
      if (!same(whole, b)) fail_msg("%s: split %zu differs from the whole render", v.name, k);
    }
    // Row by row.
    SurfaceBuffers rows;
    rows.resize(RW, RH);
    for (int y = 0; y < RH; ++y) assert_true(render_rows(*v.field, cam, rows, y, y + 1));
    if (!same(whole, rows)) fail_msg("%s: row-by-row render differs", v.name);
  }
}

// The accelerated renderer against the naive per-pixel march: the same hit mask except a few
// silhouette pixels, depths within 2 tolerances where the surface faces the ray (grazing
// rays meet a field that changes by one raw unit over a long stretch, so there a depth
// difference of a pixel footprint is allowed), and far fewer field evaluations.
void accelerated_matches_the_naive_march(void**) {
  for (const View& v : views) {
    const Camera cam = Camera::framing(*v.field, deg(v.yaw), deg(v.pitch), RW, RH, v.proj);
    const MarchTolerances tol = render_tolerances(*v.field, cam);
    RenderStats sa, sn;
    const SurfaceBuffers a = render(*v.field, cam, false, &sa);
    const SurfaceBuffers n = render(*v.field, cam, true, &sn);
    int mask = 0, hits = 0;
    double worst_normal = 1.0;
    for (int y = 0; y < RH; ++y) {
      for (int x = 0; x < RW; ++x) {
        const size_t i = size_t(y) * RW + x;
        const bool ha = a.depth[i] != depth_none, hn = n.depth[i] != depth_none;
        if (ha != hn) {
          assert_only_grazing(v.name, *v.field, cam, x, y);
          ++mask;
          continue;
        }
        if (!ha) {
          assert_int_equal(a.background[i], n.background[i]);
          continue;
        }
        ++hits;
        const double facing = -(n.normal[3 * i] * to_d(cam.ray(centre(x), centre(y)).dir.x) +
                                n.normal[3 * i + 1] * to_d(cam.ray(centre(x), centre(y)).dir.y) +
                                n.normal[3 * i + 2] * to_d(cam.ray(centre(x), centre(y)).dir.z)) / 16384.0;
        const int32_t diff = std::abs(a.depth[i] - n.depth[i]);
        const fx footprint = cam.pixel_size_at(fx::from_raw(n.depth[i]));
        if (facing > 0.2) {
          if (diff > 2 * tol.tolerance.raw + 8) fail_msg("%s: (%d, %d) depth differs by %d raw", v.name, x, y, diff);
          // Placed or marched, a hit's normal is the field's own at the hit or, where the
          // neighbours' normals agree to 1.5 degrees, their mean: that smooths a normal feature
          // a pixel wide (a rounded CSG edge seen across: about 1.1 degrees here).
          const double agree = (double(a.normal[3 * i]) * n.normal[3 * i] + double(a.normal[3 * i + 1]) * n.normal[3 * i + 1] +
                                double(a.normal[3 * i + 2]) * n.normal[3 * i + 2]) / (16384.0 * 16384.0);
          worst_normal = std::min(worst_normal, agree);
        } else {
          assert_true(diff <= footprint.raw);
        }
      }
    }
    std::printf("%s: %d hits (%d interpolated), %d mask differences, %.2f vs %.2f evaluations per pixel, normals within %.3f deg\n",
                v.name, hits, int(sa.interpolated), mask, double(sa.field_evaluations) / (RW * RH),
                double(sn.field_evaluations) / (RW * RH), std::acos(std::min(1.0, worst_normal)) * 180.0 / M_PI);
    assert_true(worst_normal > std::cos(1.25 * M_PI / 180.0));
    assert_true(hits > 2000);
    assert_true(mask <= std::max(4, hits / 500));
    const auto shown = std::count_if(a.depth.begin(), a.depth.end(), [](int32_t z) { return z != depth_none; });
    // Every hit's normal comes from the field's gradient at the hit, also where the hit was
    // placed between lattice pixels; on this smooth object most hits are placed so.
    assert_true(sa.hits == uint64_t(shown) && sa.gradients == sa.hits);
    assert_true(sa.interpolated > sa.hits / 8 && sn.interpolated == 0);
    assert_true(sa.field_evaluations < sn.field_evaluations);
    assert_true(sa.rays < sn.rays);
    // The breakdown adds up, and most hits are settled by their first refinement sample.
    assert_true(sa.cone_evaluations + sa.refine_evaluations <= sa.field_evaluations);
    assert_true(sa.cone_evaluations > 0 && sn.cone_evaluations == 0);
    assert_true(sa.refine_evaluations < sa.hits);
    assert_hits_on_surface(v.name, *v.field, cam, a);
    assert_hits_on_surface(v.name, *v.field, cam, n);
  }
}

// Pixels whose ray misses the bounding box, and rays that miss the object, are depth_none
// with a zero normal and no shade; their background is the paper.
void misses_are_depth_none(void**) {
  for (const View& v : views) {
    const Camera cam = Camera::framing(*v.field, deg(v.yaw), deg(v.pitch), RW, RH, v.proj);
    const SurfaceBuffers b = render(*v.field, cam);
    const Box box = v.field->bounds();
    int outside = 0;
    for (int y = 0; y < RH; ++y) {
      for (int x = 0; x < RW; ++x) {
        const size_t i = size_t(y) * RW + x;
        fx tn, tf;
        if (ray_box(cam.ray(centre(x), centre(y)), box, tn, tf)) continue;
        ++outside;
        assert_int_equal(b.depth[i], depth_none);
        assert_int_equal(b.shade[i], 0);
        assert_true(b.normal[3 * i] == 0 && b.normal[3 * i + 1] == 0 && b.normal[3 * i + 2] == 0);
      }
    }
    assert_true(outside > 1000);
  }
  // A camera looking away from the object sees nothing at all.
  const Camera away = Camera::orbit({fx{}, fx{}, fx::from_int(10)}, fx::from_int(3), deg(180), deg(0), fx::from_int(2), 64, 48,
                                    Projection::perspective);
  assert_true(to_d(away.forward().z) > 0.999);  // from z = 7 towards +z, away from the torus
  const SurfaceBuffers b = render(torus, away);
  for (int32_t z : b.depth) assert_int_equal(z, depth_none);
}

double luminance(uint32_t c) {
  return 0.2126 * ((c >> 16) & 255) + 0.7152 * ((c >> 8) & 255) + 0.0722 * (c & 255);
}

// The background: opaque, light everywhere (dark ink needs contrast), the object lit from the
// upper left, the paper a little lighter at the top than at the bottom, the object visibly
// different from the paper, and the same bits on every render.
void background_is_a_light_soft_picture(void**) {
  const Camera cam = Camera::framing(sphere, deg(0), deg(0), RW, RH, Projection::perspective);
  const SurfaceBuffers b = render(sphere, cam);
  const SurfaceBuffers again = render(sphere, cam);
  assert_true(same(b, again));
  double darkest = 255, lit = 0, shadowed = 0;
  int lit_n = 0, shadow_n = 0;
  double paper_top = 0, paper_bottom = 0;
  for (int y = 0; y < RH; ++y) {
    for (int x = 0; x < RW; ++x) {
      const size_t i = size_t(y) * RW + x;
      assert_true((b.background[i] >> 24) == 0xff);
      const double l = luminance(b.background[i]);
      darkest = std::min(darkest, l);
      if (b.depth[i] == depth_none) {
        if (y < 4) paper_top += l;
        if (y >= RH - 4) paper_bottom += l;
        continue;
      }
      // Normals facing up-left against down-right (the upper-left quadrant of the disc).
      const double nx = b.normal[3 * i] / 16384.0, ny = b.normal[3 * i + 1] / 16384.0;
      if (nx < -0.4 && ny > 0.4) { lit += l; ++lit_n; }
      if (nx > 0.4 && ny < -0.4) { shadowed += l; ++shadow_n; }
    }
  }
  assert_true(lit_n > 50 && shadow_n > 50);
  lit /= lit_n;
  shadowed /= shadow_n;
  std::printf("background: darkest %.0f, lit %.0f, shadowed %.0f, paper top %.0f bottom %.0f\n", darkest, lit, shadowed,
              paper_top / (4 * RW), paper_bottom / (4 * RW));
  assert_true(darkest >= 140);              // no black anywhere: ink (~50) stays readable
  assert_true(lit > shadowed + 30);         // the form reads
  assert_true(paper_top > paper_bottom);    // gentle vertical gradient
  // Shade follows the light too.
  const size_t centre_px = size_t(RH / 2) * RW + RW / 2;
  assert_true(b.shade[centre_px] > 100);
}

// The edge pass: any split gives the same bits; it changes only the background, only next to
// a silhouette or an occlusion edge, and only to colours between those around the pixel.
void antialias_softens_only_edges(void**) {
  for (const View& v : views) {
    const Camera cam = Camera::framing(*v.field, deg(v.yaw), deg(v.pitch), RW, RH, v.proj);
    const SurfaceBuffers first = render(*v.field, cam);
    SurfaceBuffers whole = first;
    assert_true(antialias_rows(*v.field, cam, whole, 0, RH));
    SurfaceBuffers split = first;
    for (int y0 : {77, 3, 0, 40, 41}) {
      const int y1 = y0 == 77 ? RH : y0 == 3 ? 40 : y0 == 0 ? 3 : y0 == 40 ? 41 : 77;
      assert_true(antialias_rows(*v.field, cam, split, y0, y1));
    }
    assert_true(same(whole, split));
    assert_true(whole.depth == first.depth && whole.normal == first.normal && whole.shade == first.shade);
    int changed = 0;
    for (int y = 0; y < RH; ++y) {
      for (int x = 0; x < RW; ++x) {
        const size_t i = size_t(y) * RW + x;
        if (whole.background[i] == first.background[i]) continue;
        ++changed;
        bool edge = false;
        int lo[3] = {255, 255, 255}, hi[3] = {0, 0, 0};
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int qx = x + dx, qy = y + dy;
            if (qx < 0 || qy < 0 || qx >= RW || qy >= RH) continue;
            const size_t j = size_t(qy) * RW + qx;
            if ((dx == 0) != (dy == 0) && (first.depth[j] == depth_none) != (first.depth[i] == depth_none)) edge = true;
            if ((dx == 0) != (dy == 0) && first.depth[j] != depth_none && first.depth[i] != depth_none &&
                std::abs(first.depth[j] - first.depth[i]) > 3 * cam.pixel_size_at(fx::from_raw(first.depth[i])).raw)
              edge = true;  // an occlusion edge
            for (int c = 0; c < 3; ++c) {
              const int value = int((first.background[j] >> (16 - 8 * c)) & 255);
              lo[c] = std::min(lo[c], value);
              hi[c] = std::max(hi[c], value);
            }
          }
        }
        assert_true(edge);
        for (int c = 0; c < 3; ++c) {
          const int value = int((whole.background[i] >> (16 - 8 * c)) & 255);
          assert_true(value >= lo[c] - 2 && value <= hi[c] + 2);
        }
      }
    }
    // Silhouettes exist in every view, and most pixels are untouched.
    assert_true(changed > 100 && changed < RW * RH / 10);
  }
  SurfaceBuffers wrong;
  wrong.resize(10, 10);
  assert_false(antialias_rows(sphere, Camera::framing(sphere, deg(0), deg(0), 64, 48), wrong, 0, 48));
}

void buffers_must_fit_the_camera(void**) {
  const Camera cam = Camera::framing(sphere, deg(0), deg(0), 64, 48);
  SurfaceBuffers b;
  assert_false(render_rows(sphere, cam, b, 0, 48));
  b.resize(64, 47);
  assert_false(render_rows(sphere, cam, b, 0, 48));
  assert_false(render_rows_reference(sphere, cam, b, 0, 48));
  b.resize(64, 48);
  // Out-of-range rows are clamped; an empty range does nothing.
  assert_true(render_rows(sphere, cam, b, -10, 100));
  const SurfaceBuffers whole = render(sphere, cam);
  assert_true(same(b, whole));
  assert_true(render_rows(sphere, cam, b, 30, 10));
}

// The builtin models, the seashell above all (the kiosk's default): accelerated against naive
// (each differing pixel checked to be a grazing ray) and split invariance.
void builtin_models_render(void**) {
  for (const char* const* name = builtin_model_names(); *name; ++name) {
    const Field* field = builtin_model(*name);
    assert_non_null(field);
    const Camera cam = Camera::framing(*field, deg(25), deg(20), RW, RH, Projection::perspective);
    RenderStats sa, sn;
    const SurfaceBuffers a = render(*field, cam, false, &sa);
    const SurfaceBuffers n = render(*field, cam, true, &sn);
    int mask = 0, hits = 0;
    for (size_t i = 0; i < a.depth.size(); ++i) {
      if ((a.depth[i] != depth_none) != (n.depth[i] != depth_none)) {
        assert_only_grazing(*name, *field, cam, int(i % RW), int(i / RW));
        ++mask;
      } else if (a.depth[i] != depth_none) {
        ++hits;
      }
    }
    std::printf("%s: %d hits (%d interpolated), %d mask differences, %.2f vs %.2f evaluations per pixel\n", *name, hits,
                int(sa.interpolated), mask, double(sa.field_evaluations) / (RW * RH), double(sn.field_evaluations) / (RW * RH));
    assert_true(hits > 4000);
    assert_true(mask <= std::max(8, hits / 200));
    assert_true(sa.gradients == sa.hits && sa.interpolated > 0 && sa.interpolated < sa.hits);
    assert_hits_on_surface(*name, *field, cam, a);
    SurfaceBuffers split;
    split.resize(RW, RH);
    const int cuts[] = {0, 11, 12, 45, 99, RH};
    for (int k = 4; k >= 0; --k) assert_true(render_rows(*field, cam, split, cuts[k], cuts[k + 1]));
    assert_true(same(a, split));
  }
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(orbit_places_the_eye),
      cmocka_unit_test(view_height_spans_the_image),
      cmocka_unit_test(ray_and_project_round_trip),
      cmocka_unit_test(perspective_rays_fan_out_and_orthographic_rays_are_parallel),
      cmocka_unit_test(framing_fits_the_box_and_the_object),
      cmocka_unit_test(ray_box_slabs),
      cmocka_unit_test(march_hits_the_analytic_sphere),
      cmocka_unit_test(march_edge_cases),
      cmocka_unit_test(march_does_not_skip_a_thin_shell),
      cmocka_unit_test(render_matches_the_analytic_sphere),
      cmocka_unit_test(any_row_split_gives_the_same_pixels),
      cmocka_unit_test(accelerated_matches_the_naive_march),
      cmocka_unit_test(misses_are_depth_none),
      cmocka_unit_test(background_is_a_light_soft_picture),
      cmocka_unit_test(antialias_softens_only_edges),
      cmocka_unit_test(buffers_must_fit_the_camera),
      cmocka_unit_test(builtin_models_render),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
