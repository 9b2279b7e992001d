// The background renderer: tile cones, the marched lattice and the pixels placed between it,
// shading on paper, bands of rows, and the edge pass.
#include "device/render/render.hpp"
#include "device/render/render_internal.hpp"

namespace furrow {
using namespace render_detail;
namespace {

// floor(a / b) for a >= 0, b > 0: never more than the exact quotient, so a distance computed
// with it never exceeds what the bound proves.
fx div_floor(fx a, fx b) {
  if (a.raw <= 0) return fx{};
  const int64_t q = (int64_t(a.raw) << fx::frac_bits) / b.raw;
  return raw(q > INT32_MAX ? INT32_MAX : int32_t(q));
}

// A lower bound on the distance from p to the box (the largest per-axis gap: no square root).
fx box_distance(const Box& b, const vec3& p) {
  const fx dx = fmax(b.lo.x - p.x, p.x - b.hi.x);
  const fx dy = fmax(b.lo.y - p.y, p.y - b.hi.y);
  const fx dz = fmax(b.lo.z - p.z, p.z - b.hi.z);
  return fmax(fmax(fmax(dx, dy), dz), fx{});
}

}  // namespace

MarchTolerances render_tolerances(const Field& field, const Camera& camera) {
  const fx depth = dot(field.bounds().center() - camera.eye(), camera.forward());
  const fx pixel = camera.pixel_size_at(fmax(depth, fx::ratio(1, 16)));
  return {fmax(pixel / 2, raw(2)), fmax(pixel / 16, raw(1))};
}

namespace {

// ---------------------------------------------------------------------------------------------
// The shaded background: a warm paper backdrop and the object lit softly in light tones, so
// dark ink reads on every part of it.

struct Rgb {
  int32_t r, g, b;
};
constexpr Rgb paper_top{0xf3, 0xee, 0xe3};
constexpr Rgb paper_bottom{0xe3, 0xdb, 0xcc};
// Shadows a little cooler than the warm lit tone, the way a pencil study on cream paper reads.
constexpr Rgb object_shadow{0x9c, 0x9a, 0x98};
constexpr Rgb object_lit{0xfd, 0xf8, 0xee};

constexpr uint32_t pack(int32_t r, int32_t g, int32_t b) {
  auto c = [](int32_t v) { return uint32_t(v < 0 ? 0 : (v > 255 ? 255 : v)); };
  return 0xff000000u | (c(r) << 16) | (c(g) << 8) | c(b);
}

// A faint deterministic grain (-1, 0 or +1 level) so large flat areas read as paper.
int32_t grain(int x, int y) {
  uint32_t h = uint32_t(x) * 0x9e3779b1u ^ uint32_t(y) * 0x85ebca77u;
  h ^= h >> 15;
  h *= 0x2c1b3c6du;
  h ^= h >> 12;
  const uint32_t k = h & 7;
  return k < 2 ? -1 : (k > 5 ? 1 : 0);
}

// Paper colour in 1/256 levels: a vertical gradient, a slight darkening towards the corners.
Rgb paper_256(const PaperScale& ps, int x, int y) {
  const int64_t t = (int64_t(y) * 256 * ps.inv_h1) >> 32;  // 0..256
  auto mix = [t](int32_t a, int32_t b) { return int32_t(a * 256 + (b - a) * t); };
  // Squared distance from the centre in Q16: 0 at the centre, 2 in a corner.
  const int64_t dx = (int64_t(2 * x + 1 - ps.w) * ps.inv_w) >> 16;
  const int64_t dy = (int64_t(2 * y + 1 - ps.h) * ps.inv_h) >> 16;
  const int64_t r2 = (dx * dx + dy * dy) >> 16;
  const int64_t keep = 65536 - ((r2 * 1966) >> 16);  // 3% per unit: 6% darker in the corners
  auto v = [keep](int32_t c) { return int32_t((int64_t(c) * keep) >> 16); };
  return {v(mix(paper_top.r, paper_bottom.r)), v(mix(paper_top.g, paper_bottom.g)),
          v(mix(paper_top.b, paper_bottom.b))};
}

uint32_t paper_pixel(const PaperScale& ps, int x, int y) {
  const Rgb c = paper_256(ps, x, y);
  const int32_t n = grain(x, y);
  return pack(((c.r + 128) >> 8) + n, ((c.g + 128) >> 8) + n, ((c.b + 128) >> 8) + n);
}

}  // namespace

void SurfaceBuffers::resize_rows(int w, int h, int first, int count) {
  width = w < 0 ? 0 : w;
  height = h < 0 ? 0 : h;
  rows = count < 0 ? 0 : (count > height ? height : count);
  row0 = first < 0 ? 0 : (first > height - rows ? height - rows : first);
  const size_t n = size_t(width) * size_t(rows);
  depth.assign(n, depth_none);
  normal.assign(with_normals ? n * 3 : 0, 0);
  shade.assign(n, 0);
  sheen.assign(n, 0);
  background.assign(with_background ? n : 0, 0xff000000u);
}

namespace {

// Light directions in view space (x right, y up, z towards the viewer).
constexpr vec3 key_view{fx::from_raw(-36000), fx::from_raw(41000), fx::from_raw(26000)};
constexpr vec3 fill_view{fx::from_raw(42000), fx::from_raw(-14000), fx::from_raw(40000)};

// Pixels from the centre of a w x h block of pixel centres to its farthest one.
fx half_diagonal(int w, int h) {
  return length(vec3{raw((w - 1) << (fx::frac_bits - 1)), raw((h - 1) << (fx::frac_bits - 1)), fx{}}) + raw(1);
}
// pixels / focal, rounded up: a distance in pixels as world units per unit of depth
// (perspective) or as world units (orthographic).
fx over_focal(const Camera& cam, fx pixels) { return div_floor(pixels, cam.focal()) + raw(1); }
constexpr fx sqrt2_up = raw(92682);  // just above sqrt(2)

int level_of(int size) { return size >= 16 ? 3 : (size >= 8 ? 2 : (size >= 4 ? 1 : 0)); }

}  // namespace

View render_detail::make_view(const Field& field, const Camera& camera) {
  View v;
  v.field = &field;
  v.camera = &camera;
  v.box = field.bounds();
  v.safe_distance = SafeDistance(field.lipschitz());
  v.perspective = camera.projection() == Projection::perspective;
  v.tol = render_tolerances(field, camera);
  v.paper = PaperScale(camera.width(), camera.height());
  v.focal_raw = camera.focal().raw > 0 ? camera.focal().raw : 1;
  if (v.focal_raw > 1) v.inv_focal = uint64_t(~uint64_t(0)) / uint64_t(v.focal_raw);
  auto to_world = [&](const vec3& l) {
    const vec3 n = normalize(l);
    return normalize(camera.right() * n.x + camera.up() * n.y - camera.forward() * n.z);
  };
  v.key = to_world(key_view);
  v.fill = to_world(fill_view);
  v.half = normalize(v.key - camera.forward());
  for (int k = 0, size = 2; k < 4; ++k, size *= 2) {
    v.spread_full[k] = over_focal(camera, half_diagonal(size, size));
    v.child_gap_full[k] = over_focal(camera, fx::from_int(size) / 4 * sqrt2_up);
  }

  vec3 corners[8];
  box_corners(v.box, corners);
  fx zmin = fx::max(), zmax = fx::min();
  for (const vec3& k : corners) {
    const fx z = dot(k - camera.eye(), camera.forward());
    zmin = fmin(zmin, z);
    zmax = fmax(zmax, z);
  }
  const fx eps = fx::ratio(1, 1024);
  v.visible = zmax > eps;
  if (!v.visible) return v;
  v.z_near = v.perspective ? fmax(zmin, eps) : fmax(zmin, fx{});
  v.z_far = zmax;
  v.rx0 = 0;
  v.ry0 = 0;
  v.rx1 = camera.width();
  v.ry1 = camera.height();
  // The box projects inside the bounding rectangle of its projected corners when all of them
  // are in front of the eye (always, for parallel projection). Two pixels of margin cover
  // rounding.
  if (!v.perspective || zmin > eps) {
    fx x0 = fx::max(), y0 = fx::max(), x1 = fx::min(), y1 = fx::min();
    for (const vec3& k : corners) {
      const Projected p = camera.project(k);
      x0 = fmin(x0, p.x); y0 = fmin(y0, p.y);
      x1 = fmax(x1, p.x); y1 = fmax(y1, p.y);
    }
    auto clampi = [](int32_t a, int32_t lo, int32_t hi) { return a < lo ? lo : (a > hi ? hi : a); };
    v.rx0 = clampi(x0.to_int_floor() - 2, 0, camera.width());
    v.ry0 = clampi(y0.to_int_floor() - 2, 0, camera.height());
    v.rx1 = clampi(x1.to_int_floor() + 3, 0, camera.width());
    v.ry1 = clampi(y1.to_int_floor() + 3, 0, camera.height());
  }
  return v;
}

void render_detail::write_miss(const View& v, SurfaceBuffers& out, int x, int y) {
  const size_t i = out.index(x, y);
  out.depth[i] = depth_none;
  if (out.with_normals) out.normal[3 * i] = out.normal[3 * i + 1] = out.normal[3 * i + 2] = 0;
  out.shade[i] = 0;
  out.sheen[i] = 0;
  if (out.with_background) out.background[i] = paper_pixel(v.paper, x, y);
}

namespace {

// Pixels [x0, x1) of row y show no surface.
void write_miss_run(const View& v, SurfaceBuffers& out, int x0, int x1, int y) {
  for (int x = x0; x < x1; ++x) write_miss(v, out, x, y);
}

int16_t to_q14(fx c) {
  const int32_t q = (c.raw + (c.raw >= 0 ? 2 : -2)) / 4;
  return int16_t(q > 16384 ? 16384 : (q < -16384 ? -16384 : q));
}

// Soft light: a wrapped diffuse key from the upper left (light reaches a little past the
// terminator, so the shadow side is a gradation rather than a flat tone), a weak fill from
// the lower right, a touch of sky light on faces turned up, and a gentle darkening where the
// surface turns away from the eye so the silhouette reads without an outline.
struct Lighting {
  fx light;  // 0..1, mixes the shadow tone into the lit tone
  fx sheen;  // 0..1, a broad soft highlight mixed towards white
};

// Blinn highlight, with the half vector taken along the view axis for the whole image (the
// per-pixel one would cost a normalisation and look the same); a low power keeps it broad.
fx sheen_of(const View& v, const vec3& n) {
  fx h = clamp(dot(n, v.half), fx{}, fx::from_int(1));
  h = h * h; h = h * h; h = h * h; h = h * h;  // ^16
  return h * fx::ratio(18, 100);
}

Lighting light_surface(const View& v, const vec3& n, const vec3& dir) {
  const fx one = fx::from_int(1);
  const fx wrap = fx::ratio(3, 10);
  const fx key = clamp((dot(n, v.key) + wrap) * fx::ratio(10, 13), fx{}, one);  // (n.l + w) / (1 + w)
  const fx fill = fmax(dot(n, v.fill), fx{});
  const fx sky = raw((dot(n, v.camera->up()) + one).raw >> 1);
  const fx facing = clamp(-dot(n, dir), fx{}, one);
  const fx away = one - facing;
  const fx rim = away * away;
  fx light = fx::ratio(6, 100) + key * fx::ratio(80, 100) + fill * fx::ratio(8, 100) + sky * fx::ratio(8, 100);
  light = clamp(light * (one - rim * rim * fx::ratio(40, 100) - rim * fx::ratio(8, 100)), fx{}, one);
  return {light, sheen_of(v, n)};
}

// Unit normal from the field's gradient (facing the eye where the gradient vanishes); a voxel
// grid's cells would show as facets, so grids shade with their smooth shading gradient.
// `gradient` receives the gradient the normal came from.
vec3 surface_normal(const View& v, const SurfaceHit& sh, const vec3& dir, vec3& gradient) {
  gradient = !v.field->gradient_is_smooth() ? v.field->shading_gradient(sh.hit.point)
             : sh.has_gradient              ? sh.gradient
                                            : v.field->gradient(sh.hit.point);
  const vec3 n = normalize_wide(gradient.x.raw, gradient.y.raw, gradient.z.raw);
  return n == vec3{} ? -dir : n;
}

// The highlight in 1/256 levels towards white (0..46), as the sheen buffer keeps it.
uint8_t sheen_level(fx sheen) { return uint8_t((sheen.raw * 256) >> fx::frac_bits); }

// The object's colour in 1/256 levels (before grain). It sits on the same paper: it takes a
// little of the paper tone so the two belong together.
Rgb object_256(const PaperScale& ps, int x, int y, int32_t sheen, int32_t level) {
  const Rgb p = paper_256(ps, x, y);
  auto channel = [&](int32_t lo, int32_t hi, int32_t paper) {
    int32_t c = lo * 256 + (hi - lo) * level;
    c = (c * 7 + paper) / 8;
    return c + (((255 * 256 - c) * sheen) >> 8);
  };
  return {channel(object_shadow.r, object_lit.r, p.r), channel(object_shadow.g, object_lit.g, p.g),
          channel(object_shadow.b, object_lit.b, p.b)};
}

uint32_t pack_256(const Rgb& c, int x, int y) {
  const int32_t g = grain(x, y);
  return pack(((c.r + 128) >> 8) + g, ((c.g + 128) >> 8) + g, ((c.b + 128) >> 8) + g);
}

int32_t light_level(const Lighting& lit) { return (lit.light.raw * 255 + fx::one_raw / 2) >> fx::frac_bits; }

// A pixel showing the surface at parameter t of its ray r, with unit normal n.
void write_surface(const View& v, SurfaceBuffers& out, int x, int y, const Ray& r, fx t, const vec3& n) {
  const size_t i = out.index(x, y);
  const fx depth = v.camera->depth_of(r, t);
  out.depth[i] = depth.raw == depth_none ? depth_none - 1 : depth.raw;
  if (out.with_normals) {
    out.normal[3 * i] = to_q14(n.x);
    out.normal[3 * i + 1] = to_q14(n.y);
    out.normal[3 * i + 2] = to_q14(n.z);
  }
  const Lighting lit = light_surface(v, n, r.dir);
  const int32_t level = light_level(lit);
  out.shade[i] = uint8_t(level);
  out.sheen[i] = sheen_level(lit.sheen);
  if (out.with_background) out.background[i] = pack_256(object_256(v.paper, x, y, out.sheen[i], level), x, y);
}

}  // namespace

void render_detail::write_hit(const View& v, SurfaceBuffers& out, int x, int y, const Ray& r, const SurfaceHit& sh, RenderStats& s) {
  vec3 gradient;
  const vec3 n = surface_normal(v, sh, r.dir, gradient);
  ++s.hits;
  ++s.gradients;
  write_surface(v, out, x, y, r, sh.hit.t, n);
}

bool render_detail::buffers_fit(const Camera& camera, const SurfaceBuffers& out) {
  const size_t n = size_t(camera.width()) * size_t(out.rows);
  return out.width == camera.width() && out.height == camera.height() && out.row0 >= 0 && out.rows >= 0 &&
         out.row0 + out.rows <= out.height && out.depth.size() == n &&
         out.normal.size() == (out.with_normals ? 3 * n : 0) && out.shade.size() == n && out.sheen.size() == n &&
         out.background.size() == (out.with_background ? n : 0);
}

void SurfaceBuffers::background_row(int y, int x0, int x1, uint32_t* out) const {
  const PaperScale ps(width, height);
  const size_t row = index(0, y);
  for (int x = x0; x < x1; ++x) {
    const size_t i = row + size_t(x);
    out[x] = depth[i] == depth_none ? paper_pixel(ps, x, y) : pack_256(object_256(ps, x, y, sheen[i], shade[i]), x, y);
  }
}

namespace {

// ---------------------------------------------------------------------------------------------
// Cone marching over tiles.

constexpr fx no_surface = fx::max();
constexpr int cone_max_steps = 48;
// Leaf tiles of this size hand their safe depth to per-pixel marching.
constexpr int leaf_tile = 4;

// Rounding allowances: a field value may be off by a few raw units, and the per-pixel rays
// (normalised in fixed point) may stray from the exact pixel ray by about one raw unit per
// unit of distance.
constexpr fx value_margin = raw(4);
constexpr fx spread_margin = raw(4);

// A tile's cone: its pixel-centre rays, their axis through the centre of the tile and the
// radius around the axis that holds all of them.
struct TileCone {
  vec3 base, axis;   // axis point at depth z: base + axis * z
  fx radius0, spread;  // every ray of the tile passes within radius0 + spread * z of it
  fx speed;          // the axis point moves at most this far per unit of depth
  fx u, w;           // the axis in pixels from the image centre (right, up)
  fx radius_at(fx z) const { return radius0 + spread * z; }
};

TileCone tile_cone(const View& v, int x0, int y0, int x1, int y1, int size) {
  const Camera& cam = *v.camera;
  TileCone c;
  // Axis through the centre of the tile's pixel centres.
  c.u = raw(int32_t((int64_t(x0) + x1 - cam.width()) << (fx::frac_bits - 1)));
  c.w = raw(int32_t((int64_t(cam.height()) - y0 - y1) << (fx::frac_bits - 1)));
  const bool full = x1 - x0 == size && y1 - y0 == size;
  const fx hd_over_f = full ? v.spread_full[level_of(size)] : over_focal(cam, half_diagonal(x1 - x0, y1 - y0));
  // u / f and w / f in Q32, then the offset right * u/f + up * w/f in world units.
  const int64_t qu = v.focal_div(int64_t(c.u.raw) << 32), qw = v.focal_div(int64_t(c.w.raw) << 32);
  auto lateral = [&](fx right_c, fx up_c) {
    const int64_t p = int64_t(right_c.raw) * qu + int64_t(up_c.raw) * qw;
    return raw(int32_t(p >= 0 ? (p + (int64_t(1) << 31)) >> 32 : -((-p + (int64_t(1) << 31)) >> 32)));
  };
  const vec3 off{lateral(cam.right().x, cam.up().x), lateral(cam.right().y, cam.up().y),
                 lateral(cam.right().z, cam.up().z)};
  if (v.perspective) {
    c.base = cam.eye();
    c.axis = cam.forward() + off;
    c.radius0 = value_margin;
    c.spread = hd_over_f + spread_margin;
    // |axis| = sqrt(1 + (u/f)^2 + (w/f)^2) <= 1 + ((u/f)^2 + (w/f)^2) / 2: no square root.
    const int64_t qu16 = qu >> 16, qw16 = qw >> 16;
    c.speed = fx::saturate(fx::one_raw + ((qu16 * qu16 + qw16 * qw16) >> 17) + 4);
  } else {
    c.base = cam.eye() + off;
    c.axis = cam.forward();
    c.radius0 = hd_over_f + value_margin;
    c.spread = spread_margin;
    c.speed = fx::from_int(1) + raw(4);
  }
  return c;
}

struct ConeResult {
  fx z;      // no ray of the tile meets the surface at a depth in [start, z); no_surface: none at all
  fx empty;  // radius of a ball around the axis point at z known to hold no surface (or 0)
};

// Marches the cone from depth z. `seed` is an empty-ball radius already known around the
// axis point at z (inherited from the parent tile), which saves the first evaluation.
ConeResult cone_safe_depth(const View& v, const TileCone& c, fx z, fx seed, uint64_t& evaluations) {
  const fx advance_div = c.speed + c.spread;
  for (int i = 0; i < cone_max_steps; ++i) {
    if (z >= v.z_far) return {no_surface, fx{}};
    const fx radius = c.radius_at(z);
    fx empty = seed;
    seed = fx{};
    if (empty <= radius + half_of(radius)) {
      const vec3 p = c.base + c.axis * z;
      empty = fmax(empty, box_distance(v.box, p));
      if (empty < radius * 2) {
        const fx value = v.field->value(p);
        ++evaluations;
        if (value <= value_margin) return {z, fx{}};
        empty = fmax(empty, v.safe_distance(value - value_margin));
      }
    }
    // Stop once the cone is nearly as wide as the empty ball: smaller tiles take over.
    if (empty <= radius + half_of(radius)) return {z, empty};
    z = z + div_floor(empty - radius, advance_div);
  }
  return {z, fx{}};
}

// A pixel's ray, and 1 / (dir . forward) in Q16 rounded down (0 when the ray points away from
// the view axis) to turn depths into distances along it.
struct PixelRay {
  Ray r;
  int64_t inv_along = 0;
};

PixelRay pixel_ray(const View& v, int x, int y) {
  PixelRay p{v.camera->ray(pixel_centre(x), pixel_centre(y)), 0};
  const fx along = dot(p.r.dir, v.camera->forward());
  if (along.raw > 0) p.inv_along = (int64_t(1) << 32) / along.raw;
  return p;
}

// What a marched pixel leaves for its neighbours' interpolation.
struct PixelSample {
  int32_t depth = depth_none;  // as written to the buffers
  vec3 gradient{}, normal{};   // the field's gradient the normal came from, and the unit normal
};

// The ray starts at the tile's safe depth (which the cone reached from the box's near side),
// moved on by what is left of the tile's empty ball around this ray, and ends at the box's far
// depth: no slab test per pixel, since the cone already skipped the empty space in front and
// beyond the box the field has no zero to find. The pixel is written only when `write` is set
// (a band also marches lattice pixels of the rows next to the ones it was asked for).
PixelSample march_pixel(const View& v, SurfaceBuffers& out, int x, int y, const PixelRay& p, fx z_safe, fx free,
                        bool write, RenderStats& s) {
  PixelSample sample;
  if (p.inv_along == 0) {
    if (write) write_miss(v, out, x, y);
    return sample;
  }
  // Rounded down for the start and up for the end.
  const fx t_start = fx::saturate((int64_t(z_safe.raw) * p.inv_along) >> 16) + free;
  const fx t_end = fx::saturate(((int64_t(v.z_far.raw) * (p.inv_along + 1)) >> 16) + 1);
  ++s.rays;
  const SurfaceHit sh = march_refined(*v.field, v.safe_distance, p.r, t_start, t_end, v.tol.min_step, v.tol.tolerance, true);
  const Hit& h = sh.hit;
  s.field_evaluations += uint64_t(h.steps);
  s.refine_evaluations += uint64_t(h.refine_steps);
  if (!h.hit) {
    if (write) write_miss(v, out, x, y);
    return sample;
  }
  sample.normal = surface_normal(v, sh, p.r.dir, sample.gradient);
  const fx depth = v.camera->depth_of(p.r, h.t);
  sample.depth = depth.raw == depth_none ? depth_none - 1 : depth.raw;
  if (write) {
    ++s.hits;
    ++s.gradients;
    write_surface(v, out, x, y, p.r, h.t, sample.normal);
  }
  return sample;
}

// ---------------------------------------------------------------------------------------------
// Bands: cones per tile, then the pixels of a fixed lattice, then the pixels between them
// (docs/performance/render.md, "Placed pixels", gives the rules and what they cannot see).
// Every fourth pixel of every fourth row is marched; the others, coarse to fine, are placed at
// their neighbours' mean depth when those hit a smooth patch facing the eye and Newton steps
// put the pixel on the surface, and marched otherwise. A band computes every lattice pixel its pixels read, also in rows next to the ones asked for,
// so any row split gives the same bits.

constexpr int interpolation_depth_pixels = 8;
constexpr int32_t interpolation_min_cos = 65208;  // 0.995 in Q16
constexpr int32_t interpolation_mean_normal_cos = 65514;  // 0.99966 in Q16: 1.5 degrees
constexpr int32_t interpolation_min_facing = 6554;  // 0.1 in Q16: within about 84 degrees of the eye (lower gains nothing: the Newton check fails there)
// Top tiles of the cone hierarchy (a band is render_band_rows / top_tile of them high).
constexpr int top_tile = 16;
static_assert(render_band_rows % top_tile == 0);
constexpr int tile_window = 2 * top_tile;  // columns of two neighbouring top tiles

struct LeafSafe {
  fx z = no_surface;  // no_surface: no ray of the tile meets the surface
  fx free{};
};

struct Band {
  int y0 = 0, y1 = 0;      // the band's rows (the last band may be cut by the image)
  int own0 = 0, own1 = 0;  // rows written
  int need0 = 0, need1 = 0;  // rows whose lattice pixels are needed: one more either side
  int march0 = 0, march1 = 0;  // rows whose leaves and marched pixels are needed: two more either side
  // A top tile's pixels between lattice pixels are finished once the next tile's lattice pixels
  // are known, so two tiles are kept: leaves by (row - y0) / 2 and x / 2, lattice pixels by
  // row - y0 and x, both modulo the window.
  LeafSafe leaf[render_band_rows / leaf_tile][tile_window / leaf_tile];
  PixelSample lattice[render_band_rows][tile_window];

  bool lattice_row(int y) const { return ((y - y0) & 1) == 0 || y == y1 - 1; }
  // Lattice rows marched in full, as marched_column is for columns.
  bool marched_row(int y) const { return ((y - y0) & 3) == 0 || y == y1 - 1 || y + 2 > y1 - 1; }
  LeafSafe& leaf_at(int x, int y) { return leaf[(y - y0) / leaf_tile][(x / leaf_tile) % (tile_window / leaf_tile)]; }
  PixelSample& lattice_at(int x, int y) { return lattice[y - y0][x % tile_window]; }
};

bool lattice_column(int width, int x) { return (x & 1) == 0 || x == width - 1; }
// Lattice columns marched in full: every fourth, the last, and an even one with no fourth
// column two to its right. The others (x = 2 mod 4) are placed between the two marched ones.
bool marched_column(int width, int x) { return (x & 3) == 0 || x == width - 1 || x + 2 > width - 1; }

void set_leaves(Band& b, int x0, int y0, int x1, int y1, fx z, fx free) {
  for (int y = y0; y < y1; y += leaf_tile)
    for (int x = x0; x < x1; x += leaf_tile) b.leaf_at(x, y) = {z, free};
}

// One tile: its cone result depends only on its own position and its parent's, never on the
// requested rows, which is what makes any row split give the same pixels. `parent` is the
// parent tile's cone and result (nullptr for a top tile). Fills the band's leaves.
void plan_tile(const View& v, Band& b, int width, int x0, int y0, int size, fx z_start, const TileCone* parent,
               fx parent_empty, RenderStats& s) {
  const int x1 = x0 + size < width ? x0 + size : width;
  const int y1 = y0 + size < b.y1 ? y0 + size : b.y1;
  if (y0 >= b.march1 || y1 <= b.march0 || x0 >= x1) return;
  if (!v.visible || x1 <= v.rx0 || x0 >= v.rx1 || y1 <= v.ry0 || y0 >= v.ry1) {
    set_leaves(b, x0, y0, x1, y1, no_surface, fx{});
    return;
  }
  const TileCone cone = tile_cone(v, x0, y0, x1, y1, size);
  // What is left of the parent's empty ball around this tile's own axis point: the axes are
  // |offset| / f apart per unit of depth (perspective) or |offset| / f apart (orthographic).
  fx seed{};
  if (parent && parent_empty.raw > 0) {
    const fx du = fabs(cone.u - parent->u), dw = fabs(cone.w - parent->w);
    const bool standard = du == dw && du.raw == (size << (fx::frac_bits - 1));
    const fx gap_over_f = standard ? v.child_gap_full[level_of(size * 2)] : over_focal(*v.camera, fmax(du, dw) * sqrt2_up);
    const fx gap = v.perspective ? gap_over_f * z_start : gap_over_f;
    seed = fmax(parent_empty - gap - spread_margin * z_start - value_margin, fx{});
  }
  const uint64_t before = s.field_evaluations;
  const ConeResult c = cone_safe_depth(v, cone, z_start, seed, s.field_evaluations);
  s.cone_evaluations += s.field_evaluations - before;
  if (c.z == no_surface) {
    set_leaves(b, x0, y0, x1, y1, no_surface, fx{});
    return;
  }
  if (size <= leaf_tile) {
    // Every pixel ray at depth z lies within the cone's radius of the axis point.
    set_leaves(b, x0, y0, x1, y1, c.z, fmax(c.empty - cone.radius_at(c.z), fx{}));
    return;
  }
  const int half = size / 2;
  plan_tile(v, b, width, x0, y0, half, c.z, &cone, c.empty, s);
  plan_tile(v, b, width, x0 + half, y0, half, c.z, &cone, c.empty, s);
  plan_tile(v, b, width, x0, y0 + half, half, c.z, &cone, c.empty, s);
  plan_tile(v, b, width, x0 + half, y0 + half, half, c.z, &cone, c.empty, s);
}

// Places pixel (x, y) between the `count` lattice samples `n` (2 or 4, the same distance away),
// as the bands' rules say; false when it must be marched. `keep` receives what the pixel leaves for
// its own neighbours; the buffers are written only when `write` is set.
bool interpolate_from(const View& v, SurfaceBuffers& out, const PixelSample* const* n, int count, int x, int y,
                      const PixelRay& p, bool write, PixelSample* keep, RenderStats& s) {
  if (p.inv_along == 0) return false;
  int32_t dmin = INT32_MAX, dmax = INT32_MIN;
  int64_t dsum = 0, gx = 0, gy = 0, gz = 0;
  for (int i = 0; i < count; ++i) {
    const PixelSample& q = *n[i];
    if (q.depth == depth_none) return false;
    // Near a silhouette the depth changes too fast across a pixel for a Newton step along the ray.
    const int64_t facing = -(int64_t(q.normal.x.raw) * p.r.dir.x.raw + int64_t(q.normal.y.raw) * p.r.dir.y.raw +
                             int64_t(q.normal.z.raw) * p.r.dir.z.raw);
    if (facing < int64_t(interpolation_min_facing) << 16) return false;
    dmin = q.depth < dmin ? q.depth : dmin;
    dmax = q.depth > dmax ? q.depth : dmax;
    dsum += q.depth;
    gx += q.gradient.x.raw; gy += q.gradient.y.raw; gz += q.gradient.z.raw;
  }
  int64_t least_cos = INT64_MAX;
  for (int i = 0; i < count; ++i)
    for (int j = i + 1; j < count; ++j) {
      const vec3 &a = n[i]->normal, &c = n[j]->normal;
      const int64_t cosine = (int64_t(a.x.raw) * c.x.raw + int64_t(a.y.raw) * c.y.raw + int64_t(a.z.raw) * c.z.raw) >> 16;
      if (cosine < interpolation_min_cos) return false;
      least_cos = cosine < least_cos ? cosine : least_cos;
    }
  const int64_t footprint = v.camera->pixel_size_at(raw(dmin)).raw;
  if (int64_t(dmax) - dmin > footprint * interpolation_depth_pixels) return false;
  const int64_t depth = (dsum + count / 2) / count;  // depths are positive
  const fx t = fx::saturate((depth * p.inv_along) >> 16);
  // Where the neighbours' normals agree to within 1.5 degrees, their mean is the normal (to
  // second order in the spacing) and the Newton steps use their mean gradient, so a value is all
  // the field gives. Elsewhere a smooth field gives its own gradient with the value (the slope
  // and the normal) and a grid shades with its shading gradient at the hit.
  const bool mean_normal = least_cos >= interpolation_mean_normal_cos;
  const bool own_gradient = !mean_normal && v.field->gradient_is_smooth();
  auto sample = [&](fx at, vec3& g) {
    ++s.field_evaluations;
    if (own_gradient) return v.field->value_gradient(point_at(p.r, at), g);
    g = {fx::saturate(gx / count), fx::saturate(gy / count), fx::saturate(gz / count)};
    return v.field->value(point_at(p.r, at));
  };
  // grad . dir in Q32, < 0 entering; the same guards as the march's Newton step.
  auto newton = [&](fx f, const vec3& g, int64_t& step) {
    const int64_t slope = int64_t(g.x.raw) * p.r.dir.x.raw + int64_t(g.y.raw) * p.r.dir.y.raw +
                          int64_t(g.z.raw) * p.r.dir.z.raw;
    if (!(slope < -(int64_t(1) << 26) && f.raw < (1 << 24) && f.raw > -(1 << 24))) return false;
    step = int64_t(f.raw) * (int64_t(1) << 32) / -slope;
    return true;
  };
  vec3 g;
  int64_t step = 0;
  if (!newton(sample(t, g), g, step)) return false;
  int64_t landing = int64_t(t.raw) + step;
  if ((step < 0 ? -step : step) > v.tol.tolerance.raw) {
    // A little off the mean depth (a curved patch): one more Newton step from the landing,
    // as long as the whole move stays within a pixel footprint; its gradient is the normal's.
    if ((step < 0 ? -step : step) > footprint) return false;
    int64_t step2 = 0;
    if (!newton(sample(fx::saturate(landing), g), g, step2)) return false;
    if ((step2 < 0 ? -step2 : step2) > half_of(v.tol.tolerance).raw) return false;
    landing += step2;
    if ((landing - t.raw < 0 ? t.raw - landing : landing - t.raw) > footprint) return false;
  }
  const fx hit_t = fx::saturate(landing);
  vec3 normal;
  if (mean_normal) {
    int64_t nx = 0, ny = 0, nz = 0;
    for (int i = 0; i < count; ++i) {
      nx += n[i]->normal.x.raw; ny += n[i]->normal.y.raw; nz += n[i]->normal.z.raw;
    }
    normal = normalize_wide(nx, ny, nz);
  } else {
    if (!own_gradient) g = v.field->shading_gradient(point_at(p.r, hit_t));
    normal = normalize_wide(g.x.raw, g.y.raw, g.z.raw);
  }
  if (normal == vec3{}) return false;
  if (keep) {
    const fx d = v.camera->depth_of(p.r, hit_t);
    keep->depth = d.raw == depth_none ? depth_none - 1 : d.raw;
    keep->gradient = g;
    keep->normal = normal;
  }
  if (write) {
    write_surface(v, out, x, y, p.r, hit_t, normal);
    ++s.hits;
    ++s.gradients;
    ++s.interpolated;
  }
  return true;
}

// A pixel of the finest level: between two lattice samples on its row or column, or four on
// the diagonals.
bool interpolate_pixel(const View& v, SurfaceBuffers& out, Band& b, int x, int y, const PixelRay& p, RenderStats& s) {
  const PixelSample* n[4];
  int count = 2;
  if (b.lattice_row(y)) {
    n[0] = &b.lattice_at(x - 1, y);
    n[1] = &b.lattice_at(x + 1, y);
  } else if (lattice_column(out.width, x)) {
    n[0] = &b.lattice_at(x, y - 1);
    n[1] = &b.lattice_at(x, y + 1);
  } else {
    n[0] = &b.lattice_at(x - 1, y - 1);
    n[1] = &b.lattice_at(x + 1, y - 1);
    n[2] = &b.lattice_at(x - 1, y + 1);
    n[3] = &b.lattice_at(x + 1, y + 1);
    count = 4;
  }
  if (interpolate_from(v, out, n, count, x, y, p, true, nullptr, s)) return true;
  if (count == 2) return false;
  // Next to a silhouette or a crease one diagonal may still hold two agreeing hits, with the
  // pixel at their midpoint.
  const PixelSample* diagonal[2] = {n[0], n[3]};
  if (interpolate_from(v, out, diagonal, 2, x, y, p, true, nullptr, s)) return true;
  const PixelSample* anti[2] = {n[1], n[2]};
  return interpolate_from(v, out, anti, 2, x, y, p, true, nullptr, s);
}

// The pixels between lattice pixels of the top tile at x0, in the rows asked for.
void finish_tile(const View& v, SurfaceBuffers& out, Band& b, int x0, RenderStats& s) {
  const int x1 = x0 + top_tile < out.width ? x0 + top_tile : out.width;
  for (int y = b.own0; y < b.own1; ++y) {
    const bool row_on_lattice = b.lattice_row(y);
    for (int x = x0; x < x1; ++x) {
      const LeafSafe leaf = b.leaf_at(x, y);
      if (leaf.z == no_surface) {
        // The whole leaf row is paper (its lattice pixels too, which get the same bits again).
        const int end = (x / leaf_tile + 1) * leaf_tile < x1 ? (x / leaf_tile + 1) * leaf_tile : x1;
        write_miss_run(v, out, x, end, y);
        x = end - 1;
        continue;
      }
      if (row_on_lattice && lattice_column(out.width, x)) continue;
      const PixelRay p = pixel_ray(v, x, y);
      if (interpolate_pixel(v, out, b, x, y, p, s)) continue;
      march_pixel(v, out, x, y, p, leaf.z, leaf.free, true, s);
    }
  }
}

// One lattice pixel: paper when its leaf is empty, else placed between the two samples `n`
// (when given) or marched; what it finds is kept for the pixels around it.
void lattice_pixel(const View& v, SurfaceBuffers& out, Band& b, int x, int y, const PixelSample* const* n,
                   RenderStats& s) {
  const bool write = y >= b.own0 && y < b.own1;
  const LeafSafe leaf = b.leaf_at(x, y);
  PixelSample& sample = b.lattice_at(x, y);
  if (leaf.z == no_surface) {
    sample = PixelSample{};
    if (write) write_miss(v, out, x, y);
    return;
  }
  const PixelRay p = pixel_ray(v, x, y);
  if (n && interpolate_from(v, out, n, 2, x, y, p, write, &sample, s)) return;
  sample = march_pixel(v, out, x, y, p, leaf.z, leaf.free, write, s);
}

// The lattice pixels of the top tile at x0 between marched ones, in every lattice row the band
// needs: across rows, those of the rows between marched rows at marched columns (from the
// samples two rows up and down); along rows, the even columns between marched ones (from the
// samples two columns left and right).
void place_lattice_pixels(const View& v, SurfaceBuffers& out, Band& b, int x0, bool across_rows, RenderStats& s) {
  const int x1 = x0 + top_tile < out.width ? x0 + top_tile : out.width;
  const int dx = across_rows ? 0 : 2, dy = across_rows ? 2 : 0;
  for (int y = b.need0; y < b.need1; ++y) {
    if (!b.lattice_row(y) || (across_rows && b.marched_row(y))) continue;
    for (int x = x0; x < x1; ++x) {
      const bool marched = marched_column(out.width, x);
      if (across_rows ? !marched : (marched || !lattice_column(out.width, x))) continue;
      const PixelSample* n[2] = {&b.lattice_at(x - dx, y - dy), &b.lattice_at(x + dx, y + dy)};
      lattice_pixel(v, out, b, x, y, n, s);
    }
  }
}

// Coarse to fine: lattice pixels on every fourth row and column are marched; the lattice
// pixels between them are placed from them (rows, then columns), and the other pixels from
// the lattice. A tile's columns are finished once the next tile's marched pixels are known.
void render_band(const View& v, SurfaceBuffers& out, Band& b, RenderStats& s) {
  const int tile = top_tile;
  const int tiles = (out.width + tile - 1) / tile;
  for (int k = 0; k <= tiles; ++k) {
    if (k < tiles) {
      const int x0 = k * tile, x1 = x0 + tile < out.width ? x0 + tile : out.width;
      for (int ty = b.y0; ty < b.y1; ty += tile) plan_tile(v, b, out.width, x0, ty, tile, v.z_near, nullptr, fx{}, s);
      for (int y = b.march0; y < b.march1; ++y) {
        if (!b.marched_row(y)) continue;
        for (int x = x0; x < x1; ++x)
          if (marched_column(out.width, x)) lattice_pixel(v, out, b, x, y, nullptr, s);
      }
      place_lattice_pixels(v, out, b, x0, true, s);
    }
    if (k > 0) {
      place_lattice_pixels(v, out, b, (k - 1) * tile, false, s);
      finish_tile(v, out, b, (k - 1) * tile, s);
    }
  }
}

}  // namespace

bool render_rows(const Field& field, const Camera& camera, SurfaceBuffers& out, int row_begin, int row_end,
                 RenderStats* stats) {
  if (!buffers_fit(camera, out)) return false;
  if (row_begin < out.row0) row_begin = out.row0;
  if (row_end > out.row0 + out.rows) row_end = out.row0 + out.rows;
  if (row_begin >= row_end) return true;
  const View v = make_view(field, camera);
  RenderStats s;
  Band b;
  const int band = render_band_rows;
  for (int y0 = (row_begin / band) * band; y0 < row_end; y0 += band) {
    b.y0 = y0;
    b.y1 = y0 + band < out.height ? y0 + band : out.height;
    b.own0 = y0 > row_begin ? y0 : row_begin;
    b.own1 = b.y1 < row_end ? b.y1 : row_end;
    b.need0 = b.own0 - 1 > y0 ? b.own0 - 1 : y0;
    b.need1 = b.own1 + 1 < b.y1 ? b.own1 + 1 : b.y1;
    b.march0 = b.need0 - 2 > y0 ? b.need0 - 2 : y0;
    b.march1 = b.need1 + 2 < b.y1 ? b.need1 + 2 : b.y1;
    render_band(v, out, b, s);
  }
  if (stats) *stats += s;
  return true;
}

namespace {

// A pixel on a silhouette or an occlusion edge: a 4-neighbour differs in whether it shows the
// surface, or shows it at a depth more than edge_depth_pixels footprints away.
constexpr int edge_depth_pixels = 3;

bool is_edge(const View& v, const SurfaceBuffers& b, int x, int y) {
  const int32_t z = b.depth[size_t(y) * b.width + x];
  const int32_t jump =
      z == depth_none ? 0 : v.camera->pixel_size_at(fx::from_raw(z)).raw * edge_depth_pixels;
  const int nx[4] = {x - 1, x + 1, x, x};
  const int ny[4] = {y, y, y - 1, y + 1};
  for (int k = 0; k < 4; ++k) {
    if (nx[k] < 0 || ny[k] < 0 || nx[k] >= b.width || ny[k] >= b.height) continue;
    const int32_t n = b.depth[size_t(ny[k]) * b.width + nx[k]];
    if ((n == depth_none) != (z == depth_none)) return true;
    if (z != depth_none && (n - z > jump || z - n > jump)) return true;
  }
  return false;
}

// The first pass's colour of a pixel, rebuilt from depth, normal and shade (which the edge
// pass never writes), so the pass can read its neighbours while other rows are being
// smoothed and still give the same bits.
Rgb first_pass_256(const View& v, const SurfaceBuffers& b, int x, int y) {
  const size_t i = size_t(y) * b.width + x;
  if (b.depth[i] == depth_none) return paper_256(v.paper, x, y);
  const vec3 n{raw(b.normal[3 * i] * 4), raw(b.normal[3 * i + 1] * 4), raw(b.normal[3 * i + 2] * 4)};
  return object_256(v.paper, x, y, sheen_level(sheen_of(v, n)), b.shade[i]);
}

// A 3x3 tent (1 2 1 / 2 4 2 / 1 2 1) over the first pass's colours: the staircase of a
// silhouette becomes a soft edge one pixel either side, without a single field evaluation.
uint32_t smooth_edge(const View& v, const SurfaceBuffers& b, int x, int y) {
  int64_t r = 0, g = 0, bl = 0, weight = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int qx = x + dx, qy = y + dy;
      if (qx < 0 || qy < 0 || qx >= b.width || qy >= b.height) continue;
      const int w = (dx == 0 ? 2 : 1) * (dy == 0 ? 2 : 1);
      const Rgb c = first_pass_256(v, b, qx, qy);
      r += c.r * w;
      g += c.g * w;
      bl += c.b * w;
      weight += w;
    }
  }
  return pack_256({int32_t((r + weight / 2) / weight), int32_t((g + weight / 2) / weight),
                   int32_t((bl + weight / 2) / weight)}, x, y);
}

}  // namespace

bool antialias_rows(const Field& field, const Camera& camera, SurfaceBuffers& out, int row_begin, int row_end) {
  if (!buffers_fit(camera, out) || !out.with_normals || !out.with_background || out.row0 != 0 ||
      out.rows != out.height)
    return false;
  if (row_begin < 0) row_begin = 0;
  if (row_end > out.height) row_end = out.height;
  const View v = make_view(field, camera);
  if (!v.visible) return true;
  // Outside the box's screen rectangle every pixel is paper, so no edge can be there.
  const int y0 = row_begin > v.ry0 ? row_begin : v.ry0, y1 = row_end < v.ry1 ? row_end : v.ry1;
  for (int y = y0; y < y1; ++y)
    for (int x = v.rx0; x < v.rx1; ++x)
      if (is_edge(v, out, x, y)) out.background[size_t(y) * out.width + x] = smooth_edge(v, out, x, y);
  return true;
}

}  // namespace furrow
