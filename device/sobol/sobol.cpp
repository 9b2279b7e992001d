#include "device/sobol/sobol.hpp"

namespace furrow {
namespace {

// Joe and Kuo's new-joe-kuo-6.21201, dimensions 2 to 16: the degree s of the primitive
// polynomial, its interior coefficients a (bit s-1-i is the coefficient of x^(s-i)), and the
// initial direction numbers m_1 .. m_s. Dimension 1 (all m = 1) has no row.
struct Primitive {
  uint8_t s;
  uint8_t a;
  uint8_t m[6];
};
constexpr Primitive kJoeKuo[Sobol::max_dimensions - 1] = {
    {1, 0, {1}},
    {2, 1, {1, 3}},
    {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}},
    {4, 4, {1, 3, 5, 13}},
    {5, 2, {1, 1, 5, 5, 17}},
    {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},
    {5, 11, {1, 1, 5, 1, 1}},
    {5, 13, {1, 1, 1, 3, 11}},
    {5, 14, {1, 3, 5, 5, 31}},
    {6, 1, {1, 3, 3, 9, 7, 49}},
    {6, 13, {1, 1, 1, 15, 21, 21}},
    {6, 16, {1, 3, 1, 13, 27, 49}},
};

uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

Sobol::Sobol(int dimensions, uint32_t seed, uint64_t skip)
    : dims_(dimensions < 1 ? 1 : (dimensions > max_dimensions ? max_dimensions : dimensions)) {
  for (int k = 0; k < bits; ++k) v_[0][k] = uint32_t(1) << (bits - 1 - k);
  for (int d = 1; d < dims_; ++d) {
    const Primitive& p = kJoeKuo[d - 1];
    uint32_t* v = v_[d];
    for (int k = 0; k < p.s; ++k) v[k] = uint32_t(p.m[k]) << (bits - 1 - k);
    // v_k = v_{k-s} ^ (v_{k-s} >> s) ^ sum over i of a_i v_{k-i}  (Bratley and Fox's recurrence)
    for (int k = p.s; k < bits; ++k) {
      uint32_t value = v[k - p.s] ^ (v[k - p.s] >> p.s);
      for (int i = 1; i < p.s; ++i)
        if ((p.a >> (p.s - 1 - i)) & 1) value ^= v[k - i];
      v[k] = value;
    }
  }
  uint64_t state = seed;
  for (int d = 0; d < max_dimensions; ++d) shift_[d] = seed == 0 ? 0 : uint32_t(splitmix64(state) >> 32);
  seek(skip);
}

void Sobol::seek(uint64_t index) {
  index_ = index & 0xffffffffull;
  const uint32_t gray = uint32_t(index_ ^ (index_ >> 1));
  for (int d = 0; d < dims_; ++d) {
    uint32_t x = 0;
    for (int k = 0; k < bits; ++k)
      if ((gray >> k) & 1) x ^= v_[d][k];
    x_[d] = x;
  }
}

void Sobol::next(uint32_t* out) {
  for (int d = 0; d < dims_; ++d) out[d] = x_[d] ^ shift_[d];
  // Gray code: point n+1 differs from point n by the direction number of the lowest zero bit
  // of n. Point 2^32 - 1 is the last one; after it the sequence restarts at 0.
  if (index_ == 0xffffffffull) {
    seek(0);
    return;
  }
  const int c = __builtin_ctzll(~index_);
  for (int d = 0; d < dims_; ++d) x_[d] ^= v_[d][c];
  ++index_;
}

void Sobol::next(fx* out) {
  uint32_t u[max_dimensions];
  next(u);
  for (int d = 0; d < dims_; ++d) out[d] = fx::from_raw(int32_t(u[d] >> 16));
}

}  // namespace furrow
