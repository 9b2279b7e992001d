// A fast integer square root shared by the volume module's fields (internal header).
//
// fixed.hpp's sqrt and length are exact to the last bit but walk the bits one by one; a field
// evaluated tens of millions of times per frame needs something shorter. This one is a table
// lookup and one Newton step: relative error below 1.5e-6, deterministic, integer only.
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

// sqrt of a 64-bit integer, rounded, relative error below 1.5e-6 (a table good to 1e-3, then
// one Newton step on 1/sqrt): a fraction of a Q16 ulp for distances up to several units.
inline uint64_t fast_sqrt(uint64_t v) {
  if (v == 0) return 0;
  const int sh = __builtin_clzll(v) & ~1;
  const uint64_t a = (v << sh) >> 32;                          // [2^30, 2^32): a / 2^32 in [1/4, 1)
  uint64_t y = uint64_t(rsqrt_table.v[(a >> 22) - 256]) << 4;  // Q30, 1/sqrt(a / 2^32)
  const uint64_t ay2 = (a * ((y * y) >> 30)) >> 32;            // Q30, close to 1
  y = (y * (3 * (uint64_t(1) << 30) - ay2)) >> 31;
  const uint64_t s = (a * y) >> 32;                            // Q30, sqrt(a / 2^32)
  // sqrt(v) = sqrt(a / 2^32) * 2^32 / 2^(sh / 2) = s * 2^(2 - sh / 2)
  const int shift = sh / 2 - 2;
  if (shift <= 0) return s << -shift;
  return (s + (uint64_t(1) << (shift - 1))) >> shift;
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
