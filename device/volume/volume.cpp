#include "device/volume/volume.hpp"

#include "device/volume/fast_sqrt.hpp"

namespace furrow {

using volume_detail::fast_length;
using volume_detail::fast_sqrt_recip;

vec3 Field::gradient(const vec3& p) const {
  const fx h = gradient_step();
  const fx inv = fx::from_int(1) / (h * 2);
  return {(value({p.x + h, p.y, p.z}) - value({p.x - h, p.y, p.z})) * inv,
          (value({p.x, p.y + h, p.z}) - value({p.x, p.y - h, p.z})) * inv,
          (value({p.x, p.y, p.z + h}) - value({p.x, p.y, p.z - h})) * inv};
}

fx Field::value_gradient(const vec3& p, vec3& g) const {
  g = gradient(p);
  return value(p);
}

// ---------------------------------------------------------------------------------------------
// Voxel grids

namespace {

int64_t lerp_raw(int64_t a, int64_t b, int64_t t) {
  const int64_t d = (b - a) * t;  // t in [0, 2^16]
  return a + (d >= 0 ? (d + (1 << 15)) >> 16 : -((-d + (1 << 15)) >> 16));
}

int64_t abs64(int64_t v) { return v < 0 ? -v : v; }

}  // namespace

// Where a point falls: the cell, the position inside it, and how far outside the grid it is.
struct VoxelGrid::Local {
  uint32_t i[3];
  int64_t t[3];       // Q16 position inside the cell, [0, 2^16]
  int64_t out[3];     // raw offset from the grid box (0 inside along that axis)
};

VoxelGrid::VoxelGrid(uint32_t nx, uint32_t ny, uint32_t nz, vec3 origin, fx cell, fx fill)
    : nx_(nx), ny_(ny), nz_(nz), origin_(origin), cell_(cell) {
  const int64_t c = cell.raw > 0 ? cell.raw : 1;
  inv_cell_ = uint64_t(((int64_t(1) << 47) + c - 1) / c);
  samples_.assign(size_t(nx) * ny * nz, fill);
}

bool VoxelGrid::locate_cell(const vec3& p, Local& l) const {
  if (nx_ < 2 || ny_ < 2 || nz_ < 2) return false;
  const int32_t pc[3] = {p.x.raw, p.y.raw, p.z.raw};
  const int32_t oc[3] = {origin_.x.raw, origin_.y.raw, origin_.z.raw};
  const uint32_t n[3] = {nx_, ny_, nz_};
  for (int a = 0; a < 3; ++a) {
    const int64_t extent = int64_t(n[a] - 1) * cell_.raw;
    const int64_t d = int64_t(pc[a]) - oc[a];
    const int64_t dc = d < 0 ? 0 : (d > extent ? extent : d);
    l.out[a] = d - dc;
    // dc < 2^31 and inv_cell_ * cell.raw < 2^47 + cell.raw, so the product stays below 2^58
    // and the ceiling makes exact node positions land exactly on their node.
    const int64_t u = int64_t((uint64_t(dc) * inv_cell_) >> 31);
    int64_t i = u >> 16;
    int64_t t = u & 0xffff;
    if (i >= int64_t(n[a] - 1)) { i = n[a] - 2; t = 1 << 16; }
    l.i[a] = uint32_t(i);
    l.t[a] = t;
  }
  return true;
}

int64_t VoxelGrid::interpolate(const std::vector<fx>& samples, const Local& l) const {
  const size_t sx = 1, sy = nx_, sz = size_t(nx_) * ny_;
  const fx* s = &samples[index(l.i[0], l.i[1], l.i[2])];
  const int64_t c00 = lerp_raw(s[0].raw, s[sx].raw, l.t[0]);
  const int64_t c10 = lerp_raw(s[sy].raw, s[sy + sx].raw, l.t[0]);
  const int64_t c01 = lerp_raw(s[sz].raw, s[sz + sx].raw, l.t[0]);
  const int64_t c11 = lerp_raw(s[sz + sy].raw, s[sz + sy + sx].raw, l.t[0]);
  const int64_t c0 = lerp_raw(c00, c10, l.t[1]);
  const int64_t c1 = lerp_raw(c01, c11, l.t[1]);
  return lerp_raw(c0, c1, l.t[2]);
}

const std::vector<fx>& VoxelGrid::deciding(const Local& l) const {
  return !band_.empty() && interpolate(band_, l) > interpolate(samples_, l) ? band_ : samples_;
}

fx VoxelGrid::value(const vec3& p) const {
  Local l;
  if (!locate_cell(p, l)) return fx::max();
  int64_t v = interpolate(samples_, l);
  if (!band_.empty()) {
    const int64_t b = interpolate(band_, l);
    if (b > v) v = b;
  }
  const fx inside = fx::saturate(v);
  if (l.out[0] == 0 && l.out[1] == 0 && l.out[2] == 0) return inside;
  return inside + fast_length(fx::saturate(l.out[0]), fx::saturate(l.out[1]), fx::saturate(l.out[2]));
}

vec3 VoxelGrid::interpolant_gradient(const std::vector<fx>& samples, const Local& l) const {
  const size_t st[3] = {1, nx_, size_t(nx_) * ny_};
  const fx* s = &samples[index(l.i[0], l.i[1], l.i[2])];
  fx g[3];
  for (int a = 0; a < 3; ++a) {
    if (l.out[a] != 0) { g[a] = fx{}; continue; }
    // Difference along axis a, bilinearly blended over the other two axes.
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    auto diff = [&](size_t off) { return int64_t(s[off + st[a]].raw) - s[off].raw; };
    const int64_t d00 = diff(0), d10 = diff(st[b]), d01 = diff(st[c]), d11 = diff(st[b] + st[c]);
    const int64_t d = lerp_raw(lerp_raw(d00, d10, l.t[b]), lerp_raw(d01, d11, l.t[b]), l.t[c]);
    g[a] = fx::ratio(d, cell_.raw);
  }
  return {g[0], g[1], g[2]};
}

vec3 VoxelGrid::gradient(const vec3& p) const {
  Local l;
  if (!locate_cell(p, l)) return {};
  vec3 grad = interpolant_gradient(deciding(l), l);
  if (l.out[0] != 0 || l.out[1] != 0 || l.out[2] != 0) {
    grad += normalize(vec3{fx::saturate(l.out[0]), fx::saturate(l.out[1]), fx::saturate(l.out[2])});
  }
  return grad;
}

vec3 VoxelGrid::node_gradient(const std::vector<fx>& samples, const Local& l) const {
  const uint32_t n[3] = {nx_, ny_, nz_};
  const size_t st[3] = {1, nx_, size_t(nx_) * ny_};
  fx g[3];
  for (int a = 0; a < 3; ++a) {
    // Difference over two cells at each corner node (a one-sided one doubled on a face).
    int64_t d[2][2][2];
    for (int ck = 0; ck < 2; ++ck)
      for (int cj = 0; cj < 2; ++cj)
        for (int ci = 0; ci < 2; ++ci) {
          const uint32_t node[3] = {l.i[0] + uint32_t(ci), l.i[1] + uint32_t(cj), l.i[2] + uint32_t(ck)};
          const size_t at = index(node[0], node[1], node[2]);
          const bool has_lo = node[a] > 0, has_hi = node[a] + 1 < n[a];
          const int64_t hi = samples[has_hi ? at + st[a] : at].raw;
          const int64_t lo = samples[has_lo ? at - st[a] : at].raw;
          d[ck][cj][ci] = (has_lo && has_hi) ? hi - lo : 2 * (hi - lo);
        }
    const int64_t x00 = lerp_raw(d[0][0][0], d[0][0][1], l.t[0]), x10 = lerp_raw(d[0][1][0], d[0][1][1], l.t[0]);
    const int64_t x01 = lerp_raw(d[1][0][0], d[1][0][1], l.t[0]), x11 = lerp_raw(d[1][1][0], d[1][1][1], l.t[0]);
    const int64_t blended = lerp_raw(lerp_raw(x00, x10, l.t[1]), lerp_raw(x01, x11, l.t[1]), l.t[2]);
    g[a] = fx::ratio(blended, int64_t(cell_.raw) * 2);
  }
  return {g[0], g[1], g[2]};
}

vec3 VoxelGrid::shading_gradient(const vec3& p) const {
  Local l;
  if (!locate_cell(p, l) || l.out[0] != 0 || l.out[1] != 0 || l.out[2] != 0) return gradient(p);
  return node_gradient(deciding(l), l);
}

Box VoxelGrid::bounds() const {
  const auto far = [this](fx o, uint32_t n) { return fx::saturate(int64_t(o.raw) + int64_t(n > 0 ? n - 1 : 0) * cell_.raw); };
  return {origin_, {far(origin_.x, nx_), far(origin_.y, ny_), far(origin_.z, nz_)}};
}

// Largest |difference| along each axis over the four parallel edges of the cell at `base`:
// that bounds the interpolant's gradient component everywhere in the cell.
fx VoxelGrid::cell_slope(const std::vector<fx>& s, size_t base) const {
  const size_t st[3] = {1, nx_, size_t(nx_) * ny_};
  fx g[3];
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    int64_t m = 0;
    for (int jb = 0; jb < 2; ++jb)
      for (int jc = 0; jc < 2; ++jc) {
        const size_t off = base + jb * st[b] + jc * st[c];
        const int64_t d = abs64(int64_t(s[off + st[a]].raw) - s[off].raw);
        if (d > m) m = d;
      }
    g[a] = fx::ratio(m, cell_.raw);
  }
  return length(vec3{g[0], g[1], g[2]});
}

// The same for the face square at `base` spanned by axes b and c: its two tangential components.
fx VoxelGrid::face_slope(const std::vector<fx>& s, size_t base, int b, int c) const {
  const size_t st[3] = {1, nx_, size_t(nx_) * ny_};
  auto edge_max = [&](int along, int across) {
    int64_t m = 0;
    for (int j = 0; j < 2; ++j) {
      const size_t off = base + j * st[across];
      const int64_t d = abs64(int64_t(s[off + st[along]].raw) - s[off].raw);
      if (d > m) m = d;
    }
    return fx::ratio(m, cell_.raw);
  };
  return length(vec3{edge_max(b, c), edge_max(c, b), fx{}});
}

void VoxelGrid::update_lipschitz() {
  if (nx_ < 2 || ny_ < 2 || nz_ < 2) { lipschitz_ = fx::from_int(1); return; }
  const size_t st[3] = {1, nx_, size_t(nx_) * ny_};
  const uint32_t n[3] = {nx_, ny_, nz_};
  const bool banded = !band_.empty();
  // A cell whose eight node values are all negative is solid throughout (each interpolant is a
  // convex blend of its nodes): a marcher stops before it ever steps there, so its slopes do not
  // count. That leaves out the kinks of a distance field's medial axis deep inside scanned
  // objects. With a band, where one set of samples is the larger at all eight nodes it is the
  // larger throughout the cell, and only its slopes count.
  fx inner{}, face{};
  for (uint32_t k = 0; k + 1 < nz_; ++k) {
    for (uint32_t j = 0; j + 1 < ny_; ++j) {
      for (uint32_t i = 0; i + 1 < nx_; ++i) {
        const size_t base = index(i, j, k);
        bool solid = true, field_decides = true, band_decides = banded;
        for (int c = 0; c < 8; ++c) {
          const size_t at = base + ((c & 1) ? st[0] : 0) + ((c & 2) ? st[1] : 0) + ((c & 4) ? st[2] : 0);
          const bool band_larger = banded && band_[at] > samples_[at];
          solid = solid && (band_larger ? band_[at] : samples_[at]).raw < 0;
          field_decides = field_decides && !band_larger;
          band_decides = band_decides && band_larger;
        }
        if (solid) continue;
        if (!band_decides) inner = fmax(inner, cell_slope(samples_, base));
        if (banded && !field_decides) inner = fmax(inner, cell_slope(band_, base));
      }
    }
  }
  // Faces: the two tangential components on each of the six boundary planes.
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (uint32_t side = 0; side < 2; ++side) {
      const uint32_t ia = side == 0 ? 0 : n[a] - 1;
      for (uint32_t jc = 0; jc + 1 < n[c]; ++jc) {
        for (uint32_t jb = 0; jb + 1 < n[b]; ++jb) {
          uint32_t idx[3];
          idx[a] = ia; idx[b] = jb; idx[c] = jc;
          const size_t base = index(idx[0], idx[1], idx[2]);
          face = fmax(face, face_slope(samples_, base, b, c));
          if (banded) face = fmax(face, face_slope(band_, base, b, c));
        }
      }
    }
  }
  const fx outside = length(vec3{fx::from_int(1), face, fx{}});
  const fx l = fmax(inner, outside);
  // Trilinear rounding adds a fraction of an ulp per step; a small relative margin covers it.
  lipschitz_ = l + l / 512 + fx::from_raw(2);
}

// ---------------------------------------------------------------------------------------------
// Analytic objects

fx Sphere::value(const vec3& p) const {
  const vec3 d = p - c_;
  return fast_length(d.x, d.y, d.z) - r_;
}

namespace {
int64_t sq(fx v) { return int64_t(v.raw) * v.raw; }
fx saturated_root(uint64_t root) { return fx::from_raw(root > uint64_t(INT32_MAX) ? INT32_MAX : int32_t(root)); }
}  // namespace

// The distance and the unit direction share one square root and its reciprocal.
fx Sphere::value_gradient(const vec3& p, vec3& g) const {
  const vec3 d = p - c_;
  const uint64_t s = uint64_t(sq(d.x)) + uint64_t(sq(d.y)) + uint64_t(sq(d.z));
  if (s == 0) {
    g = {};
    return -r_;
  }
  const auto sr = fast_sqrt_recip(s);
  g = {sr.unit(d.x.raw), sr.unit(d.y.raw), sr.unit(d.z.raw)};
  return saturated_root(sr.root) - r_;
}

Box Sphere::bounds() const {
  const vec3 r{r_, r_, r_};
  return {c_ - r, c_ + r};
}

fx Torus::value(const vec3& p) const {
  const vec3 d = p - c_;
  const fx ring = fast_length(d.x, fx{}, d.z) - R_;
  return fast_length(ring, d.y, fx{}) - r_;
}

fx Torus::value_gradient(const vec3& p, vec3& g) const {
  const vec3 d = p - c_;
  const uint64_t s_ring = uint64_t(sq(d.x)) + uint64_t(sq(d.z));
  vec3 radial{fx::from_int(1), fx{}, fx{}};  // on the axis: any direction
  fx ring = -R_;
  if (s_ring != 0) {
    const auto sr = fast_sqrt_recip(s_ring);
    radial = {sr.unit(d.x.raw), fx{}, sr.unit(d.z.raw)};
    ring = saturated_root(sr.root) - R_;
  }
  const uint64_t s_tube = uint64_t(sq(ring)) + uint64_t(sq(d.y));
  if (s_tube == 0) {  // on the core circle: point outwards
    g = radial;
    return -r_;
  }
  const auto st = fast_sqrt_recip(s_tube);
  const fx across = st.unit(ring.raw);
  g = {radial.x * across, st.unit(d.y.raw), radial.z * across};
  return saturated_root(st.root) - r_;
}

Box Torus::bounds() const {
  const fx o = R_ + r_;
  return {c_ - vec3{o, r_, o}, c_ + vec3{o, r_, o}};
}

fx RoundBox::value(const vec3& p) const {
  const vec3 d = p - c_;
  const vec3 q{fabs(d.x) - h_.x + r_, fabs(d.y) - h_.y + r_, fabs(d.z) - h_.z + r_};
  const vec3 outside{fmax(q.x, fx{}), fmax(q.y, fx{}), fmax(q.z, fx{})};
  const fx inside = fmin(fmax(q.x, fmax(q.y, q.z)), fx{});
  return fast_length(outside.x, outside.y, outside.z) + inside - r_;
}

fx RoundBox::value_gradient(const vec3& p, vec3& g) const {
  const vec3 d = p - c_;
  const vec3 q{fabs(d.x) - h_.x + r_, fabs(d.y) - h_.y + r_, fabs(d.z) - h_.z + r_};
  const vec3 outside{fmax(q.x, fx{}), fmax(q.y, fx{}), fmax(q.z, fx{})};
  const fx inside = fmin(fmax(q.x, fmax(q.y, q.z)), fx{});
  const uint64_t s = uint64_t(sq(outside.x)) + uint64_t(sq(outside.y)) + uint64_t(sq(outside.z));
  fx dist{};
  if (s != 0) {
    const auto sr = fast_sqrt_recip(s);
    g = {sr.unit(outside.x.raw), sr.unit(outside.y.raw), sr.unit(outside.z.raw)};
    dist = saturated_root(sr.root);
  } else if (q.x >= q.y && q.x >= q.z) {
    g = {fx::from_int(1), fx{}, fx{}};
  } else if (q.y >= q.z) {
    g = {fx{}, fx::from_int(1), fx{}};
  } else {
    g = {fx{}, fx{}, fx::from_int(1)};
  }
  g = {d.x.raw < 0 ? -g.x : g.x, d.y.raw < 0 ? -g.y : g.y, d.z.raw < 0 ? -g.z : g.z};
  return dist + inside - r_;
}

fx Csg::value(const vec3& p) const {
  const fx a = a_.value(p);
  const fx b = b_.value(p);
  switch (op_) {
    case CsgOp::unite: return fmin(a, b);
    case CsgOp::intersect: return fmax(a, b);
    default: return fmax(a, -b);
  }
}

// Both operands' values and gradients in one pass each: the nested objects are walked once,
// not once for the values and again down the deciding branch.
fx Csg::value_gradient(const vec3& p, vec3& g) const {
  vec3 ga, gb;
  const fx a = a_.value_gradient(p, ga);
  const fx b = b_.value_gradient(p, gb);
  switch (op_) {
    case CsgOp::unite:
      g = a <= b ? ga : gb;
      return fmin(a, b);
    case CsgOp::intersect:
      g = a >= b ? ga : gb;
      return fmax(a, b);
    default:
      g = a >= -b ? ga : -gb;
      return fmax(a, -b);
  }
}

Box Csg::bounds() const {
  const Box a = a_.bounds(), b = b_.bounds();
  switch (op_) {
    case CsgOp::unite:
      return {{fmin(a.lo.x, b.lo.x), fmin(a.lo.y, b.lo.y), fmin(a.lo.z, b.lo.z)},
              {fmax(a.hi.x, b.hi.x), fmax(a.hi.y, b.hi.y), fmax(a.hi.z, b.hi.z)}};
    case CsgOp::intersect:
      return {{fmax(a.lo.x, b.lo.x), fmax(a.lo.y, b.lo.y), fmax(a.lo.z, b.lo.z)},
              {fmin(a.hi.x, b.hi.x), fmin(a.hi.y, b.hi.y), fmin(a.hi.z, b.hi.z)}};
    default: return a;
  }
}

// ---------------------------------------------------------------------------------------------
// Builtin models. Constant-initialized namespace-scope objects (every constructor is constexpr),
// so they are ready before any code runs, whatever the order of static initialization.

namespace {

constexpr fx r(int64_t n, int64_t d) { return fx::ratio(n, d); }

constinit const Sphere builtin_sphere({}, r(85, 100));
constinit const Torus builtin_torus({}, r(62, 100), r(26, 100));

// A dice-like body (rounded box intersected with a sphere), a groove cut around its waist by a
// torus, and a ball set on its top face: each CSG operation is visible from the default view.
constinit const RoundBox csg_box({}, {r(62, 100), r(62, 100), r(62, 100)}, r(6, 100));
constinit const Sphere csg_ball({}, r(84, 100));
constinit const Csg csg_body(CsgOp::intersect, csg_box, csg_ball);
constinit const Torus csg_groove({}, r(70, 100), r(14, 100));
constinit const Csg csg_cut(CsgOp::subtract, csg_body, csg_groove);
constinit const Sphere csg_cap({fx{}, r(62, 100), fx{}}, r(30, 100));
constinit const Csg builtin_csg(CsgOp::unite, csg_cut, csg_cap);

constinit const Seashell builtin_seashell;

const char* const model_names[] = {"seashell", "sphere", "torus", "csg", nullptr};

bool same(const char* a, const char* b) {
  while (*a != '\0' && *a == *b) { ++a; ++b; }
  return *a == *b;
}

}  // namespace

const Field* builtin_model(const char* name) {
  if (name == nullptr) return nullptr;
  if (same(name, "seashell")) return &builtin_seashell;
  if (same(name, "sphere")) return &builtin_sphere;
  if (same(name, "torus")) return &builtin_torus;
  if (same(name, "csg")) return &builtin_csg;
  return nullptr;
}

const char* const* builtin_model_names() { return model_names; }

}  // namespace furrow
