// A fast integer square root shared by the volume module's fields (internal header).
//
// fixed.hpp's sqrt and length are exact to the last bit; a field evaluated tens of millions of
// times per frame needs something shorter. fast_sqrt is a table lookup and a linear step:
// relative error below 6e-7, deterministic, integer only. fast_sqrt_recip adds 1/sqrt (one
// Newton step) for fields that want a unit direction too.
#pragma once

#include <cstdint>

#include "device/fixed/fixed.hpp"

namespace furrow::volume_detail {

// 1/sqrt on [1/4, 1): 768 buckets of the top ten bits, in Q26, made with the exact integer root.
struct RsqrtTable {
  uint32_t v[768];
  constexpr RsqrtTable() : v{} {
    for (uint32_t b = 256; b < 1024; ++b) v[b - 256] = isqrt64((uint64_t(1) << 63) / (2 * b + 1));
  }
};
inline constexpr RsqrtTable rsqrt_table;

// sqrt on [1/4, 1) at the 769 bucket edges 1/4 + i / 1024, in Q32, made with the exact integer
// root: the chords between them are within 2.5e-7 of sqrt (relative 5e-7).
struct SqrtTable {
  uint32_t v[769];
  constexpr SqrtTable() : v{} {
    for (uint32_t i = 0; i <= 768; ++i) {
      // sqrt((i + 256) / 1024) * 2^32; the last edge (2^32) does not fit and is one unit short.
      const uint64_t r = i == 768 ? 0xffffffffu : isqrt64(uint64_t(i + 256) << 54);
      v[i] = r > 0xffffffffu ? 0xffffffffu : uint32_t(r);
    }
  }
};
inline constexpr SqrtTable sqrt_table;

// sqrt of a 64-bit integer, rounded, relative error below 6e-7: the mantissa's bucket in the
// table and a linear step inside it. A chain of a load and one multiply (a Newton step on
// 1/sqrt would be four multiplies deep), which matters because field evaluations wait on it.
inline uint64_t fast_sqrt(uint64_t v) {
  if (v == 0) return 0;
  const int sh = __builtin_clzll(v) & ~1;
  const uint64_t a = (v << sh) >> 32;  // [2^30, 2^32): a / 2^32 in [1/4, 1)
  const uint64_t i = (a >> 22) - 256, frac = a & ((uint64_t(1) << 22) - 1);
  const uint64_t lo = sqrt_table.v[i];
  const uint64_t s = lo + (((sqrt_table.v[i + 1] - lo) * frac) >> 22);  // Q32, sqrt(a / 2^32)
  // sqrt(v) = sqrt(a / 2^32) * 2^32 / 2^(sh / 2) = s / 2^(sh / 2)
  const int shift = sh / 2;
  if (shift == 0) return s;
  return (s + (uint64_t(1) << (shift - 1))) >> shift;
}

// sqrt(v) exactly as fast_sqrt gives it, and 1/sqrt(v) from the same Newton step: a field that
// needs both its distance and the unit direction (for its gradient) gets the direction with
// multiplies instead of a division. v > 0.
struct SqrtAndRecip {
  uint64_t root;  // == fast_sqrt(v)
  int64_t y;      // 1/sqrt(v) = y * 2^(half_shift - 62), y in (2^30, 2^31], within 2e-6 relative
  int half_shift;
  // c / sqrt(v) in Q16, rounded, for a component c of the vector whose squared length is v
  // (|c| <= sqrt(v) < 2^32, so |c * y| < 2^63).
  fx unit(int64_t c) const {
    const int down = 46 - half_shift;  // >= 15
    const int64_t p = c * y, half = int64_t(1) << (down - 1);
    const int64_t q = p >= 0 ? (p + half) >> down : -((-p + half) >> down);
    return fx::from_raw(int32_t(q > 65536 ? 65536 : (q < -65536 ? -65536 : q)));
  }
};
inline SqrtAndRecip fast_sqrt_recip(uint64_t v) {
  const int sh = __builtin_clzll(v) & ~1;
  const uint64_t a = (v << sh) >> 32;
  uint64_t y = uint64_t(rsqrt_table.v[(a >> 22) - 256]) << 4;
  const uint64_t ay2 = (a * ((y * y) >> 30)) >> 32;
  y = (y * (3 * (uint64_t(1) << 30) - ay2)) >> 31;
  return {fast_sqrt(v), int64_t(y), sh / 2};
}

// |(x, y, z)| for fx components, saturating; no intermediate overflow (sum of squares < 2^64).
inline fx fast_length(fx x, fx y, fx z) {
  const uint64_t s = uint64_t(int64_t(x.raw) * x.raw) + uint64_t(int64_t(y.raw) * y.raw) + uint64_t(int64_t(z.raw) * z.raw);
  const uint64_t r = fast_sqrt(s);
  return fx::from_raw(r > uint64_t(INT32_MAX) ? INT32_MAX : int32_t(r));
}

// v / |v| (the zero vector stays zero), one division for the three components.
inline vec3 fast_normalize(const vec3& v) {
  const uint64_t s = uint64_t(int64_t(v.x.raw) * v.x.raw) + uint64_t(int64_t(v.y.raw) * v.y.raw) +
                     uint64_t(int64_t(v.z.raw) * v.z.raw);
  const uint64_t len = fast_sqrt(s);  // raw units, < 2^32
  if (len == 0) return {};
  const int64_t inv = int64_t((uint64_t(1) << 48) / len);  // 2^48 / len: |c| * inv < 2^31 * 2^48
  auto scale = [inv](fx c) {
    const int64_t p = int64_t(c.raw) * inv;  // |c| <= len, so |p| <= 2^48
    return fx::from_raw(int32_t(p >= 0 ? (p + (int64_t(1) << 31)) >> 32 : -((-p + (int64_t(1) << 31)) >> 32)));
  };
  return {scale(v.x), scale(v.y), scale(v.z)};
}

}  // namespace furrow::volume_detail
