// The procedural seashell and the value noise that roughens it.
//
// Geometry. In the half-plane through the shell's axis at angle phi (measured in turns), the
// tube's cross-sections are circles whose centres lie on one straight line through the apex:
// centre (R, H R) in (distance from the axis, depth below the apex), radius T R, for the
// radii R_k = R_max * lambda^(phi + k - tau_max), k an integer, phi + k <= tau_max. The field is
// the distance to the nearest of these circles, so it is exact in that half-plane and only
// slightly stretched across it (the tube's pitch), which the Lipschitz bound absorbs.
//
// Finding the nearest circle in closed form: along the centre line the distance to a circle of
// radius r is convex in r, with its minimum at r* = s + K e (s the point's position along the
// line, e its distance from it). So the nearest circle of the geometric family is one of the two
// radii that bracket r*; a coarse log2 suffices to find them because the bracket only has to be
// right away from the midpoint between radii, where both candidates are evaluated anyway.
//
// Around that: ribs modulate the tube radius with the angle (their depth fades towards the
// axis), a spindle-shaped columella fills the axis (where the half-plane construction has no
// single answer), the tube ends in a sphere at the aperture, and a hollow tube of radius
// T_in R is cut out of the last turn so the aperture opens into the body whorl.
#include "device/volume/fast_sqrt.hpp"
#include "device/volume/volume.hpp"

namespace furrow {
namespace {

using volume_detail::fast_sqrt;

constexpr int64_t q30 = int64_t(1) << 30;
constexpr int64_t q32 = int64_t(1) << 32;

constexpr int highest_bit(uint64_t v) { return 63 - __builtin_clzll(v); }

// ---------------------------------------------------------------------------------------------
// Fast integer kernels. Each trades the last bits of fixed.hpp's accuracy for speed; the errors
// stated are far below one Q16 ulp of the field.

// Polynomial kernels (Q30, Horner), used at compile time to fill the tables below.

// atan(t) / (2 pi) for t in [0, 1] (Q30 both): degree 6 in t^2, error below 7e-8 turns.
constexpr int64_t atan_turns_poly(int64_t t) {
  const int64_t u = (t * t) >> 30;
  int64_t p = 1307037;
  p = -6213682 + ((p * u) >> 30);
  p = 14205589 + ((p * u) >> 30);
  p = -22981232 + ((p * u) >> 30);
  p = 33959592 + ((p * u) >> 30);
  p = -56950691 + ((p * u) >> 30);
  p = 170891187 + ((p * u) >> 30);
  return (t * p) >> 30;
}

// 2^-f for f in [0, 1] (Q30 both): degree 5, error below 6e-8.
constexpr int64_t exp2_neg_poly(int64_t f) {
  int64_t p = -1016701;
  p = 9888282 + ((p * f) >> 30);
  p = -59375904 + ((p * f) >> 30);
  p = 257890191 + ((p * f) >> 30);
  p = -744256774 + ((p * f) >> 30);
  p = 1073741764 + ((p * f) >> 30);
  return p;
}

// sin(2 pi u) for u in [-1/8, 1/8] turn, v = 8 u in Q30: degree 3 in v^2, error below 3e-9.
constexpr int64_t sin_turns_poly(int64_t v) {
  const int64_t w = (v * v) >> 30;
  int64_t ps = -38606;
  ps = 2673624 + ((ps * w) >> 30);
  ps = -86699750 + ((ps * w) >> 30);
  ps = 843314854 + ((ps * w) >> 30);
  return (ps * v) >> 30;
}
// cos(2 pi u) likewise: error below 3e-8.
constexpr int64_t cos_turns_poly(int64_t v) {
  const int64_t w = (v * v) >> 30;
  int64_t pc = -342392;
  pc = 17018712 + ((pc * w) >> 30);
  pc = -331168019 + ((pc * w) >> 30);
  return 1073741794 + ((pc * w) >> 30);
}

// Tables with linear interpolation: one multiply at run time instead of a chain of five, the
// interpolation error (below 5e-6 relative) far under an ulp of the field where they are used.
struct Tables {
  int32_t atan[258];  // atan(i / 256) / (2 pi), Q30; the last entry repeats so i + 1 is valid
  int32_t exp2[257];  // 2^(-i / 256), Q30
  int32_t sine[258];  // sin(2 pi i / 1024): a quarter turn, Q30
  constexpr Tables() : atan{}, exp2{}, sine{} {
    for (int i = 0; i <= 256; ++i) atan[i] = int32_t(atan_turns_poly(int64_t(i) << 22));
    atan[257] = atan[256];
    for (int i = 0; i <= 256; ++i) exp2[i] = int32_t(exp2_neg_poly(int64_t(i) << 22));
    for (int i = 0; i <= 256; ++i) {
      // sin(2 pi i / 1024) = sin of a quarter turn times i / 256: fold into [-1/8, 1/8].
      const int64_t v = int64_t(i) << 23;  // 8 * i / 1024 turns, Q30: [0, 2]
      sine[i] = int32_t(i <= 128 ? sin_turns_poly(v) : cos_turns_poly((int64_t(2) << 30) - v));
    }
    sine[257] = sine[256];
  }
};
constexpr Tables tables;

// Angle of (x, y) in turns, Q32 in [0, 2^32): 0 along +x, a quarter turn along +y. Octant
// reduction, then the table: error below 2e-7 turns (1.2e-6 rad).
uint32_t turns_atan2(int64_t y, int64_t x) {
  const int64_t ax = x < 0 ? -x : x, ay = y < 0 ? -y : y;
  if (ax == 0 && ay == 0) return 0;
  const bool steep = ay > ax;
  const int64_t num = steep ? ax : ay, den = steep ? ay : ax;
  const int64_t t = (num << 30) / den;  // Q30 in [0, 1]
  const int64_t i = t >> 22, frac = t & ((int64_t(1) << 22) - 1);
  int64_t a = tables.atan[i] + (((tables.atan[i + 1] - tables.atan[i]) * frac) >> 22);  // Q30 turns
  if (steep) a = (q30 >> 2) - a;
  if (x < 0) a = (q30 >> 1) - a;
  if (y < 0) a = q30 - a;
  return uint32_t(uint64_t(a) << 2);
}

// log2 of a positive Q16 value, Q30. Error below 0.008: only used to pick a bracket.
int64_t coarse_log2_q16(int64_t v) {
  const int hb = highest_bit(uint64_t(v));
  const int64_t m = hb >= 30 ? v >> (hb - 30) : v << (30 - hb);  // [2^30, 2^31)
  const int64_t d = m - q30;
  // log2(1 + d) ~ d (1 + c (1 - d)): exact at both ends, so it is continuous across octaves.
  const int64_t poly = d + ((((d * (q30 - d)) >> 30) * 372588413) >> 30);
  return int64_t(hb - 16) * q30 + poly;
}

// 2^-w for w >= 0 in Q32, result Q30. Error below 1e-6 relative.
constexpr int64_t exp2_neg(int64_t w) {
  const int64_t n = w >> 32;
  if (n >= 31) return 0;
  const int64_t f = w & (q32 - 1);
  const int64_t i = f >> 24, frac = f & 0xffffff;
  const int64_t p = tables.exp2[i] + (((tables.exp2[i + 1] - tables.exp2[i]) * frac) >> 24);
  return p >> n;
}

// sin(2 pi a / 2^32) in Q30 for a quarter-turn offset r in [0, 2^30].
constexpr int64_t quarter_sine(uint32_t r) {
  const uint32_t i = r >> 22, frac = r & ((1u << 22) - 1);
  return tables.sine[i] + ((int64_t(tables.sine[i + 1] - tables.sine[i]) * frac) >> 22);
}

// cos and sin of an angle in turns (Q32), results Q30. Error below 5e-6.
constexpr void turns_sincos(uint32_t a, int64_t& s, int64_t& c) {
  const uint32_t quadrant = a >> 30, r = a & ((1u << 30) - 1);
  const int64_t sr = quarter_sine(r), cr = quarter_sine((1u << 30) - r);
  switch (quadrant) {
    case 0: s = sr; c = cr; break;
    case 1: s = cr; c = -sr; break;
    case 2: s = -sr; c = -cr; break;
    default: s = -cr; c = sr; break;
  }
}

// cos alone (the value needs no sine): the same result as turns_sincos's c.
constexpr int64_t turns_cos(uint32_t a) {
  const uint32_t quadrant = a >> 30, r = a & ((1u << 30) - 1);
  const int64_t q = quarter_sine((quadrant & 1) ? r : (1u << 30) - r);
  return (quadrant == 1 || quadrant == 2) ? -q : q;
}

// Q16 helpers on int64 raw values.
constexpr int64_t mul16(int64_t a, int64_t b) { return (a * b) >> 16; }
constexpr int64_t clamp64(int64_t v, int64_t lo, int64_t hi) { return v < lo ? lo : (v > hi ? hi : v); }

// ---------------------------------------------------------------------------------------------
// Value noise

// Hash of a lattice point (i A ^ j B ^ k C, then an integer mixer) to a value in [-1, 1).
// One multiply is enough here: the three products already scatter the lattice coordinates.
constexpr int32_t mix_lattice(uint32_t h) {
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  return int32_t(h >> 15) - 65536;  // [-1, 1) in Q16
}

// The lattice repeats every noise_period cells: its values are tabulated for cells -8 .. 7 on
// each axis (which hold the whole shell: its box spans cells -5 .. 5 at 5 cells per unit), so a
// corner costs a load instead of a hash.
constexpr int noise_period = 16;
struct LatticeTable {
  int32_t v[noise_period * noise_period * noise_period];  // index x + 16 y + 256 z, cell = index - 8
  constexpr LatticeTable() : v{} {
    for (int k = 0; k < noise_period; ++k)
      for (int j = 0; j < noise_period; ++j)
        for (int i = 0; i < noise_period; ++i)
          v[i + noise_period * (j + noise_period * k)] =
              mix_lattice(uint32_t(i - 8) * 0x8da6b343u ^ uint32_t(j - 8) * 0xd8163841u ^ uint32_t(k - 8) * 0xcb1ab31fu);
  }
};
constexpr LatticeTable lattice_table;

struct NoiseCell {
  int64_t s[3];   // smoothstep weights, Q16
  int64_t ds[3];  // their derivatives, Q16 (only with the gradient)
  int64_t v[8];   // corner values, index x + 2y + 4z
};

// `raw` is the point in lattice units, Q16 (any int64: the table wraps).
template <bool WithGradient>
inline void noise_cell(const int64_t raw[3], NoiseCell& c) {
  int32_t lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const int32_t idx = int32_t(raw[a] >> 16);
    const int64_t f = raw[a] & 0xffff;
    c.s[a] = (f * f >> 16) * (3 * 65536 - 2 * f) >> 16;
    if constexpr (WithGradient) c.ds[a] = (6 * f * (65536 - f)) >> 16;
    lo[a] = (idx + 8) & (noise_period - 1);
    hi[a] = (idx + 9) & (noise_period - 1);
  }
  const int32_t* t = lattice_table.v;
  const int32_t y0 = lo[1] * noise_period, y1 = hi[1] * noise_period;
  const int32_t z0 = lo[2] * noise_period * noise_period, z1 = hi[2] * noise_period * noise_period;
  c.v[0] = t[lo[0] + y0 + z0]; c.v[1] = t[hi[0] + y0 + z0];
  c.v[2] = t[lo[0] + y1 + z0]; c.v[3] = t[hi[0] + y1 + z0];
  c.v[4] = t[lo[0] + y0 + z1]; c.v[5] = t[hi[0] + y0 + z1];
  c.v[6] = t[lo[0] + y1 + z1]; c.v[7] = t[hi[0] + y1 + z1];
}

inline int64_t lerp16(int64_t a, int64_t b, int64_t t) { return a + (((b - a) * t) >> 16); }

inline int64_t noise_value(const NoiseCell& c) {
  const int64_t x00 = lerp16(c.v[0], c.v[1], c.s[0]), x10 = lerp16(c.v[2], c.v[3], c.s[0]);
  const int64_t x01 = lerp16(c.v[4], c.v[5], c.s[0]), x11 = lerp16(c.v[6], c.v[7], c.s[0]);
  return lerp16(lerp16(x00, x10, c.s[1]), lerp16(x01, x11, c.s[1]), c.s[2]);
}

// Q16 gradient in lattice units.
void noise_grad(const NoiseCell& c, int64_t g[3]) {
  const int64_t* v = c.v;
  const int64_t gx = lerp16(lerp16(v[1] - v[0], v[3] - v[2], c.s[1]), lerp16(v[5] - v[4], v[7] - v[6], c.s[1]), c.s[2]);
  const int64_t gy = lerp16(lerp16(v[2] - v[0], v[3] - v[1], c.s[0]), lerp16(v[6] - v[4], v[7] - v[5], c.s[0]), c.s[2]);
  const int64_t gz = lerp16(lerp16(v[4] - v[0], v[5] - v[1], c.s[0]), lerp16(v[6] - v[2], v[7] - v[3], c.s[0]), c.s[1]);
  g[0] = mul16(gx, c.ds[0]);
  g[1] = mul16(gy, c.ds[1]);
  g[2] = mul16(gz, c.ds[2]);
}

// ---------------------------------------------------------------------------------------------
// Shell constants (world units; Q16 raw unless marked). The derived ones are written out with
// the formula that produced them.

constexpr int64_t raw(int64_t n, int64_t d) { return fx::ratio(n, d).raw; }

constexpr int64_t axis_x = raw(-63, 1000), axis_z = raw(113, 1000);  // axis: centres the box
constexpr int64_t y_apex = raw(75, 100);
constexpr int64_t r_max = raw(65, 100);         // centre radius at the aperture
constexpr int64_t slope_h = raw(17, 10);        // depth of a centre below the apex per unit radius
constexpr int64_t tube_t = raw(62, 100);        // tube radius per unit centre radius
constexpr int64_t cavity_t = raw(46, 100);      // hollow of the last turn, same units
constexpr int64_t inv_1_h2 = raw(25706941, 100000000);  // 1 / (1 + H^2)
constexpr int64_t inv_c = raw(50702013, 100000000);     // 1 / sqrt(1 + H^2)
constexpr int64_t k_outer = raw(16789421, 100000000);   // T / (c sqrt(c^2 - T^2)), c^2 = 1 + H^2
constexpr int64_t log2_lambda_q30 = 821986675;          // log2(1.7)
constexpr int64_t inv_log2_lambda_q30 = 1402603643;     // 1 / log2(1.7)
constexpr int64_t lambda_q30 = 1825361101;              // 1.7
constexpr int64_t log2_r_max_q30 = -667318063;          // log2(0.65)
constexpr int64_t b_per_radian = raw(8445211, 100000000);  // ln(1.7) / (2 pi): dR/dphi = b R
// The aperture at 330 degrees opens towards the default view (yaw 30); 12 tau_max is whole, so
// the ribs end on a crest.
constexpr int64_t tau_max_q32 = q32 * 11 / 12;
// Cavity: the last turn from tau_max - 0.45 to tau_max + 0.3 (ending outside the shell).
constexpr int64_t cavity_lo_q32 = tau_max_q32 - q32 * 45 / 100;
constexpr int64_t cavity_hi_q32 = tau_max_q32 + q32 * 30 / 100;
constexpr int64_t cavity_max_radius = raw(3506, 10000);  // T_in * R(cavity_hi)
constexpr int64_t cavity_r_lo = raw(5119, 10000), cavity_r_hi = raw(7622, 10000);  // R(cavity_lo), R(cavity_hi)
constexpr int64_t line_scale = raw(19723083, 10000000);  // sqrt(1 + H^2): line length per unit R
// Ribs: 12 per turn, 3.5% of the tube radius.
constexpr uint32_t rib_count = 12;
constexpr int64_t rib_depth = raw(62 * 35, 100 * 1000);  // T * 0.035
constexpr int64_t end_t = raw(6417, 10000);                // T (1 + 0.035): ribs at tau_max
// Columella: upper cone from the apex (radius 0.25 per unit depth), lower cone to the base.
constexpr int64_t col_up_slope = raw(25, 100);
constexpr int64_t col_up_norm = raw(97014250, 100000000);  // 1 / sqrt(1 + 0.25^2)
constexpr int64_t col_tip_depth = raw(1508, 1000);         // R_max (H + T)
constexpr int64_t col_dn_slope = raw(12903226, 10000000);  // 0.8 R_max / (T R_max)
constexpr int64_t col_dn_norm = raw(61257167, 100000000);  // 1 / sqrt(1 + slope^2)
// Far from the shell the field is evaluated at the nearest point of this box: projection is
// 1-Lipschitz, so the bound still holds, and no product below can overflow.
constexpr int64_t coord_limit = int64_t(64) << 16;

// Centre of the tube's cross-section at turn tau (Q32 turns, any range), shell coordinates.
struct Centre {
  int64_t x, y, z;  // y is the depth below the apex
  int64_t radius;   // centre radius R
};

constexpr int64_t radius_at(int64_t tau_q32) {
  // R = R_max 2^(-(tau_max - tau) log2 lambda), tau <= tau_max + 1
  const int64_t u = tau_max_q32 - tau_q32;
  if (u >= 0) return (r_max * exp2_neg(((u >> 8) * log2_lambda_q30) >> 22)) >> 30;
  // Beyond the aperture (only the cavity reaches there, by less than a turn).
  const int64_t up = (((-u) >> 8) * log2_lambda_q30) >> 22;  // < 1 in Q32
  return (((r_max * exp2_neg(q32 - up)) >> 30) * 2);
}

constexpr Centre centre_at(int64_t tau_q32) {
  Centre c{};
  c.radius = radius_at(tau_q32);
  int64_t s = 0, co = 0;
  turns_sincos(uint32_t(uint64_t(tau_q32)), s, co);
  c.x = (c.radius * co) >> 30;
  c.z = (c.radius * s) >> 30;
  c.y = mul16(slope_h, c.radius);
  return c;
}

constexpr Centre outer_end = centre_at(tau_max_q32);
constexpr Centre cavity_start = centre_at(cavity_lo_q32);
constexpr Centre cavity_end = centre_at(cavity_hi_q32);

// The piece of the field that decides its value, kept so the gradient can follow it.
enum class Piece : uint8_t { disc, outer_sphere, column_up, column_down, cavity_disc, cavity_sphere };

struct Active {
  Piece piece = Piece::column_up;
  int64_t radius = 0;     // disc: centre radius R
  bool rib_full = false;  // disc: rib depth uses R (not rho)
  int64_t dist = 0;       // disc or sphere: distance to the centre
  const Centre* sphere = nullptr;
};

}  // namespace

fx value_noise(const vec3& p) {
  const int64_t raw[3] = {p.x.raw, p.y.raw, p.z.raw};
  NoiseCell c;
  noise_cell<false>(raw, c);
  return fx::from_raw(int32_t(noise_value(c)));
}

vec3 value_noise_gradient(const vec3& p) {
  const int64_t raw[3] = {p.x.raw, p.y.raw, p.z.raw};
  NoiseCell c;
  noise_cell<true>(raw, c);
  int64_t g[3];
  noise_grad(c, g);
  return {fx::from_raw(int32_t(g[0])), fx::from_raw(int32_t(g[1])), fx::from_raw(int32_t(g[2]))};
}

Box Seashell::bounds() const {
  // Measured extent of the noise-free solid (dense sampling, see tests/test_volume.cpp) plus the
  // noise amplitude and a margin of 0.02.
  const fx m = noise_ + fx::ratio(2, 100);
  return {{fx::ratio(-915, 1000) - m, fx::ratio(-771, 1000) - m, fx::ratio(-862, 1000) - m},
          {fx::ratio(915, 1000) + m, fx::ratio(730, 1000) + m, fx::ratio(863, 1000) + m}};
}

template <bool WithGradient>
fx Seashell::evaluate(const vec3& p, vec3* gradient) const {
  // Shell coordinates: axis vertical through (axis_x, axis_z), depth v measured down from the apex.
  const int64_t qx = clamp64(int64_t(p.x.raw) - axis_x, -coord_limit, coord_limit);
  const int64_t qz = clamp64(int64_t(p.z.raw) - axis_z, -coord_limit, coord_limit);
  const int64_t v = clamp64(y_apex - p.y.raw, -coord_limit, coord_limit);
  const int64_t rho = int64_t(fast_sqrt(uint64_t(qx * qx + qz * qz)));
  const uint32_t phi = turns_atan2(qz, qx);

  int64_t rib_s = 0, rib_c;
  if constexpr (WithGradient) turns_sincos(phi * rib_count, rib_s, rib_c);
  else rib_c = turns_cos(phi * rib_count);
  const int64_t rib = (rib_depth * rib_c) >> 30;

  // Outer tube: bracket the optimal radius r* = s + K e, then the two family members around it.
  const int64_t hv_rho = rho + mul16(slope_h, v);
  const int64_t s_line = mul16(hv_rho, inv_1_h2);
  const int64_t hrho_v = mul16(slope_h, rho) - v;
  const int64_t e_line = mul16(hrho_v < 0 ? -hrho_v : hrho_v, inv_c);
  int64_t r_star = s_line + mul16(k_outer, e_line);
  if (r_star < 16) r_star = 16;
  // (log2 r* - log2 R_max) / log2 lambda in Q32 turns; pre-shifted so the product fits.
  const int64_t kappa = ((((coarse_log2_q16(r_star) - log2_r_max_q30) >> 4) * inv_log2_lambda_q30) >> 24) + tau_max_q32 - phi;
  const int64_t k_bracket = kappa >> 32;
  const int64_t k_last = (tau_max_q32 - int64_t(phi)) >> 32;  // last whorl in this half-plane

  Active act;
  int64_t best = INT64_MAX;
  auto try_disc = [&](int64_t radius) {
    const int64_t dr = rho - radius, dv = v - mul16(slope_h, radius);
    const bool full = radius <= rho;
    const int64_t thickness = mul16(tube_t, radius) + mul16(rib, full ? radius : rho);
    // The distance is at least the larger offset, less the root's error (below 6e-7 of it
    // plus rounding): when even that is no nearer than the best so far, the root cannot
    // change the result.
    const int64_t adr = dr < 0 ? -dr : dr, adv = dv < 0 ? -dv : dv;
    const int64_t offset = adr > adv ? adr : adv;
    if (offset - (offset >> 17) - 2 - thickness >= best) return;
    const int64_t dist = int64_t(fast_sqrt(uint64_t(dr * dr + dv * dv)));
    const int64_t f = dist - thickness;
    if (f < best) {
      best = f;
      if constexpr (WithGradient) { act.piece = Piece::disc; act.radius = radius; act.rib_full = full; act.dist = dist; }
    }
  };
  {
    const int64_t k0 = k_bracket < k_last ? k_bracket : k_last;
    const int64_t r0 = radius_at(int64_t(phi) + k0 * q32);
    try_disc(r0);
    if (k0 < k_last) try_disc((r0 * lambda_q30) >> 30);
  }
  // The sphere closing the tube at the aperture; skipped when it cannot be nearer.
  {
    const int64_t dx = qx - outer_end.x, dy = v - outer_end.y, dz = qz - outer_end.z;
    const uint64_t d2 = uint64_t(dx * dx + dy * dy + dz * dz);
    const int64_t reach = best + mul16(end_t, outer_end.radius);
    if (reach > 0 && d2 < uint64_t(reach) * uint64_t(reach)) {
      const int64_t f = int64_t(fast_sqrt(d2)) - mul16(end_t, outer_end.radius);
      if (f < best) {
        best = f;
        if constexpr (WithGradient) { act.piece = Piece::outer_sphere; act.sphere = &outer_end; act.dist = f + mul16(end_t, outer_end.radius); }
      }
    }
  }
  // Columella: a spindle of two cones along the axis, united with the tube.
  {
    const int64_t up = mul16(rho - mul16(col_up_slope, v), col_up_norm);
    const int64_t down = mul16(rho - mul16(col_dn_slope, col_tip_depth - v), col_dn_norm);
    const int64_t col = up > down ? up : down;
    if (col < best) {
      best = col;
      if constexpr (WithGradient) act.piece = up > down ? Piece::column_up : Piece::column_down;
    }
  }
  // The hollow of the last turn, subtracted: value max(best, -cavity). Its discs and end
  // spheres are centred on the centre line between radii R(cavity_lo) and R(cavity_hi), so the
  // distance in the half-plane to that stretch of line bounds how deep into the hollow a point
  // can be; most points are ruled out by it.
  const int64_t along = s_line < cavity_r_lo ? cavity_r_lo - s_line : (s_line > cavity_r_hi ? s_line - cavity_r_hi : 0);
  const int64_t off_line = mul16(along, line_scale) > e_line ? mul16(along, line_scale) : e_line;
  if (cavity_max_radius - off_line > best) {
    const int64_t k = (cavity_hi_q32 - int64_t(phi)) >> 32;  // the turn whose angle is phi, up to cavity_hi
    const int64_t tau = int64_t(phi) + k * q32;
    if (tau >= cavity_lo_q32 && tau <= cavity_hi_q32) {
      const int64_t radius = radius_at(tau);
      const int64_t dr = rho - radius, dv = v - mul16(slope_h, radius);
      // The distance is at least the larger offset: often enough to see the hollow is far.
      const int64_t adr = dr < 0 ? -dr : dr, adv = dv < 0 ? -dv : dv;
      const int64_t depth = mul16(cavity_t, radius);
      const int64_t dist = depth - (adr > adv ? adr : adv) <= best ? depth - best : int64_t(fast_sqrt(uint64_t(dr * dr + dv * dv)));
      const int64_t neg = depth - dist;
      if (neg > best) {
        best = neg;
        if constexpr (WithGradient) { act.piece = Piece::cavity_disc; act.radius = radius; act.dist = dist; }
      }
    }
    for (const Centre* c : {&cavity_start, &cavity_end}) {
      const int64_t reach = mul16(cavity_t, c->radius) - best;
      if (reach <= 0) continue;
      const int64_t dx = qx - c->x, dy = v - c->y, dz = qz - c->z;
      const uint64_t d2 = uint64_t(dx * dx + dy * dy + dz * dz);
      if (d2 >= uint64_t(reach) * uint64_t(reach)) continue;
      const int64_t dist = int64_t(fast_sqrt(d2));
      const int64_t neg = mul16(cavity_t, c->radius) - dist;
      if (neg > best) {
        best = neg;
        if constexpr (WithGradient) { act.piece = Piece::cavity_sphere; act.sphere = c; act.dist = dist; }
      }
    }
  }

  NoiseCell cell;
  if (noise_.raw != 0) {
    // p * noise_frequency in Q16 lattice units (below 2^34 in magnitude: the cell index fits, and
    // the table wraps, so only the cell matters).
    const int64_t lattice[3] = {int64_t(p.x.raw) * noise_frequency, int64_t(p.y.raw) * noise_frequency,
                                int64_t(p.z.raw) * noise_frequency};
    noise_cell<WithGradient>(lattice, cell);
    best += mul16(noise_value(cell), noise_.raw);
  }

  if constexpr (WithGradient) {
    // Gradient in the local frame: along rho (away from the axis), along phi (per unit length)
    // and along depth v; then to world axes. y = y_apex - v, so d/dy = -d/dv.
    int64_t g_rho = 0, g_phi = 0, g_v = 0;
    int64_t gx = 0, gy = 0, gz = 0;  // direct world components (spheres)
    auto disc_grad = [&](int64_t radius, int64_t dist, int64_t t, bool ribs, bool full) {
      const int64_t dr = rho - radius, dv = v - mul16(slope_h, radius);
      const int64_t dR = mul16(b_per_radian, radius);  // dR/dphi
      if (dist <= 0) dist = 1;
      int64_t dphi = -(((dr + mul16(slope_h, dv)) * dR) / dist) - mul16(t, dR);
      g_rho = (dr << 16) / dist;
      g_v = (dv << 16) / dist;
      if (ribs) {
        const int64_t drib = -((rib_depth * rib_s) >> 30) * int64_t(rib_count);  // d rib / dphi
        if (full) {
          dphi -= mul16(drib, radius) + mul16(rib, dR);
        } else {
          dphi -= mul16(drib, rho);
          g_rho -= rib;
        }
      }
      g_phi = rho > 0 ? (dphi << 16) / rho : 0;
    };
    switch (act.piece) {
      case Piece::disc: disc_grad(act.radius, act.dist, tube_t, true, act.rib_full); break;
      case Piece::cavity_disc:
        disc_grad(act.radius, act.dist, cavity_t, false, false);
        g_rho = -g_rho; g_phi = -g_phi; g_v = -g_v;
        break;
      case Piece::column_up: g_rho = col_up_norm; g_v = -mul16(col_up_slope, col_up_norm); break;
      case Piece::column_down: g_rho = col_dn_norm; g_v = mul16(col_dn_slope, col_dn_norm); break;
      case Piece::outer_sphere:
      case Piece::cavity_sphere: {
        const Centre* c = act.sphere;
        const int64_t dist = act.dist > 0 ? act.dist : 1;
        const int64_t sign = act.piece == Piece::outer_sphere ? 1 : -1;
        gx = sign * ((qx - c->x) << 16) / dist;
        gy = -sign * ((v - c->y) << 16) / dist;
        gz = sign * ((qz - c->z) << 16) / dist;
        break;
      }
    }
    if (g_rho != 0 || g_phi != 0 || g_v != 0) {
      int64_t er_x = 65536, er_z = 0;
      if (rho > 0) { er_x = (qx << 16) / rho; er_z = (qz << 16) / rho; }
      gx += mul16(g_rho, er_x) - mul16(g_phi, er_z);
      gz += mul16(g_rho, er_z) + mul16(g_phi, er_x);
      gy += -g_v;
    }
    if (noise_.raw != 0) {
      int64_t g[3];
      noise_grad(cell, g);
      const int64_t scale = int64_t(noise_.raw) * noise_frequency;
      gx += mul16(g[0], scale); gy += mul16(g[1], scale); gz += mul16(g[2], scale);
    }
    *gradient = {fx::saturate(gx), fx::saturate(gy), fx::saturate(gz)};
  }
  return fx::saturate(best);
}

fx Seashell::value(const vec3& p) const { return evaluate<false>(p, nullptr); }

fx Seashell::value_gradient(const vec3& p, vec3& g) const { return evaluate<true>(p, &g); }

}  // namespace furrow
