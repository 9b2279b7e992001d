// Sobol' points: the published values, the net properties that make them even, seeking,
// skipping and seeding.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

// cmocka 1.1 declares most of its API without C linkage.
extern "C" {
#include <cmocka.h>
}

#include <vector>

#include "device/sobol/sobol.hpp"

using furrow::fx;
using furrow::Sobol;

namespace {

// The first 16 points of the 16 dimensions, times 16, of the unscrambled Sobol' sequence with
// Joe and Kuo's new-joe-kuo-6.21201 direction numbers in Gray-code order, as produced by
// scipy.stats.qmc.Sobol(d=16, scramble=False, bits=32) (SciPy 1.10). Dimension 1 is the van der
// Corput sequence in Gray-code order (0, 1/2, 3/4, 1/4, 3/8, 7/8, 5/8, 1/8, ...); dimension 2
// (polynomial x + 1, m_1 = 1) starts 0, 1/2, 1/4, 3/4, 3/8, 7/8, 1/8, 5/8.
constexpr int kFirst16[16][16] = {
    {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
    {8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8},
    {12, 4, 4, 4, 12, 12, 4, 12, 12, 12, 12, 12, 4, 4, 12, 4},
    {4, 12, 12, 12, 4, 4, 12, 4, 4, 4, 4, 4, 12, 12, 4, 12},
    {6, 6, 10, 14, 6, 2, 6, 14, 14, 10, 14, 6, 6, 10, 6, 14},
    {14, 14, 2, 6, 14, 10, 14, 6, 6, 2, 6, 14, 14, 2, 14, 6},
    {10, 2, 14, 10, 10, 14, 2, 2, 2, 6, 2, 10, 2, 14, 10, 10},
    {2, 10, 6, 2, 2, 6, 10, 10, 10, 14, 10, 2, 10, 6, 2, 2},
    {3, 5, 15, 7, 9, 5, 7, 15, 15, 5, 11, 1, 15, 15, 13, 15},
    {11, 13, 7, 15, 1, 13, 15, 7, 7, 13, 3, 9, 7, 7, 5, 7},
    {15, 1, 11, 3, 5, 9, 3, 3, 3, 9, 7, 13, 11, 11, 1, 11},
    {7, 9, 3, 11, 13, 1, 11, 11, 11, 1, 15, 5, 3, 3, 9, 3},
    {5, 3, 5, 9, 15, 7, 1, 1, 1, 15, 5, 7, 9, 5, 11, 1},
    {13, 11, 13, 1, 7, 15, 9, 9, 9, 7, 13, 15, 1, 13, 3, 9},
    {9, 7, 1, 13, 3, 11, 5, 13, 13, 3, 9, 11, 13, 1, 7, 5},
    {1, 15, 9, 5, 11, 3, 13, 5, 5, 11, 1, 3, 5, 9, 15, 13},
};
// Points 1000 and 3,000,000 in full 32-bit precision, from the same SciPy generator.
constexpr uint32_t kPoint1000[16] = {943718400u, 415236096u, 2227175424u, 2906652672u, 1203765248u, 3896508416u,
                                     197132288u, 3862953984u, 2151677952u, 297795584u, 364904448u, 1094713344u,
                                     692060160u, 1648361472u, 616562688u, 1589641216u};
constexpr uint32_t kPoint3000000[16] = {94690304u, 736949248u, 1515742208u, 3887475712u, 2110882816u, 3540261888u,
                                        675486720u, 2453167104u, 427940864u, 297221120u, 910998528u, 1967954944u,
                                        3755774976u, 203181056u, 851440640u, 3362264064u};

void test_published_values(void**) {
  Sobol s(16);
  uint32_t p[16];
  for (int i = 0; i < 16; ++i) {
    assert_int_equal(s.index(), uint64_t(i));
    s.next(p);
    for (int d = 0; d < 16; ++d) assert_int_equal(p[d], uint32_t(kFirst16[i][d]) << 28);
  }
  for (int i = 16; i < 1000; ++i) s.next(p);
  s.next(p);
  for (int d = 0; d < 16; ++d) assert_int_equal(p[d], kPoint1000[d]);
  s.seek(3000000);
  s.next(p);
  for (int d = 0; d < 16; ++d) assert_int_equal(p[d], kPoint3000000[d]);

  // Fewer dimensions give the same leading coordinates; fx output is the top 16 bits.
  Sobol two(2);
  fx q[2];
  for (int i = 0; i < 16; ++i) {
    two.next(q);
    assert_int_equal(q[0].raw, kFirst16[i][0] << 12);
    assert_int_equal(q[1].raw, kFirst16[i][1] << 12);
  }
  assert_int_equal(Sobol(0).dimensions(), 1);
  assert_int_equal(Sobol(99).dimensions(), Sobol::max_dimensions);
  // Dimension 1's direction numbers are the bits themselves; in every dimension v_k = m_k 2^(32-k)
  // with m_k odd and below 2^k, which is what makes each coordinate a (0, 1)-sequence.
  const Sobol all(16);
  for (int k = 1; k <= 32; ++k) assert_int_equal(all.direction(0, k), uint32_t(1) << (32 - k));
  for (int d = 0; d < 16; ++d)
    for (int k = 1; k <= 32; ++k) {
      const uint64_t v = all.direction(d, k), m = v >> (32 - k);
      assert_int_equal(m & 1, 1u);
      assert_true(m < (uint64_t(1) << k));
      assert_int_equal(v & ((uint64_t(1) << (32 - k)) - 1), 0u);
    }
}

// Counts points per dyadic box of 2^-a x 2^-b for the 2^(a+b) points starting at `first`.
bool is_net_block(const std::vector<uint32_t>& x, const std::vector<uint32_t>& y, size_t first, int a, int b) {
  std::vector<uint8_t> seen(size_t(1) << (a + b), 0);
  for (size_t i = first; i < first + (size_t(1) << (a + b)); ++i) {
    const size_t box = (a == 0 ? 0 : (size_t(x[i]) >> (32 - a)) << b) | (b == 0 ? 0 : size_t(y[i]) >> (32 - b));
    if (seen[box]++) return false;
  }
  return true;
}

void check_02_sequence(Sobol s, int max_m) {
  const size_t n = size_t(1) << max_m;
  std::vector<uint32_t> x(2 * n), y(2 * n);
  uint32_t p[2];
  for (size_t i = 0; i < 2 * n; ++i) { s.next(p); x[i] = p[0]; y[i] = p[1]; }
  // Every block of 2^m points aligned to 2^m, every shape a + b = m of dyadic box: one point each.
  for (int m = 0; m <= max_m; ++m)
    for (size_t first = 0; first + (size_t(1) << m) <= 2 * n; first += size_t(1) << m) {
      if (m < max_m - 2 && first > 64 * (size_t(1) << m)) break;  // enough blocks of the small sizes
      for (int a = 0; a <= m; ++a)
        if (!is_net_block(x, y, first, a, m - a)) fail_msg("block at %zu of 2^%d points: box 2^-%d x 2^-%d twice", first, m, a, m - a);
    }
}

void test_two_dimensional_net(void**) {
  // The (0, m, 2)-net property of the first two dimensions, up to 2^14 points; the 2^k x 2^k
  // boxes (a = b = k) are the "one point per cell of a 2^k grid" case.
  check_02_sequence(Sobol(2), 14);
  // A digital shift keeps it, for any seed; so does starting at a multiple of the block size.
  for (uint32_t seed : {1u, 2u, 12345u, 0xdeadbeefu}) check_02_sequence(Sobol(2, seed), 12);
  check_02_sequence(Sobol(2, 0, 1 << 14), 12);
}

void test_each_dimension_stratifies(void**) {
  // Each coordinate alone is a (0, 1)-sequence: 2^m consecutive aligned points fill all 2^m
  // intervals of length 2^-m, in every one of the 16 dimensions.
  const int max_m = 16;
  Sobol s(16);
  std::vector<uint32_t> xs(size_t(16) << max_m);
  uint32_t p[16];
  for (size_t i = 0; i < (size_t(1) << max_m); ++i) {
    s.next(p);
    for (int d = 0; d < 16; ++d) xs[size_t(d) << max_m | i] = p[d];
  }
  for (int d = 0; d < 16; ++d)
    for (int m : {1, 4, 8, 12, 16}) {
      const size_t n = size_t(1) << m;
      for (size_t first = 0; first < (size_t(1) << max_m); first += n) {
        std::vector<uint8_t> seen(n, 0);
        for (size_t i = first; i < first + n; ++i)
          if (seen[xs[size_t(d) << max_m | i] >> (32 - m)]++) fail_msg("dimension %d, 2^%d points at %zu", d + 1, m, first);
        if (first > 8 * n) break;
      }
    }
}

void test_seek_skip_seed(void**) {
  // seek(n) lands on the point that n calls of next() reach, for every n up to 5000 and far out.
  Sobol walk(5);
  uint32_t a[5], b[5];
  for (uint64_t n = 0; n < 5000; ++n) {
    Sobol jump(5, 0, n);
    assert_int_equal(jump.index(), n);
    jump.next(a);
    walk.next(b);
    for (int d = 0; d < 5; ++d) assert_int_equal(a[d], b[d]);
  }
  Sobol far(3);
  far.seek(0xfffffffeull);
  far.next(a);
  far.next(b);  // the last point, 2^32 - 1
  assert_int_equal(far.index(), 0);  // then the sequence starts again
  Sobol check(3, 0, 0xffffffffull);
  check.next(a);
  for (int d = 0; d < 3; ++d) assert_int_equal(a[d], b[d]);
  far.next(a);
  for (int d = 0; d < 3; ++d) assert_int_equal(a[d], 0u);
  Sobol wrapped(3, 0, (uint64_t(1) << 32) + 7), seven(3, 0, 7);
  wrapped.next(a);
  seven.next(b);
  for (int d = 0; d < 3; ++d) assert_int_equal(a[d], b[d]);

  // A seed is a digital shift: the same seed gives the same points, point 0 is the shift itself,
  // and different seeds give different sequences.
  Sobol s1(4, 99), s2(4, 99), s3(4, 100), plain(4);
  uint32_t p1[4], p2[4], p3[4], p0[4], shift[4];
  s1.next(shift);
  s2.next(p2);
  plain.next(p0);
  for (int d = 0; d < 4; ++d) { assert_int_equal(shift[d], p2[d]); assert_int_equal(p0[d], 0u); }
  int differs = 0;
  for (int i = 0; i < 100; ++i) {
    s1.next(p1);
    s2.next(p2);
    s3.next(p3);
    plain.next(p0);
    for (int d = 0; d < 4; ++d) {
      assert_int_equal(p1[d], p2[d]);
      assert_int_equal(p1[d] ^ shift[d], p0[d]);
      differs += p1[d] != p3[d];
    }
  }
  assert_true(differs > 390);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_published_values),
      cmocka_unit_test(test_two_dimensional_net),
      cmocka_unit_test(test_each_dimension_stratifies),
      cmocka_unit_test(test_seek_skip_seed),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
