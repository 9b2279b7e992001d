// Sobol' quasi-random points: where the painter starts its motifs. Sample points of a Sobol'
// sequence avoid each other, so motifs arrive evenly over the picture (the paper, section 4).
//
// 32-bit, Gray-code order (Antonov–Saleev), direction numbers of Joe and Kuo, "new-joe-kuo-6.21201"
// (S. Joe and F. Y. Kuo, Constructing Sobol sequences with better two-dimensional projections,
// SIAM J. Sci. Comput. 30, 2635-2654, 2008), dimensions 1 to 16. Without a seed the points are
// exactly the published sequence: point 0 is 0 in every dimension, point 1 is 1/2, and the first
// two dimensions are a (0, 2)-sequence in base 2 (each block of 2^m points puts one point in every
// dyadic box of area 2^-m). A non-zero seed applies a digital shift (each dimension XORed with a
// constant drawn from the seed): another, equally even sequence, the same one for the same seed.
#pragma once

#include <cstdint>

#include "device/fixed/fixed.hpp"

namespace furrow {

class Sobol {
 public:
  static constexpr int max_dimensions = 16;
  static constexpr int bits = 32;

  // `dimensions` is clamped to 1..max_dimensions. The first point returned is point `skip`.
  explicit Sobol(int dimensions = 2, uint32_t seed = 0, uint64_t skip = 0);

  int dimensions() const { return dims_; }
  // Index of the point the next call returns. After point 2^32 - 1 the sequence starts again.
  uint64_t index() const { return index_; }
  // Jumps to point `index` (mod 2^32) in O(32 * dimensions).
  void seek(uint64_t index);

  // The next point as 32-bit fractions: out[d] / 2^32 in [0, 1), for d < dimensions().
  void next(uint32_t* out);
  // The next point in Q16.16, in [0, 1) (the top 16 bits of each coordinate).
  void next(fx* out);

  // Direction number v_k (k = 1..32) of dimension d (0-based): m_k 2^(32-k), m_k odd, < 2^k.
  uint32_t direction(int d, int k) const { return v_[d][k - 1]; }

 private:
  int dims_;
  uint32_t shift_[max_dimensions];
  uint32_t v_[max_dimensions][bits];
  uint32_t x_[max_dimensions];  // point index_, unshifted
  uint64_t index_ = 0;
};

}  // namespace furrow
