#include "device/fixed/fixed.hpp"

namespace furrow {
namespace {

constexpr int64_t q30_one = int64_t(1) << 30;
constexpr int64_t q30_ln2 = 744261118;
constexpr int64_t q30_log2e = 1549082005;
// pi/2 * 2^30 split into an integer part and 32 more bits, so range reduction of large angles
// keeps the error of the reduced angle below 2^-30.
constexpr int64_t half_pi_hi = 1686629713;
constexpr int64_t half_pi_lo = 280256794;

constexpr int64_t mul30(int64_t a, int64_t b) { return (a * b) >> 30; }

constexpr fx q30_to_fx(int64_t v) {
  return fx::saturate(v >= 0 ? (v + (1 << 13)) >> 14 : -((-v + (1 << 13)) >> 14));
}

// sin and cos of x in Q30, |x| <= pi/4: Taylor terms through x^9 and x^10 leave < 2^-29.
int64_t sin_kernel(int64_t x) {
  const int64_t x2 = mul30(x, x);
  int64_t p = 2959;
  p = -213044 + mul30(p, x2);
  p = 8947849 + mul30(p, x2);
  p = -178956971 + mul30(p, x2);
  p = q30_one + mul30(p, x2);
  return mul30(p, x);
}
int64_t cos_kernel(int64_t x) {
  const int64_t x2 = mul30(x, x);
  int64_t p = -296;
  p = 26631 + mul30(p, x2);
  p = -1491308 + mul30(p, x2);
  p = 44739243 + mul30(p, x2);
  p = -536870912 + mul30(p, x2);
  return q30_one + mul30(p, x2);
}

// Splits an angle into a quadrant and a remainder in [-pi/4, pi/4] (Q30).
void reduce_angle(fx a, int& quadrant, int64_t& rem) {
  const int64_t a30 = int64_t(a.raw) * (1 << 14);
  const int64_t k = a30 >= 0 ? (a30 + half_pi_hi / 2) / half_pi_hi : -((-a30 + half_pi_hi / 2) / half_pi_hi);
  rem = a30 - k * half_pi_hi - ((k * half_pi_lo) >> 32);
  quadrant = int(k & 3);
}

// atan(2^-i) in Q30.
constexpr int64_t atan_table[8] = {843314857, 497837829, 263043837, 133525159,
                                   67021687,  33543516,  16775851,  8388437};

int highest_bit(uint64_t v) { return 63 - __builtin_clzll(v); }

}  // namespace

fx sqrt(fx a) {
  if (a.raw <= 0) return fx{};
  const uint64_t v = uint64_t(a.raw) << 16;
  uint64_t r = isqrt64(v);
  if (v - r * r > r) ++r;  // round to nearest: (r + 1/2)^2 = r^2 + r + 1/4
  return fx::from_raw(int32_t(r));
}

fx rsqrt(fx a) {
  if (a.raw <= 0) return fx::max();
  // Normalise to [2^60, 2^62) by an even shift so the integer root keeps 30 significant bits.
  const int shift = (60 - highest_bit(uint64_t(a.raw))) & ~1;
  const uint64_t s = isqrt64(uint64_t(a.raw) << shift);
  // result = 2^24 / sqrt(raw) = 2^(24 + shift/2) / s
  const int e = 24 + shift / 2;
  if (e >= 62) return fx::max();
  const uint64_t num = uint64_t(1) << e;
  return fx::saturate(int64_t((num + s / 2) / s));
}

void sincos(fx a, fx& s, fx& c) {
  int q;
  int64_t r;
  reduce_angle(a, q, r);
  const int64_t sr = sin_kernel(r), cr = cos_kernel(r);
  switch (q) {
    case 0: s = q30_to_fx(sr); c = q30_to_fx(cr); break;
    case 1: s = q30_to_fx(cr); c = q30_to_fx(-sr); break;
    case 2: s = q30_to_fx(-sr); c = q30_to_fx(-cr); break;
    default: s = q30_to_fx(-cr); c = q30_to_fx(sr); break;
  }
}

fx sin(fx a) {
  fx s, c;
  sincos(a, s, c);
  return s;
}

fx cos(fx a) {
  fx s, c;
  sincos(a, s, c);
  return c;
}

fx atan2(fx fy, fx fx_) {
  int64_t x = fx_.raw, y = fy.raw;
  if (x == 0 && y == 0) return fx{};
  int64_t angle = 0;
  // Rotate into the right half-plane, where CORDIC converges.
  if (x < 0) {
    if (y >= 0) {
      const int64_t t = x; x = y; y = -t; angle = q30_half_pi;
    } else {
      const int64_t t = x; x = -y; y = t; angle = -q30_half_pi;
    }
  }
  // Scale so the larger component is 2^36: after the CORDIC gain (1.65) x stays below 2^38, and
  // the residual y (under x * 2^-7) can be shifted up by 30 bits for the final division.
  const uint64_t m = uint64_t(x > (y < 0 ? -y : y) ? x : (y < 0 ? -y : y));
  const int64_t scale = int64_t(1) << (36 - highest_bit(m));
  x *= scale;
  y *= scale;
  // Eight branchless CORDIC rotations (the direction is data-dependent, so branches would
  // mispredict half the time) leave a residual angle below 2^-7 ...
  for (int i = 0; i < 8; ++i) {
    const int64_t s = y >> 63;  // 0 when y >= 0, -1 when y < 0: rotate by -sign(y) atan(2^-i)
    const int64_t xs = x >> i, ys = y >> i;
    x += (ys ^ s) - s;
    y -= (xs ^ s) - s;
    angle += (atan_table[i] ^ s) - s;
  }
  // ... where atan(t) = t - t^3/3 to 2^-35, t = y / x rounded in Q30.
  const int64_t num = y * q30_one;
  const int64_t t = (num + (y < 0 ? -x / 2 : x / 2)) / x;
  angle += t - mul30(mul30(t, t), t) / 3;
  return q30_to_fx(angle);
}

fx exp(fx a) {
  const int64_t u = (int64_t(a.raw) * q30_log2e) >> 16;  // a * log2(e), Q30
  const int64_t n = u >> 30;                             // floor
  const int64_t f = u - (n << 30);                       // [0, 1) in Q30
  if (n > 15) return fx::max();
  if (n < -48) return fx{};
  const int64_t g = mul30(f, q30_ln2);  // 2^f = e^g, g in [0, ln 2)
  int64_t p = 2959;  // 1/9!
  p = 26631 + mul30(p, g);
  p = 213044 + mul30(p, g);
  p = 1491308 + mul30(p, g);
  p = 8947849 + mul30(p, g);
  p = 44739243 + mul30(p, g);
  p = 178956971 + mul30(p, g);
  p = 536870912 + mul30(p, g);
  p = q30_one + mul30(p, g);
  p = q30_one + mul30(p, g);  // e^g in [1, 2), Q30
  const int64_t sh = n - 14;  // raw = p * 2^(n - 14)
  if (sh >= 0) return fx::saturate(sh > 31 ? INT64_MAX : p << sh);
  const int64_t rs = -sh;
  if (rs >= 62) return fx{};
  return fx::saturate((p + (int64_t(1) << (rs - 1))) >> rs);
}

fx log(fx a) {
  if (a.raw <= 0) return fx::min();
  const int hb = highest_bit(uint64_t(a.raw));
  const int64_t m = int64_t(a.raw) << (30 - hb);  // mantissa in [1, 2), Q30 (hb <= 30)
  const int64_t e = hb - 16;
  // ln m = 2 atanh(s), s = (m - 1) / (m + 1) in [0, 1/3)
  const int64_t s = ((m - q30_one) << 30) / (m + q30_one);
  const int64_t s2 = mul30(s, s);
  int64_t p = 97612893;  // 1/11
  p = 119304647 + mul30(p, s2);
  p = 153391689 + mul30(p, s2);
  p = 214748365 + mul30(p, s2);
  p = 357913941 + mul30(p, s2);
  p = q30_one + mul30(p, s2);
  const int64_t ln_m = 2 * mul30(p, s);
  return q30_to_fx(e * q30_ln2 + ln_m);
}

namespace {
// Components shifted so the largest magnitude is in [2^29, 2^30): squares then sum below 2^62.
int prescale(const vec3& a, int64_t& x, int64_t& y, int64_t& z) {
  x = a.x.raw; y = a.y.raw; z = a.z.raw;
  uint64_t m = uint64_t(x < 0 ? -x : x);
  const uint64_t my = uint64_t(y < 0 ? -y : y), mz = uint64_t(z < 0 ? -z : z);
  if (my > m) m = my;
  if (mz > m) m = mz;
  if (m == 0) return 0;
  const int shift = 29 - highest_bit(m);
  if (shift >= 0) { x <<= shift; y <<= shift; z <<= shift; }
  else { x >>= -shift; y >>= -shift; z >>= -shift; }
  return shift;
}
}  // namespace

// Correctly rounded. Large components are squared unscaled: three squares of up to 2^62 sum
// below 2^64 in unsigned arithmetic, so no low bits are dropped. Small ones are scaled up by 2^s
// for precision; then floor(sqrt) followed by one rounding shift equals the rounded root (the
// discarded fraction of the floor cannot carry across a multiple of 2^s).
fx length(const vec3& a) {
  const auto magnitude = [](int32_t c) { return c < 0 ? 0 - uint64_t(c) : uint64_t(c); };
  uint64_t x = magnitude(a.x.raw), y = magnitude(a.y.raw), z = magnitude(a.z.raw);
  uint64_t m = x > y ? x : y;
  if (z > m) m = z;
  if (m == 0) return fx{};
  const int shift = 29 - highest_bit(m);
  if (shift <= 0) {
    const uint64_t sum = x * x + y * y + z * z;
    uint64_t r = isqrt64(sum);
    if (sum - r * r > r) ++r;  // (r + 1/2)^2 = r^2 + r + 1/4
    return fx::saturate(int64_t(r));
  }
  x <<= shift; y <<= shift; z <<= shift;
  const uint64_t r = isqrt64(x * x + y * y + z * z);
  return fx::saturate(int64_t((r + (uint64_t(1) << (shift - 1))) >> shift));
}

vec3 normalize(const vec3& a) {
  int64_t x, y, z;
  prescale(a, x, y, z);
  const uint64_t sum = uint64_t(x * x + y * y + z * z);
  if (sum == 0) return vec3{};
  const int64_t len = int64_t(isqrt64(sum));
  auto div = [len](int64_t c) {
    const int64_t n = c * fx::one_raw;
    return fx::from_raw(int32_t(n >= 0 ? (n + len / 2) / len : -((-n + len / 2) / len)));
  };
  return {div(x), div(y), div(z)};
}

}  // namespace furrow
