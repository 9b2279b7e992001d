// ns/op of every fx operation next to float and double (libm) on the same inputs, in the same
// run. Each operation maps an input array (4096 values, L1-resident) to an output array. Every
// repetition times the fx, float and double passes one after the other (about 1 ms each), so
// other load on the machine disturbs all three alike; the table shows the medians over the
// repetitions, the medians of the per-repetition ratios, and the fastest repetition of each.
//
// The core is compiled without vector registers, so the loops here are kept scalar too
// (bench/CMakeLists.txt turns off auto-vectorisation): fx, float and double are compared as the
// scalar code the renderer runs, not as SIMD kernels.
//
// Usage: bench_fixed [repetitions]   (default 15)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "device/fixed/fixed.hpp"
#include "tests/support/fixed_double.hpp"
#include "tests/support/splitmix64.hpp"

using furrow::fx;
using furrow::vec3;
using furrow_test::to_fx;

namespace {

constexpr int kN = 4096;

using furrow_test::SplitMix64;
double log_uniform(SplitMix64& rng, double lo, double hi) { return std::exp(rng.uniform(std::log(lo), std::log(hi))); }


// One input set, held in the three representations so every variant sees the same numbers.
struct Inputs {
  std::vector<fx> a, b, c, d, e, f;
  std::vector<float> af, bf, cf, df, ef, ff;
  std::vector<double> ad, bd, cd, dd, ed, fd;
};

template <class Gen>
Inputs make_inputs(Gen&& gen) {
  Inputs in;
  for (int i = 0; i < kN; ++i) {
    double v[6];
    gen(v);
    std::vector<fx>* fxs[] = {&in.a, &in.b, &in.c, &in.d, &in.e, &in.f};
    std::vector<float>* fls[] = {&in.af, &in.bf, &in.cf, &in.df, &in.ef, &in.ff};
    std::vector<double>* dbs[] = {&in.ad, &in.bd, &in.cd, &in.dd, &in.ed, &in.fd};
    for (int k = 0; k < 6; ++k) {
      const fx q = to_fx(v[k]);
      fxs[k]->push_back(q);
      fls[k]->push_back(float(q.raw / 65536.0));  // the fx value, so all three agree
      dbs[k]->push_back(q.raw / 65536.0);
    }
  }
  return in;
}

using Clock = std::chrono::steady_clock;

struct Timing {
  double median, min;
};

struct Measured {
  Timing fx, flt, dbl;
  double fx_over_float, fx_over_double;  // medians of the per-repetition ratios
};

Timing summary(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v.front()};
}

// Times three passes (fx, float, double; each processes kN elements) in turn inside every
// repetition, so a burst of other load on the machine hits all three alike and the ratio of
// the same repetition stays meaningful. Returns ns per element.
template <class A, class B, class C>
Measured time_three(int reps, A&& a, B&& b, C&& c) {
  auto passes_for = [](auto& pass) {
    pass();  // warm caches and branch predictors
    const auto t0 = Clock::now();
    pass();
    const double one = std::chrono::duration<double>(Clock::now() - t0).count();
    return std::max(1, int(1e-3 / std::max(one, 1e-9)));  // about 1 ms per timing
  };
  const int na = passes_for(a), nb = passes_for(b), nc = passes_for(c);
  auto run = [](auto& pass, int n) {
    const auto s = Clock::now();
    for (int p = 0; p < n; ++p) pass();
    return std::chrono::duration<double, std::nano>(Clock::now() - s).count() / (double(n) * kN);
  };
  std::vector<double> ta, tb, tc, rb, rc;
  for (int r = 0; r < reps; ++r) {
    ta.push_back(run(a, na));
    tb.push_back(run(b, nb));
    tc.push_back(run(c, nc));
    rb.push_back(ta.back() / tb.back());
    rc.push_back(ta.back() / tc.back());
  }
  return {summary(ta), summary(tb), summary(tc), summary(rb).median, summary(rc).median};
}

// Results go to memory so nothing is optimised away and no add chain limits the throughput.
std::vector<int32_t> out_i(3 * kN);
std::vector<float> out_f(3 * kN);
std::vector<double> out_d(3 * kN);

template <class T>
void clobber(T* p) { asm volatile("" : : "r"(p) : "memory"); }

// The earlier atan2, kept here as the side-by-side baseline for the current one: 31 CORDIC
// rotations whose direction is a branch on the sign of y.
fx atan2_cordic31_branching(fx fy, fx fx_) {
  static constexpr int64_t table[31] = {
      843314857, 497837829, 263043837, 133525159, 67021687, 33543516, 16775851, 8388437,
      4194283,   2097149,   1048576,   524288,    262144,   131072,   65536,    32768,
      16384,     8192,      4096,      2048,      1024,     512,      256,      128,
      64,        32,        16,        8,         4,        2,        1};
  int64_t x = fx_.raw, y = fy.raw;
  if (x == 0 && y == 0) return fx{};
  int64_t angle = 0;
  if (x < 0) {
    const int64_t t = x;
    if (y >= 0) { x = y; y = -t; angle = furrow::q30_half_pi; }
    else { x = -y; y = t; angle = -furrow::q30_half_pi; }
  }
  const uint64_t m = uint64_t(x > (y < 0 ? -y : y) ? x : (y < 0 ? -y : y));
  const int hb = 63 - __builtin_clzll(m);
  if (hb < 28) { x *= int64_t(1) << (28 - hb); y *= int64_t(1) << (28 - hb); }
  else if (hb > 28) { x >>= (hb - 28); y >>= (hb - 28); }
  for (int i = 0; i < 31; ++i) {
    const int64_t xs = x >> i, ys = y >> i;
    if (y > 0) { x += ys; y -= xs; angle += table[i]; }
    else if (y < 0) { x -= ys; y += xs; angle -= table[i]; }
    else break;
  }
  return fx::saturate(angle >= 0 ? (angle + (1 << 13)) >> 14 : -((-angle + (1 << 13)) >> 14));
}

struct Row {
  const char* name;
  const char* inputs;
  Measured m;
};
std::vector<Row> rows;

// Unary op: F maps fx -> fx, G float -> float, H double -> double.
template <class F, class G, class H>
void unary(const char* name, const char* what, const Inputs& in, int reps, F f, G g, H h) {
  rows.push_back({name, what, time_three(reps,
      [&] { for (int i = 0; i < kN; ++i) out_i[i] = f(in.a[i]).raw; clobber(out_i.data()); },
      [&] { for (int i = 0; i < kN; ++i) out_f[i] = g(in.af[i]); clobber(out_f.data()); },
      [&] { for (int i = 0; i < kN; ++i) out_d[i] = h(in.ad[i]); clobber(out_d.data()); })});
}

template <class F, class G, class H>
void binary(const char* name, const char* what, const Inputs& in, int reps, F f, G g, H h) {
  rows.push_back({name, what, time_three(reps,
      [&] { for (int i = 0; i < kN; ++i) out_i[i] = f(in.a[i], in.b[i]).raw; clobber(out_i.data()); },
      [&] { for (int i = 0; i < kN; ++i) out_f[i] = g(in.af[i], in.bf[i]); clobber(out_f.data()); },
      [&] { for (int i = 0; i < kN; ++i) out_d[i] = h(in.ad[i], in.bd[i]); clobber(out_d.data()); })});
}

template <class T>
struct V3 { T x, y, z; };

template <class T>
V3<T> load(const std::vector<T>& x, const std::vector<T>& y, const std::vector<T>& z, int i) { return {x[i], y[i], z[i]}; }
vec3 load_fx(const Inputs& in, int i) { return {in.a[i], in.b[i], in.c[i]}; }
vec3 load_fx2(const Inputs& in, int i) { return {in.d[i], in.e[i], in.f[i]}; }

template <class T>
T dot3(V3<T> a, V3<T> b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T>
V3<T> cross3(V3<T> a, V3<T> b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
float length3(V3<float> a) { return std::sqrt(dot3(a, a)); }
double length3(V3<double> a) { return std::sqrt(dot3(a, a)); }
template <class T>
V3<T> normalize3(V3<T> a) {
  const T l = std::sqrt(dot3(a, a));
  if (l == T(0)) return {T(0), T(0), T(0)};
  const T s = T(1) / l;
  return {a.x * s, a.y * s, a.z * s};
}

template <class V>
void store3(int32_t* out, int i, const V& v) { out[3 * i] = v.x.raw; out[3 * i + 1] = v.y.raw; out[3 * i + 2] = v.z.raw; }
template <class T>
void store3(T* out, int i, const V3<T>& v) { out[3 * i] = v.x; out[3 * i + 1] = v.y; out[3 * i + 2] = v.z; }

void vector_ops(const Inputs& in, int reps) {
  const char* what = "components uniform in [-4, 4]";
  auto a_f = [&](int i) { return load(in.af, in.bf, in.cf, i); };
  auto b_f = [&](int i) { return load(in.df, in.ef, in.ff, i); };
  auto a_d = [&](int i) { return load(in.ad, in.bd, in.cd, i); };
  auto b_d = [&](int i) { return load(in.dd, in.ed, in.fd, i); };
  rows.push_back({"dot", what, time_three(reps,
      [&] { for (int i = 0; i < kN; ++i) out_i[i] = dot(load_fx(in, i), load_fx2(in, i)).raw; clobber(out_i.data()); },
      [&] { for (int i = 0; i < kN; ++i) out_f[i] = dot3(a_f(i), b_f(i)); clobber(out_f.data()); },
      [&] { for (int i = 0; i < kN; ++i) out_d[i] = dot3(a_d(i), b_d(i)); clobber(out_d.data()); })});
  rows.push_back({"cross", what, time_three(reps,
      [&] { for (int i = 0; i < kN; ++i) store3(out_i.data(), i, cross(load_fx(in, i), load_fx2(in, i))); clobber(out_i.data()); },
      [&] { for (int i = 0; i < kN; ++i) store3(out_f.data(), i, cross3(a_f(i), b_f(i))); clobber(out_f.data()); },
      [&] { for (int i = 0; i < kN; ++i) store3(out_d.data(), i, cross3(a_d(i), b_d(i))); clobber(out_d.data()); })});
  rows.push_back({"length", what, time_three(reps,
      [&] { for (int i = 0; i < kN; ++i) out_i[i] = length(load_fx(in, i)).raw; clobber(out_i.data()); },
      [&] { for (int i = 0; i < kN; ++i) out_f[i] = length3(a_f(i)); clobber(out_f.data()); },
      [&] { for (int i = 0; i < kN; ++i) out_d[i] = length3(a_d(i)); clobber(out_d.data()); })});
  rows.push_back({"normalize", what, time_three(reps,
      [&] { for (int i = 0; i < kN; ++i) store3(out_i.data(), i, normalize(load_fx(in, i))); clobber(out_i.data()); },
      [&] { for (int i = 0; i < kN; ++i) store3(out_f.data(), i, normalize3(a_f(i))); clobber(out_f.data()); },
      [&] { for (int i = 0; i < kN; ++i) store3(out_d.data(), i, normalize3(a_d(i))); clobber(out_d.data()); })});
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 15;
  constexpr double pi = std::numbers::pi;
  SplitMix64 rng{2024};

  const Inputs pairs = make_inputs([&](double* v) {
    for (int k = 0; k < 6; ++k) v[k] = (rng.next() & 1 ? 1 : -1) * log_uniform(rng, 1.0 / 256, 128);
  });
  const Inputs positive = make_inputs([&](double* v) { for (int k = 0; k < 6; ++k) v[k] = log_uniform(rng, 1.0 / 4096, 16384); });
  const Inputs angles = make_inputs([&](double* v) { for (int k = 0; k < 6; ++k) v[k] = rng.uniform(-2 * pi, 2 * pi); });
  const Inputs exps = make_inputs([&](double* v) { for (int k = 0; k < 6; ++k) v[k] = rng.uniform(-11, 10); });
  const Inputs coords = make_inputs([&](double* v) { for (int k = 0; k < 6; ++k) v[k] = rng.uniform(-4, 4); });

  const char* signed_lu = "+-[2^-8, 2^7] log-uniform";
  const char* positive_lu = "[2^-12, 2^14] log-uniform";
  binary("add", signed_lu, pairs, reps, [](fx a, fx b) { return a + b; }, [](float a, float b) { return a + b; },
         [](double a, double b) { return a + b; });
  binary("mul", signed_lu, pairs, reps, [](fx a, fx b) { return a * b; }, [](float a, float b) { return a * b; },
         [](double a, double b) { return a * b; });
  binary("div", signed_lu, pairs, reps, [](fx a, fx b) { return a / b; }, [](float a, float b) { return a / b; },
         [](double a, double b) { return a / b; });
  unary("sqrt", positive_lu, positive, reps, [](fx a) { return furrow::sqrt(a); }, [](float a) { return std::sqrt(a); },
        [](double a) { return std::sqrt(a); });
  unary("rsqrt", positive_lu, positive, reps, [](fx a) { return furrow::rsqrt(a); },
        [](float a) { return 1.0f / std::sqrt(a); }, [](double a) { return 1.0 / std::sqrt(a); });
  unary("sin", "[-2pi, 2pi] uniform", angles, reps, [](fx a) { return furrow::sin(a); }, [](float a) { return std::sin(a); },
        [](double a) { return std::sin(a); });
  unary("cos", "[-2pi, 2pi] uniform", angles, reps, [](fx a) { return furrow::cos(a); }, [](float a) { return std::cos(a); },
        [](double a) { return std::cos(a); });
  unary("sincos (sum)", "[-2pi, 2pi] uniform", angles, reps,
        [](fx a) { fx s, c; furrow::sincos(a, s, c); return s + c; },
        [](float a) { return std::sin(a) + std::cos(a); }, [](double a) { return std::sin(a) + std::cos(a); });
  binary("atan2", signed_lu, pairs, reps, [](fx y, fx x) { return furrow::atan2(y, x); },
         [](float y, float x) { return std::atan2(y, x); }, [](double y, double x) { return std::atan2(y, x); });
  binary("atan2, 31-step branching CORDIC", signed_lu, pairs, reps, atan2_cordic31_branching,
         [](float y, float x) { return std::atan2(y, x); }, [](double y, double x) { return std::atan2(y, x); });
  unary("exp", "[-11, 10] uniform", exps, reps, [](fx a) { return furrow::exp(a); }, [](float a) { return std::exp(a); },
        [](double a) { return std::exp(a); });
  unary("log", positive_lu, positive, reps, [](fx a) { return furrow::log(a); }, [](float a) { return std::log(a); },
        [](double a) { return std::log(a); });
  vector_ops(coords, reps);

  long long check = 0;
  for (int i = 0; i < kN; ++i) check += out_i[i] + int64_t(out_f[i]) + int64_t(out_d[i]);
  printf("bench_fixed: %d values per pass, %d repetitions, ns per operation (checksum %lld)\n\n", kN, reps, check);
  printf("| operation | inputs | fx ns | float ns | double ns | fx / float | fx / double | fastest fx / float / double |\n");
  printf("|---|---|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows)
    printf("| %s | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f / %.2f / %.2f |\n", r.name, r.inputs, r.m.fx.median,
           r.m.flt.median, r.m.dbl.median, r.m.fx_over_float, r.m.fx_over_double, r.m.fx.min, r.m.flt.min, r.m.dbl.min);
  return 0;
}
