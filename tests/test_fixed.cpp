// Accuracy and overflow tests for device/fixed: every function against a reference computed here
// (exact integer arithmetic where the function promises correct rounding, double otherwise), on
// at least 100,000 inputs each, over the whole domain plus dense sweeps around the tricky points.
// Each accuracy test prints one line with the worst error it saw; docs/FIXED.md quotes them.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

// cmocka 1.1 declares most of its API without C linkage.
extern "C" {
#include <cmocka.h>
}

#include <cmath>
#include <cstdio>
#include <numbers>

#include "device/fixed/fixed.hpp"
#include "tests/support/splitmix64.hpp"

using furrow::fx;
using furrow::vec3;
using furrow::operator""_fx;
using std::numbers::pi;

using furrow_test::SplitMix64;

namespace {

__extension__ using i128 = __int128;

constexpr double kUlp = 65536.0;  // raw units per 1.0

// Raw fx values from the shared generator: uniform over all of int32, or with magnitudes spread
// evenly over every binade from 2^-16 to 2^15 (either sign), or uniform in [lo, hi].
int32_t any_raw(SplitMix64& rng) { return int32_t(uint32_t(rng.next())); }
int32_t log_uniform_raw(SplitMix64& rng) {
  const uint64_t v = rng.next();
  const int32_t mag = int32_t(uint32_t(v) >> 1) >> int((v >> 32) % 32);
  return (v >> 40) & 1 ? -mag : mag;
}
int32_t raw_in(SplitMix64& rng, int32_t lo, int32_t hi) {
  return int32_t(lo + int64_t(rng.next() % uint64_t(int64_t(hi) - lo + 1)));
}

fx R(int64_t raw) { return fx::from_raw(int32_t(raw)); }
double val(int32_t raw) { return raw / kUlp; }

// Worst error seen over a set of inputs, with the input that produced it. `count` is every input
// checked; saturated results are checked exactly but carry no error, so they are not `measured`.
struct Worst {
  const char* name;
  double bound_ulp;
  long count = 0;
  long measured = 0;
  double err = 0;
  int64_t at[3] = {0, 0, 0};

  void add(double e, int64_t a, int64_t b = 0, int64_t c = 0) {
    ++measured;
    if (e > err) { err = e; at[0] = a; at[1] = b; at[2] = c; }
  }
  void finish(const char* domain) const {
    const long n = count > measured ? count : measured;
    printf("accuracy %-9s %8ld inputs (%8ld unsaturated)  worst %.4f ulp (bound %.4f) at raw (%lld, %lld, %lld)  [%s]\n",
           name, n, measured, err, bound_ulp, (long long)at[0], (long long)at[1], (long long)at[2], domain);
    fflush(stdout);
    if (n < 100000) fail_msg("%s: only %ld inputs", name, n);
    if (!(err <= bound_ulp)) fail_msg("%s: worst error %.4f ulp exceeds the bound %.4f", name, err, bound_ulp);
  }
};

i128 iabs(i128 v) { return v < 0 ? -v : v; }

// r must be num/den (den > 0) rounded to nearest with ties away from zero, or the saturated
// value when that is out of range. Records the error in ulp of unsaturated results.
void expect_rounded(Worst& w, int32_t r, i128 num, i128 den, int64_t a, int64_t b = 0, int64_t c = 0) {
  if (den < 0) { num = -num; den = -den; }
  ++w.count;
  if (2 * iabs(num) >= (i128(2) * INT32_MAX + 1) * den) {  // |num/den| >= INT32_MAX + 1/2
    const int32_t want = num > 0 ? INT32_MAX : -INT32_MAX;
    if (r != want)
      fail_msg("%s(%lld, %lld, %lld) = %d, expected saturation to %d", w.name, (long long)a, (long long)b,
               (long long)c, r, want);
    return;
  }
  const i128 diff = i128(r) * den - num;
  const bool tie = 2 * iabs(diff) == den;
  if (2 * iabs(diff) > den || (tie && (diff < 0) != (num < 0)))
    fail_msg("%s(%lld, %lld, %lld) = %d is not the correctly rounded %.6f", w.name, (long long)a,
             (long long)b, (long long)c, r, double(num) / double(den));
  w.add(double(iabs(diff)) / double(den), a, b, c);
}

// r must be sqrt(s) rounded to nearest (s is an integer, so there are no ties), saturated.
void expect_rounded_sqrt(Worst& w, int32_t r, i128 s, int64_t a, int64_t b = 0, int64_t c = 0) {
  ++w.count;
  const i128 m2 = i128(2) * INT32_MAX + 1;
  if (4 * s >= m2 * m2) {
    if (r != INT32_MAX) fail_msg("%s(%lld, %lld, %lld) = %d, expected saturation", w.name, (long long)a, (long long)b, (long long)c, r);
    return;
  }
  const i128 lo = i128(2) * r - 1, hi = i128(2) * r + 1;
  if (r < 0 || (r > 0 && lo * lo > 4 * s) || 4 * s > hi * hi)
    fail_msg("%s(%lld, %lld, %lld) = %d is not the correctly rounded root", w.name, (long long)a, (long long)b,
             (long long)c, r);
  w.add(std::fabs(r - std::sqrt(double(s))), a, b, c);
}

// Inputs next to k * pi/2 (the zeros and extrema of sin/cos, where reduction is hardest).
template <class F>
void near_half_pi_multiples(SplitMix64& rng, F&& f) {
  auto around = [&](int64_t k) {
    const double centre = std::nearbyint(double(k) * (pi / 2) * kUlp);
    for (int d = -16; d <= 16; ++d) {
      const double raw = centre + d;
      if (raw >= -2147483648.0 && raw <= 2147483647.0) f(int32_t(raw));
    }
  };
  for (int64_t k = -1500; k <= 1500; ++k) around(k);
  const int64_t kmax = int64_t(2147483647.0 / (pi / 2 * kUlp));
  for (int i = 0; i < 2000; ++i) around(int64_t(rng.next() % uint64_t(2 * kmax + 1)) - kmax);
}

// ---------------------------------------------------------------------------------------------
// Arithmetic

void test_add_sub_neg_saturate(void**) {
  SplitMix64 rng{1};
  long n = 0;
  for (int i = 0; i < 200000; ++i) {
    const int32_t a = i & 1 ? any_raw(rng) : log_uniform_raw(rng), b = i & 2 ? any_raw(rng) : log_uniform_raw(rng);
    auto clamp = [](int64_t v) { return v > INT32_MAX ? INT32_MAX : v < -INT32_MAX ? -INT32_MAX : int32_t(v); };
    if ((R(a) + R(b)).raw != clamp(int64_t(a) + b)) fail_msg("%d + %d", a, b);
    if ((R(a) - R(b)).raw != clamp(int64_t(a) - b)) fail_msg("%d - %d", a, b);
    if ((-R(a)).raw != clamp(-int64_t(a))) fail_msg("-%d", a);
    ++n;
  }
  assert_int_equal((fx::max() + fx::from_raw(1)).raw, INT32_MAX);
  assert_int_equal((fx::min() - fx::from_raw(1)).raw, -INT32_MAX);
  assert_int_equal((fx::max() - fx::min()).raw, INT32_MAX);
  assert_int_equal((fx::min() + fx::min()).raw, -INT32_MAX);
  assert_int_equal((-fx::min()).raw, INT32_MAX);
  assert_int_equal((-fx::max()).raw, -INT32_MAX);
  // The one raw value outside the symmetric range (reachable only through from_raw).
  assert_int_equal((-fx::from_raw(INT32_MIN)).raw, INT32_MAX);
  assert_int_equal((fx::from_raw(INT32_MIN) - fx::from_raw(1)).raw, -INT32_MAX);
  assert_int_equal(furrow::fabs(fx::from_raw(INT32_MIN)).raw, INT32_MAX);
  assert_true(n >= 100000);
}

void test_mul(void**) {
  SplitMix64 rng{2};
  Worst w{"mul", 0.5};
  auto check = [&](int32_t a, int32_t b) {
    expect_rounded(w, (R(a) * R(b)).raw, i128(a) * b, 65536, a, b);
  };
  for (int i = 0; i < 200000; ++i) check(any_raw(rng), any_raw(rng));              // mostly saturating
  for (int i = 0; i < 300000; ++i) check(log_uniform_raw(rng), log_uniform_raw(rng));
  // Products straddling the saturation limit.
  for (int i = 0; i < 20000; ++i) {
    const int32_t a = log_uniform_raw(rng);
    if (a == 0) continue;
    const double b0 = std::nearbyint(2147483647.5 * kUlp / a);
    for (int d = -2; d <= 2; ++d)
      if (std::fabs(b0 + d) <= 2147483647.0) check(a, int32_t(b0 + d));
  }
  // Tiny operands, where everything rounds to 0 or 1 ulp, exhaustively.
  for (int32_t a = -300; a <= 300; ++a)
    for (int32_t b = -300; b <= 300; b += 3) check(a, b);
  check(INT32_MIN, INT32_MIN);
  check(INT32_MIN, 1 << 16);
  w.finish("full int32 x int32, log-uniform pairs, saturation edge, |raw| <= 300");

  // Half-ulp ties round away from zero: 3/2^16 * 1/2 = 1.5 ulp.
  assert_int_equal((R(3) * fx::ratio(1, 2)).raw, 2);
  assert_int_equal((R(-3) * fx::ratio(1, 2)).raw, -2);
  assert_int_equal((fx::max() * fx::max()).raw, INT32_MAX);
  assert_int_equal((fx::max() * fx::min()).raw, -INT32_MAX);
  assert_int_equal((fx::min() * fx::min()).raw, INT32_MAX);
  // Integer scaling saturates too.
  assert_int_equal((fx::from_int(20000) * 2).raw, INT32_MAX);
  assert_int_equal((-3 * fx::from_int(20000)).raw, -INT32_MAX);
  assert_int_equal((fx::from_int(7) * -3).raw, fx::from_int(-21).raw);
}

void test_div(void**) {
  SplitMix64 rng{3};
  Worst w{"div", 0.5};
  auto check = [&](int32_t a, int32_t b) {
    if (b == 0) return;
    expect_rounded(w, (R(a) / R(b)).raw, i128(a) * 65536, b, a, b);
  };
  for (int i = 0; i < 200000; ++i) check(any_raw(rng), any_raw(rng));
  for (int i = 0; i < 300000; ++i) check(log_uniform_raw(rng), log_uniform_raw(rng));
  // Small divisors (mostly saturating) and quotients at the saturation limit.
  for (int i = 0; i < 30000; ++i) check(any_raw(rng), raw_in(rng, -1000, 1000));
  for (int i = 0; i < 20000; ++i) {
    const int32_t a = log_uniform_raw(rng);
    const double b0 = std::nearbyint(double(a) * kUlp / 2147483647.5);
    for (int d = -2; d <= 2; ++d)
      if (std::fabs(b0 + d) <= 2147483647.0) check(a, int32_t(b0 + d));
  }
  for (int32_t a = -300; a <= 300; ++a)
    for (int32_t b = -300; b <= 300; b += 7) check(a, b);
  check(INT32_MIN, -1);
  w.finish("full int32 / int32, log-uniform pairs, small divisors, saturation edge");

  // Division by zero saturates with the sign of the dividend; 0/0 is 0.
  assert_int_equal((fx::from_int(3) / fx{}).raw, INT32_MAX);
  assert_int_equal((fx::from_raw(1) / fx{}).raw, INT32_MAX);
  assert_int_equal((fx::from_int(-3) / fx{}).raw, -INT32_MAX);
  assert_int_equal((fx::from_raw(INT32_MIN) / fx{}).raw, -INT32_MAX);
  assert_int_equal((fx{} / fx{}).raw, 0);
  assert_int_equal((fx::from_int(5) / 0).raw, INT32_MAX);
  assert_int_equal((fx::from_int(-5) / 0).raw, -INT32_MAX);
  assert_int_equal((fx{} / 0).raw, 0);
  assert_int_equal((fx::max() / fx::from_raw(1)).raw, INT32_MAX);
  assert_int_equal((fx::max() / fx::from_raw(-1)).raw, -INT32_MAX);
  assert_int_equal((fx::from_int(7) / 2).raw, fx::ratio(7, 2).raw);
  assert_int_equal((fx::from_int(1) / 3).raw, 21845);  // 65536 / 3 = 21845.33
}

void test_from_int_ratio(void**) {
  SplitMix64 rng{4};
  long n = 0;
  for (int i = 0; i < 100000; ++i) {
    const int32_t k = i & 1 ? any_raw(rng) : raw_in(rng, -40000, 40000);
    const int64_t want = int64_t(k) * 65536;
    const int32_t r = fx::from_int(k).raw;
    if (r != (want > INT32_MAX ? INT32_MAX : want < -INT32_MAX ? -INT32_MAX : want)) fail_msg("from_int(%d) = %d", k, r);
    ++n;
  }
  assert_int_equal(fx::from_int(32767).raw, 32767 * 65536);
  assert_int_equal(fx::from_int(32768).raw, INT32_MAX);
  assert_int_equal(fx::from_int(-32768).raw, -INT32_MAX);
  assert_int_equal(fx::from_int(INT32_MIN).raw, -INT32_MAX);
  assert_int_equal((40000_fx).raw, INT32_MAX);
  assert_true(n >= 100000);

  // ratio over the whole int64 x int64 plane, including numerators too large to scale by 2^16.
  Worst w{"ratio", 0.5};
  auto check = [&](int64_t num, int64_t den) {
    if (den == 0) return;
    expect_rounded(w, fx::ratio(num, den).raw, i128(num) * 65536, den, num, den);
  };
  for (int i = 0; i < 60000; ++i) check(int64_t(rng.next()), int64_t(rng.next()));
  for (int i = 0; i < 60000; ++i) {
    const int64_t den = int64_t(rng.next()) >> (rng.next() % 64);
    const int64_t q = int64_t(log_uniform_raw(rng));
    check(int64_t((i128(den) * q) >> 16) + int64_t(rng.next() % 5) - 2, den);  // near representable results
  }
  for (int i = 0; i < 30000; ++i) check(int64_t(rng.next()) >> (rng.next() % 64), int64_t(rng.next()) >> (rng.next() % 64));
  const int64_t edges[] = {INT64_MIN, INT64_MIN + 1, -(int64_t(1) << 47), (int64_t(1) << 47) - 1, int64_t(1) << 47,
                           -1, 1, 3, INT32_MAX, INT64_MAX - 1, INT64_MAX};
  for (int64_t a : edges)
    for (int64_t b : edges) check(a, b);
  // Exact half-ulp ties on the long-division path (|n| >= 2^47): n 2^17 = (2k + 1) d.
  for (int i = 0; i < 4000; ++i) {
    const int64_t k = int64_t(rng.next() % (uint64_t(1) << 30)), m = raw_in(rng, 1 << 17, INT32_MAX);
    const int64_t n = (2 * k + 1) * m, d = m * (int64_t(1) << 17);
    check(n, d); check(-n, d); check(n, -d);
  }
  w.finish("random int64 pairs, log-uniform quotients, int64 edges");
  assert_int_equal(fx::ratio(0, 0).raw, 0);
  assert_int_equal(fx::ratio(5, 0).raw, INT32_MAX);
  assert_int_equal(fx::ratio(-5, 0).raw, -INT32_MAX);
  assert_int_equal(fx::ratio(INT64_MAX, 1).raw, INT32_MAX);
  assert_int_equal(fx::ratio(INT64_MIN, 1).raw, -INT32_MAX);
  assert_int_equal(fx::ratio(INT64_MIN, INT64_MIN).raw, 65536);
  assert_int_equal(fx::ratio(int64_t(1) << 60, int64_t(1) << 58).raw, 4 * 65536);
  assert_int_equal(fx::ratio(-1, 2 * 65536).raw, -1);  // -0.5 ulp rounds away from zero
}

void test_isqrt64_and_rounding_helpers(void**) {
  SplitMix64 rng{5};
  long n = 0;
  auto check = [&](uint64_t v) {
    const uint64_t r = furrow::isqrt64(v);
    if (!(i128(r) * r <= i128(v) && i128(r + 1) * (r + 1) > i128(v))) fail_msg("isqrt64(%llu) = %llu", (unsigned long long)v, (unsigned long long)r);
    ++n;
  };
  for (int i = 0; i < 100000; ++i) check(rng.next() >> (rng.next() % 64));
  for (uint64_t v = 0; v < 5000; ++v) check(v);
  for (uint64_t k = 0xFFFFFFFFull - 2000; k <= 0xFFFFFFFFull; ++k) { check(k * k); check(k * k - 1); check(k * k + 2 * k); }
  check(UINT64_MAX);
  assert_true(n >= 100000);
  assert_int_equal(fx::from_raw(-1).to_int_floor(), -1);
  assert_int_equal(fx::ratio(-3, 2).to_int_floor(), -2);
  assert_int_equal(fx::ratio(5, 2).to_int_round(), 3);
  assert_int_equal(fx::ratio(-5, 2).to_int_round(), -2);
  assert_int_equal(fx::max().to_int_round(), 32768);
}

// mul_high_u64 replaces a 128-bit product the 32-bit targets do not have (the renderer's focal
// division used one, which did not compile for ARMv7 or a Cortex-M): it must equal the high half
// of that product everywhere, the carries out of the middle column included.
void test_mul_high_u64(void**) {
  SplitMix64 rng{11};
  long n = 0;
  auto check = [&](uint64_t a, uint64_t b) {
    __extension__ using u128 = unsigned __int128;
    const uint64_t want = uint64_t((u128(a) * b) >> 64);
    const uint64_t got = furrow::mul_high_u64(a, b);
    if (got != want)
      fail_msg("mul_high_u64(%llu, %llu) = %llu, want %llu", (unsigned long long)a, (unsigned long long)b,
               (unsigned long long)got, (unsigned long long)want);
    ++n;
  };
  for (int i = 0; i < 200000; ++i) check(rng.next() >> (rng.next() % 64), rng.next() >> (rng.next() % 64));
  const uint64_t edges[] = {0, 1, 2, 0xFFFFFFFFull, 0x100000000ull, 0x100000001ull, 0xFFFFFFFF00000000ull,
                            0x8000000000000000ull, 0x7FFFFFFFFFFFFFFFull, UINT64_MAX - 1, UINT64_MAX};
  for (uint64_t a : edges)
    for (uint64_t b : edges) check(a, b);
  // The renderer's use: a magnitude below 2^63 times floor(2^64 / focal) for every small focal.
  for (uint64_t f = 2; f < 5000; ++f) check(rng.next() >> 1, UINT64_MAX / f);
  static_assert(furrow::mul_high_u64(UINT64_MAX, UINT64_MAX) == UINT64_MAX - 1);
  assert_true(n >= 200000);
}

// ---------------------------------------------------------------------------------------------
// Roots

void test_sqrt(void**) {
  SplitMix64 rng{6};
  Worst w{"sqrt", 0.5};
  auto check = [&](int32_t a) { expect_rounded_sqrt(w, furrow::sqrt(R(a)).raw, i128(a) * 65536, a); };
  for (int32_t a = 0; a <= 1 << 17; ++a) check(a);
  for (int i = 0; i < 300000; ++i) check(any_raw(rng) & INT32_MAX);
  for (int i = 0; i < 50000; ++i) { const int32_t a = log_uniform_raw(rng); check(a < 0 ? -a : a); }
  for (int32_t a = INT32_MAX - 20000; a < INT32_MAX; ++a) check(a);
  check(INT32_MAX);
  w.finish("all raw in [0, 2^17], random over [0, 2^31), log-uniform, top 20001 values");
  assert_int_equal(furrow::sqrt(fx::from_int(-4)).raw, 0);
  assert_int_equal(furrow::sqrt(fx::from_raw(INT32_MIN)).raw, 0);
  assert_int_equal(furrow::sqrt(fx::from_int(4)).raw, 2 * 65536);
}

void test_rsqrt(void**) {
  SplitMix64 rng{7};
  Worst w{"rsqrt", 0.5005};
  auto check = [&](int32_t a) {
    const double want = 16777216.0 / std::sqrt(double(a));  // 2^16 / sqrt(a / 2^16)
    w.add(std::fabs(furrow::rsqrt(R(a)).raw - want), a);
  };
  for (int32_t a = 1; a <= 1 << 17; ++a) check(a);
  for (int i = 0; i < 300000; ++i) check((any_raw(rng) & INT32_MAX) | 1);
  for (int i = 0; i < 50000; ++i) { const int32_t a = log_uniform_raw(rng); if (a != 0) check(a < 0 ? -a : a); }
  for (int32_t a = INT32_MAX - 20000; a <= INT32_MAX - 1; ++a) check(a);
  check(INT32_MAX);
  w.finish("all raw in [1, 2^17], random over (0, 2^31), log-uniform, top 20001 values");
  // The smallest positive input has an exact, representable answer; <= 0 is the documented max.
  assert_int_equal(furrow::rsqrt(fx::from_raw(1)).raw, 256 * 65536);
  assert_int_equal(furrow::rsqrt(fx::from_raw(4)).raw, 128 * 65536);
  assert_int_equal(furrow::rsqrt(fx{}).raw, INT32_MAX);
  assert_int_equal(furrow::rsqrt(fx::from_int(-1)).raw, INT32_MAX);
  assert_int_equal(furrow::rsqrt(fx::from_raw(INT32_MIN)).raw, INT32_MAX);
  assert_int_equal(furrow::rsqrt(fx::from_int(4)).raw, 32768);
}

// ---------------------------------------------------------------------------------------------
// Trigonometry

constexpr double kSinCosBound = 0.501;

void test_sin_cos(void**) {
  SplitMix64 rng{8};
  Worst ws{"sin", kSinCosBound}, wc{"cos", kSinCosBound};
  long mismatches = 0;
  auto check = [&](int32_t a) {
    fx s, c;
    furrow::sincos(R(a), s, c);
    if (s != furrow::sin(R(a)) || c != furrow::cos(R(a))) ++mismatches;
    ws.add(std::fabs(s.raw - std::sin(val(a)) * kUlp), a);
    wc.add(std::fabs(c.raw - std::cos(val(a)) * kUlp), a);
  };
  for (int32_t a = -(1 << 17); a <= 1 << 17; ++a) check(a);  // |x| <= 2, every value
  for (int i = 0; i < 400000; ++i) check(any_raw(rng));          // the whole range, |x| < 32768
  for (int i = 0; i < 50000; ++i) check(log_uniform_raw(rng));
  near_half_pi_multiples(rng, check);
  for (int32_t d = 0; d <= 5000; ++d) { check(INT32_MAX - d); check(-INT32_MAX + d); }
  check(INT32_MIN);
  ws.finish("every raw with |x| <= 2, random full int32, log-uniform, +-16 ulp around k pi/2, ends");
  wc.finish("same inputs as sin");
  assert_int_equal(mismatches, 0);
  assert_int_equal(furrow::sin(fx{}).raw, 0);
  assert_int_equal(furrow::cos(fx{}).raw, 65536);
}

void test_atan2(void**) {
  SplitMix64 rng{9};
  Worst w{"atan2", 0.501};
  const int32_t pi_raw = int32_t(std::nearbyint(pi * kUlp));
  auto check = [&](int64_t y64, int64_t x64) {
    auto clamp = [](int64_t v) { return int32_t(v > INT32_MAX ? INT32_MAX : v < -INT32_MAX ? -INT32_MAX : v); };
    const int32_t y = clamp(y64), x = clamp(x64);
    const int32_t r = furrow::atan2(R(y), R(x)).raw;
    if (r > pi_raw || r < -pi_raw) fail_msg("atan2(%d, %d) = %d is outside [-pi, pi]", y, x, r);
    if (y == 0 && x == 0) { if (r != 0) fail_msg("atan2(0, 0) = %d", r); return; }
    w.add(std::fabs(r - std::atan2(double(y), double(x)) * kUlp), y, x);
  };
  for (int i = 0; i < 300000; ++i) check(any_raw(rng), any_raw(rng));
  for (int i = 0; i < 300000; ++i) check(log_uniform_raw(rng), log_uniform_raw(rng));  // mixed scales
  for (int32_t y = -24; y <= 24; ++y)
    for (int32_t x = -24; x <= 24; ++x) check(y, x);  // tiny operands, every pair
  for (int i = 0; i < 5000; ++i) {
    // On and next to the axes and the diagonals, including the branch cut along -x.
    const int64_t v = log_uniform_raw(rng) & INT32_MAX;
    for (int64_t d = -2; d <= 2; ++d) {
      check(d, v); check(d, -v); check(v, d); check(-v, d);
      check(v, v + d); check(v + d, -v); check(-v, -v - d); check(-v - d, v);
    }
  }
  for (int32_t d = 0; d <= 1000; ++d) { check(INT32_MAX - d, INT32_MAX); check(-INT32_MAX, d - 500); }
  w.finish("random full pairs, log-uniform pairs, |raw| <= 24 exhaustive, axes/diagonals/branch cut");
  assert_int_equal(furrow::atan2(fx{}, fx{}).raw, 0);
  assert_int_equal(furrow::atan2(fx{}, fx::from_int(-1)).raw, pi_raw);  // (-pi, pi]: +pi on the cut
  assert_int_equal(furrow::atan2(fx{}, fx::from_int(1)).raw, 0);
  assert_int_equal(furrow::atan2(fx::from_int(1), fx{}).raw, int32_t(std::nearbyint(pi / 2 * kUlp)));
  assert_int_equal(furrow::atan2(fx::from_int(-1), fx{}).raw, -int32_t(std::nearbyint(pi / 2 * kUlp)));
}

// ---------------------------------------------------------------------------------------------
// exp and log

void test_exp(void**) {
  // Below 1 the result is correctly rounded. From 1 up, the Q30 kernel's precision shows:
  // 0.5 ulp + 2^-27 relative, i.e. below 1 ulp up to 2^11 and about 8 ulp next to 32768.
  constexpr double kRelative = 1.0 / (1 << 27);
  Worst small{"exp<1", 0.501}, large{"exp>=1", 0.5 + 2147483648.0 * kRelative};
  SplitMix64 rng{10};
  long saturated = 0;
  double worst_relative = 0;
  auto check = [&](int32_t a) {
    const double want = std::exp(val(a)) * kUlp;
    const int32_t r = furrow::exp(R(a)).raw;
    if (want >= 2147483647.5) {
      if (r != INT32_MAX) fail_msg("exp(%d) = %d, expected saturation", a, r);
      ++saturated;
      return;
    }
    const double err = std::fabs(r - want);
    if (want < kUlp) { small.add(err, a); return; }
    large.add(err, a);
    worst_relative = std::fmax(worst_relative, (err - 0.5) / want);
    if (err > 0.5 + want * kRelative) fail_msg("exp(%d) = %d, error %.3f ulp is beyond 0.5 ulp + 2^-27 relative", a, r, err);
  };
  // Every input that gives neither saturation nor a hard zero, with a margin on both sides.
  for (int32_t a = -13 * 65536; a <= 11 * 65536; ++a) check(a);
  for (int i = 0; i < 50000; ++i) check(any_raw(rng));
  for (int32_t d = 0; d <= 1000; ++d) { check(INT32_MAX - d); check(-INT32_MAX + d); }
  small.finish("every raw in [-13, 0), random full int32, ends: results below 1");
  large.finish("every raw in [0, 10.397]: results from 1 to 32767");
  printf("accuracy exp>=1     worst relative error beyond 0.5 ulp: 2^%.2f (bound 2^-27)\n", std::log2(worst_relative));
  assert_true(saturated > 10000);
  assert_int_equal(furrow::exp(fx{}).raw, 65536);
  assert_int_equal(furrow::exp(fx::max()).raw, INT32_MAX);
  assert_int_equal(furrow::exp(fx::min()).raw, 0);
  assert_int_equal(furrow::exp(fx::from_raw(INT32_MIN)).raw, 0);
  assert_int_equal(furrow::exp(fx::from_int(11)).raw, INT32_MAX);
  assert_int_equal(furrow::exp(fx::from_int(-12)).raw, 0);  // e^-12 = 0.4 ulp
  // The edges: ln 2^15 = 10.397208 lies between raw 681391 and 681392, and ln 2^-17 = -11.783502
  // between raw -772244 and -772243.
  assert_true(furrow::exp(fx::from_raw(681391)).raw < INT32_MAX);
  assert_int_equal(furrow::exp(fx::from_raw(681392)).raw, INT32_MAX);
  assert_int_equal(furrow::exp(fx::from_raw(-772244)).raw, 0);
  assert_int_equal(furrow::exp(fx::from_raw(-772243)).raw, 1);
}

void test_log(void**) {
  SplitMix64 rng{11};
  Worst w{"log", 0.508};
  auto check = [&](int32_t a) { w.add(std::fabs(furrow::log(R(a)).raw - std::log(val(a)) * kUlp), a); };
  for (int32_t a = 1; a <= 1 << 17; ++a) check(a);  // (0, 2]: tiny values and all around 1
  for (int i = 0; i < 400000; ++i) check((any_raw(rng) & INT32_MAX) | 1);
  for (int i = 0; i < 50000; ++i) { const int32_t a = log_uniform_raw(rng); if (a != 0) check(a < 0 ? -a : a); }
  for (int k = 0; k <= 30; ++k)
    for (int32_t d = -300; d <= 300; ++d) {
      const int64_t a = (int64_t(1) << k) + d;
      if (a > 0 && a <= INT32_MAX) check(int32_t(a));  // mantissa wrap at each power of two
    }
  for (int32_t d = 0; d <= 5000; ++d) check(INT32_MAX - d);
  w.finish("every raw in (0, 2], random over (0, 2^31), log-uniform, +-300 around 2^k, top");
  assert_int_equal(furrow::log(fx::from_int(1)).raw, 0);
  assert_int_equal(furrow::log(fx{}).raw, -INT32_MAX);
  assert_int_equal(furrow::log(fx::from_int(-1)).raw, -INT32_MAX);
  assert_int_equal(furrow::log(fx::from_raw(INT32_MIN)).raw, -INT32_MAX);
}

// ---------------------------------------------------------------------------------------------
// Vectors

vec3 V(int64_t x, int64_t y, int64_t z) { return {R(x), R(y), R(z)}; }

// Component scales drawn independently, so vectors range from tiny to near-saturating and mix
// huge and tiny components.
vec3 random_vec(SplitMix64& rng, int kind) {
  switch (kind % 4) {
    case 0: return V(any_raw(rng), any_raw(rng), any_raw(rng));
    case 1: return V(log_uniform_raw(rng), log_uniform_raw(rng), log_uniform_raw(rng));
    case 2: { const int s = int(rng.next() % 31); return V(any_raw(rng) >> s, any_raw(rng) >> s, any_raw(rng) >> s); }
    default: return V(raw_in(rng, -4, 4), raw_in(rng, -4, 4), raw_in(rng, -4, 4));
  }
}

void test_dot_cross(void**) {
  SplitMix64 rng{12};
  Worst wd{"dot", 0.5}, wc{"cross", 0.5};
  auto check = [&](const vec3& a, const vec3& b) {
    const i128 ax = a.x.raw, ay = a.y.raw, az = a.z.raw, bx = b.x.raw, by = b.y.raw, bz = b.z.raw;
    expect_rounded(wd, dot(a, b).raw, ax * bx + ay * by + az * bz, 65536, a.x.raw, b.x.raw);
    const vec3 c = cross(a, b);
    expect_rounded(wc, c.x.raw, ay * bz - az * by, 65536, a.y.raw, b.z.raw);
    expect_rounded(wc, c.y.raw, az * bx - ax * bz, 65536, a.z.raw, b.x.raw);
    expect_rounded(wc, c.z.raw, ax * by - ay * bx, 65536, a.x.raw, b.y.raw);
  };
  for (int i = 0; i < 300000; ++i) check(random_vec(rng, i), random_vec(rng, i / 4));
  // Huge components: every sign pattern of +-max and INT32_MIN (the products overflow int64 sums).
  const int32_t big[] = {INT32_MAX, -INT32_MAX, INT32_MIN, INT32_MAX - 1, 1 << 30, 0};
  for (int32_t p : big)
    for (int32_t q : big)
      for (int32_t r : big) {
        check(V(p, q, r), V(p, q, r));
        check(V(p, q, r), V(q, r, p));
        check(V(p, q, r), V(-int64_t(r), p, q));
      }
  wd.finish("random vectors over full/log-uniform/shared-scale/tiny components, +-max edges");
  wc.finish("same inputs as dot");
  const vec3 m = V(INT32_MAX, INT32_MAX, INT32_MAX);
  assert_int_equal(dot(m, m).raw, INT32_MAX);
  assert_int_equal(dot(m, -m).raw, -INT32_MAX);
  assert_int_equal(dot(V(INT32_MIN, INT32_MIN, INT32_MIN), V(INT32_MIN, INT32_MIN, INT32_MIN)).raw, INT32_MAX);
}

void test_length(void**) {
  SplitMix64 rng{13};
  Worst w{"length", 0.5};
  auto check = [&](const vec3& a) {
    const i128 x = a.x.raw, y = a.y.raw, z = a.z.raw;
    expect_rounded_sqrt(w, length(a).raw, x * x + y * y + z * z, a.x.raw, a.y.raw, a.z.raw);
  };
  for (int i = 0; i < 400000; ++i) check(random_vec(rng, i));
  for (int32_t x = -12; x <= 12; ++x)
    for (int32_t y = -12; y <= 12; ++y)
      for (int32_t z = -12; z <= 12; ++z) check(V(x, y, z));
  for (int i = 0; i < 5000; ++i) {
    const int32_t v = log_uniform_raw(rng);
    check(V(v, 0, 0)); check(V(0, v, 0)); check(V(0, 0, v)); check(V(v, v, v)); check(V(v, -v, 1));
  }
  // Near-ties: with r = y^2 + z^2 the vector (r, y, z) has |v|^2 = r^2 + r, just below (r + 1/2)^2,
  // on both the unscaled path (r >= 2^29) and the scaled one.
  for (int i = 0; i < 4000; ++i) {
    const int32_t y = raw_in(rng, 16384, 32767), z = raw_in(rng, 16384, 32767), ys = raw_in(rng, 0, 150), zs = raw_in(rng, 1, 150);
    check(V(y * y + z * z, y, -z));
    check(V(ys, -(ys * ys + zs * zs), zs));
  }
  const int32_t big[] = {INT32_MAX, -INT32_MAX, INT32_MIN, 1 << 30, (1 << 30) - 1, 1 << 29, 3, 0};
  for (int32_t p : big)
    for (int32_t q : big)
      for (int32_t r : big) check(V(p, q, r));
  w.finish("random vectors (4 kinds), all components in [-12, 12]^3, axes, diagonals, huge");
  assert_int_equal(length(vec3{}).raw, 0);
  assert_int_equal(length(V(3 << 16, 4 << 16, 12 << 16)).raw, 13 << 16);
  assert_int_equal(length(V(INT32_MAX, INT32_MAX, 0)).raw, INT32_MAX);  // saturates, never wraps
}

void test_normalize(void**) {
  SplitMix64 rng{14};
  Worst w{"normalize", 0.501};
  auto check = [&](const vec3& a) {
    const double x = a.x.raw, y = a.y.raw, z = a.z.raw, len = std::sqrt(x * x + y * y + z * z);
    const vec3 n = normalize(a);
    if (len == 0) { if (!(n == vec3{})) fail_msg("normalize(0) is not 0"); return; }
    const double e = std::fmax(std::fabs(n.x.raw - x / len * kUlp),
                               std::fmax(std::fabs(n.y.raw - y / len * kUlp), std::fabs(n.z.raw - z / len * kUlp)));
    w.add(e, a.x.raw, a.y.raw, a.z.raw);
  };
  for (int i = 0; i < 400000; ++i) check(random_vec(rng, i));
  for (int32_t x = -6; x <= 6; ++x)
    for (int32_t y = -6; y <= 6; ++y)
      for (int32_t z = -6; z <= 6; ++z) check(V(x, y, z));
  const int32_t big[] = {INT32_MAX, -INT32_MAX, INT32_MIN, 1 << 30, 1, -1, 0};
  for (int32_t p : big)
    for (int32_t q : big)
      for (int32_t r : big) check(V(p, q, r));
  w.finish("random vectors (4 kinds), all components in [-6, 6]^3, huge and mixed");
  assert_true(normalize(vec3{}) == vec3{});
  assert_int_equal(normalize(V(0, 0, INT32_MIN)).z.raw, -65536);
  assert_int_equal(normalize(V(0, 1, 0)).y.raw, 65536);  // the tiniest vector still has unit length
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_add_sub_neg_saturate),
      cmocka_unit_test(test_mul),
      cmocka_unit_test(test_div),
      cmocka_unit_test(test_from_int_ratio),
      cmocka_unit_test(test_isqrt64_and_rounding_helpers),
      cmocka_unit_test(test_mul_high_u64),
      cmocka_unit_test(test_sqrt),
      cmocka_unit_test(test_rsqrt),
      cmocka_unit_test(test_sin_cos),
      cmocka_unit_test(test_atan2),
      cmocka_unit_test(test_exp),
      cmocka_unit_test(test_log),
      cmocka_unit_test(test_dot_cross),
      cmocka_unit_test(test_length),
      cmocka_unit_test(test_normalize),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
