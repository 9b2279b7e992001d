// Fixed-point numbers for the portable core.
//
// The core is built without floating-point registers, so every quantity the renderer, the
// locator and the ink raster touch is an integer. `fx` is Q16.16 in an int32: world units are
// scaled so an object fits in a box a few units wide, which leaves 15 integer bits of headroom
// and a resolution of 1/65536 (500 times finer than one cell of a 128^3 voxel grid).
//
// Overflow is defined: +, -, * and / saturate to [fx::min(), fx::max()] instead of wrapping,
// and division by zero gives the saturated value with the sign of the dividend (0/0 gives 0).
// The math functions document their worst-case error in units of the last place (ulp = 2^-16),
// measured against a double reference by tests/test_fixed.cpp.
#pragma once

#include <compare>
#include <concepts>
#include <cstdint>

namespace furrow {

struct fx {
  static constexpr int frac_bits = 16;
  static constexpr int32_t one_raw = 1 << frac_bits;

  int32_t raw = 0;

  constexpr fx() = default;
  static constexpr fx from_raw(int32_t r) { fx v; v.raw = r; return v; }
  static constexpr fx from_int(int32_t i) { return saturate(int64_t(i) * one_raw); }
  // n / d as the nearest fixed value, for constants written as ratios (no float literals here).
  // Defined for every int64 pair: magnitudes are taken unsigned, and a numerator too large to be
  // scaled by 2^16 in 64 bits is divided in two steps (integer part, then 16 fraction bits).
  static constexpr fx ratio(int64_t n, int64_t d) {
    if (d == 0) return n == 0 ? fx{} : (n > 0 ? max() : min());
    const bool neg = (n < 0) != (d < 0);
    const uint64_t un = n < 0 ? 0 - uint64_t(n) : uint64_t(n);
    const uint64_t ud = d < 0 ? 0 - uint64_t(d) : uint64_t(d);
    uint64_t q;
    if (un < (uint64_t(1) << 47)) {
      q = (un * one_raw + ud / 2) / ud;
    } else {
      q = un / ud;
      if (q > uint64_t(INT32_MAX >> frac_bits)) return neg ? min() : max();
      uint64_t rem = un % ud;
      for (int i = 0; i < frac_bits; ++i) {
        const bool bit = rem >= ud - rem;  // 2 rem >= ud without overflow
        rem = bit ? rem - (ud - rem) : rem * 2;
        q = q * 2 + (bit ? 1 : 0);
      }
      if (rem >= ud - rem) ++q;  // round half away from zero, as the short path does
    }
    const int64_t mag = q > uint64_t(INT32_MAX) ? int64_t(INT32_MAX) : int64_t(q);
    return from_raw(int32_t(neg ? -mag : mag));
  }
  static constexpr fx max() { return from_raw(INT32_MAX); }
  static constexpr fx min() { return from_raw(-INT32_MAX); }  // symmetric, so -min() is max()
  static constexpr fx saturate(int64_t r) {
    return from_raw(r > INT32_MAX ? INT32_MAX : (r < -INT32_MAX ? -INT32_MAX : int32_t(r)));
  }

  // Host edges only (the command line, SVG and printed figures): conversions to and from
  // floating point. They are templates, so the core, built without floating-point registers,
  // never instantiates them; the nearest value is taken, saturating, NaN giving 0.
  template <std::floating_point F>
  static constexpr fx from_floating(F v) {
    if (!(v == v)) return fx{};
    const F scaled = v * F(one_raw);
    if (scaled >= F(INT32_MAX)) return max();
    if (scaled <= -F(INT32_MAX)) return min();
    return from_raw(int32_t(scaled < 0 ? scaled - F(0.5) : scaled + F(0.5)));
  }
  template <std::floating_point F>
  explicit constexpr operator F() const { return F(raw) / F(one_raw); }

  constexpr int32_t to_int_floor() const { return raw >> frac_bits; }
  constexpr int32_t to_int_round() const { return int32_t((int64_t(raw) + (one_raw / 2)) >> frac_bits); }

  friend constexpr fx operator+(fx a, fx b) { return saturate(int64_t(a.raw) + b.raw); }
  friend constexpr fx operator-(fx a, fx b) { return saturate(int64_t(a.raw) - b.raw); }
  friend constexpr fx operator-(fx a) { return saturate(-int64_t(a.raw)); }
  // Rounds to nearest (ties away from zero), so the error is at most half an ulp.
  friend constexpr fx operator*(fx a, fx b) {
    const int64_t p = int64_t(a.raw) * b.raw;
    const int64_t half = int64_t(1) << (frac_bits - 1);
    return saturate(p >= 0 ? (p + half) >> frac_bits : -((-p + half) >> frac_bits));
  }
  // Rounds to nearest; error at most half an ulp.
  friend constexpr fx operator/(fx a, fx b) { return ratio(a.raw, b.raw); }
  friend constexpr fx operator*(fx a, int32_t k) { return saturate(int64_t(a.raw) * k); }
  friend constexpr fx operator*(int32_t k, fx a) { return saturate(int64_t(a.raw) * k); }
  friend constexpr fx operator/(fx a, int32_t k) { return ratio(a.raw, int64_t(k) * one_raw); }
  constexpr fx& operator+=(fx b) { return *this = *this + b; }
  constexpr fx& operator-=(fx b) { return *this = *this - b; }
  constexpr fx& operator*=(fx b) { return *this = *this * b; }
  constexpr fx& operator/=(fx b) { return *this = *this / b; }

  friend constexpr bool operator==(fx a, fx b) { return a.raw == b.raw; }
  friend constexpr auto operator<=>(fx a, fx b) { return a.raw <=> b.raw; }
};

constexpr fx operator""_fx(unsigned long long i) { return fx::from_int(int32_t(i)); }

constexpr fx fabs(fx a) { return a.raw < 0 ? -a : a; }
constexpr fx fmin(fx a, fx b) { return a.raw < b.raw ? a : b; }
constexpr fx fmax(fx a, fx b) { return a.raw > b.raw ? a : b; }
constexpr fx clamp(fx v, fx lo, fx hi) { return fmin(fmax(v, lo), hi); }
// a + (b - a) * t with t in [0, 1]
constexpr fx lerp(fx a, fx b, fx t) { return a + (b - a) * t; }

// The same for integers, as std::min, std::max and std::clamp give them: the core leaves out
// <algorithm>, whose inline float functions keep the 32-bit ARM hard-float compiler from
// banning the FPU registers (-mgeneral-regs-only).
template <typename T>
constexpr T imin(T a, T b) { return b < a ? b : a; }
template <typename T>
constexpr T imax(T a, T b) { return a < b ? b : a; }
template <typename T>
constexpr T iclamp(T v, T lo, T hi) { return v < lo ? lo : (hi < v ? hi : v); }

// Q2.30 constants, the precision the trigonometric kernels work in.
inline constexpr int64_t q30_pi = 3373259426;        // pi * 2^30
inline constexpr int64_t q30_half_pi = 1686629713;   // pi/2 * 2^30
inline constexpr int64_t q30_two_pi = 6746518852;    // 2 pi * 2^30
inline constexpr fx fx_pi = fx::from_raw(205887);     // pi * 2^16
inline constexpr fx fx_half_pi = fx::from_raw(102944);
inline constexpr fx fx_two_pi = fx::from_raw(411775);

// Integer square roots, exact floor.
// Bit by bit: slow (about 30 unpredictable branches) but needs nothing; seeds the fast one.
constexpr uint32_t isqrt64_bitwise(uint64_t v) {
  uint64_t r = 0;
  uint64_t bit = uint64_t(1) << 62;
  while (bit > v) bit >>= 2;
  while (bit != 0) {
    if (v >= r + bit) {
      v -= r + bit;
      r = (r >> 1) + bit;
    } else {
      r >>= 1;
    }
    bit >>= 2;
  }
  return uint32_t(r);
}
// sqrt(m * 2^56 + 2^55) >> 16 for m in [64, 256): an 8-bit-accurate start for Newton.
struct IsqrtSeeds {
  uint16_t v[192];
  constexpr IsqrtSeeds() : v{} {
    for (int i = 0; i < 192; ++i)
      v[i] = uint16_t(isqrt64_bitwise((uint64_t(i + 64) << 56) | (uint64_t(1) << 55)) >> 16);
  }
};
inline constexpr IsqrtSeeds isqrt_seeds{};
// Same result as isqrt64_bitwise, about 25 times faster: every length, normalize and sphere
// or torus evaluation goes through here. Normalises v to [2^62, 2^64) by an even shift, takes
// an 8-bit seed from the table, two Newton steps (8 -> 16 -> 32 bits), then a +-1 correction.
constexpr uint32_t isqrt64(uint64_t v) {
  if (v == 0) return 0;
  const int shift = __builtin_clzll(v) & ~1;
  const uint64_t n = v << shift;
  uint64_t r = uint64_t(isqrt_seeds.v[(n >> 56) - 64]) << 16;
  r = (r + n / r) >> 1;
  r = (r + n / r) >> 1;
  if (r > 0xffffffffu) r = 0xffffffffu;
  if (r * r > n) {
    --r;
  } else if (r < 0xffffffffu && (r + 1) * (r + 1) <= n) {
    ++r;
  }
  return uint32_t(r >> (shift / 2));
}

// The high 64 bits of the 128-bit product a * b, exact, from 32-bit halves: 32-bit targets have
// no 128-bit integer type, and the result must be the same on every machine.
constexpr uint64_t mul_high_u64(uint64_t a, uint64_t b) {
  const uint64_t a_lo = uint32_t(a), a_hi = a >> 32, b_lo = uint32_t(b), b_hi = b >> 32;
  const uint64_t lo_lo = a_lo * b_lo, hi_lo = a_hi * b_lo, lo_hi = a_lo * b_hi;
  // At most (2^32 - 1)^2 + 2 (2^32 - 1) = 2^64 - 1: the middle column cannot overflow.
  const uint64_t middle = (lo_lo >> 32) + uint32_t(hi_lo) + lo_hi;
  return a_hi * b_hi + (hi_lo >> 32) + (middle >> 32);
}

// sqrt of a non-negative value; negative input gives 0. Correctly rounded (<= 0.5 ulp).
fx sqrt(fx a);
// 1/sqrt(a); a <= 0 gives fx::max(). Every a > 0 has a representable result (at most 256).
// Error: at most 0.5005 ulp.
fx rsqrt(fx a);
// Any angle in radians. Error: at most 0.501 ulp.
fx sin(fx a);
fx cos(fx a);
void sincos(fx a, fx& s, fx& c);
// Angle of (x, y) in (-pi, pi]; atan2(0, 0) = 0. Error: at most 0.501 ulp.
fx atan2(fx y, fx x);
// e^a, saturating: a >= ln 2^15 (10.39721) gives fx::max(), a < ln 2^-17 (-11.78350) gives 0.
// Error: at most 0.501 ulp for results below 1; above, 0.5 ulp plus 2^-27 relative (<= 1 ulp up
// to 2048, about 8 ulp next to 32767).
fx exp(fx a);
// Natural log for a > 0; a <= 0 gives fx::min(). Error: at most 0.508 ulp.
fx log(fx a);

struct vec3 {
  fx x, y, z;
  friend constexpr vec3 operator+(const vec3& a, const vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  friend constexpr vec3 operator-(const vec3& a, const vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  friend constexpr vec3 operator-(const vec3& a) { return {-a.x, -a.y, -a.z}; }
  friend constexpr vec3 operator*(const vec3& a, fx s) { return {a.x * s, a.y * s, a.z * s}; }
  friend constexpr vec3 operator*(fx s, const vec3& a) { return a * s; }
  friend constexpr bool operator==(const vec3& a, const vec3& b) = default;
  constexpr vec3& operator+=(const vec3& b) { return *this = *this + b; }
  constexpr vec3& operator-=(const vec3& b) { return *this = *this - b; }
};

constexpr fx saturate_shift(int64_t sum) {
  const int64_t half = int64_t(1) << (fx::frac_bits - 1);
  return fx::saturate(sum >= 0 ? (sum + half) >> fx::frac_bits : -((-sum + half) >> fx::frac_bits));
}
// Accumulated in 64 bits and rounded once, so a dot product loses at most half an ulp. Three
// products of up to 2^62 can pass the int64 range; such a sum is far outside the fx range, so an
// overflowing addition saturates with its sign (both addends then share it).
constexpr fx dot(const vec3& a, const vec3& b) {
  int64_t sum = int64_t(a.x.raw) * b.x.raw;
  const int64_t py = int64_t(a.y.raw) * b.y.raw, pz = int64_t(a.z.raw) * b.z.raw;
  if (__builtin_add_overflow(sum, py, &sum)) return py > 0 ? fx::max() : fx::min();
  if (__builtin_add_overflow(sum, pz, &sum)) return pz > 0 ? fx::max() : fx::min();
  return saturate_shift(sum);
}
constexpr vec3 cross(const vec3& a, const vec3& b) {
  return {saturate_shift(int64_t(a.y.raw) * b.z.raw - int64_t(a.z.raw) * b.y.raw),
          saturate_shift(int64_t(a.z.raw) * b.x.raw - int64_t(a.x.raw) * b.z.raw),
          saturate_shift(int64_t(a.x.raw) * b.y.raw - int64_t(a.y.raw) * b.x.raw)};
}
// Euclidean length without intermediate overflow for any components; correctly rounded, saturating.
fx length(const vec3& a);
// a / |a|; the zero vector stays zero. Error: at most 0.501 ulp per component.
vec3 normalize(const vec3& a);

}  // namespace furrow
