// Volumes: voxel-grid sampling and its Lipschitz bound, the .fvol file against truncation and
// corruption, the analytic objects and their gradients, the seashell (against a double-precision
// reference, its Lipschitz bound, its bounds, its shape), value noise and the builtin models.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

extern "C" {
#include <cmocka.h>
}

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

#include "device/volume/fast_sqrt.hpp"
#include "device/volume/volume.hpp"
#include "tests/support/splitmix64.hpp"
#include "tests/support/volume_reference.hpp"

using namespace furrow;
using furrow_test::SplitMix64;
using reference::D3;
using reference::to_d;
using reference::to_fx;

// Counts heap allocations so the parser can be shown to reject absurd headers before allocating.
static size_t g_allocations = 0;
void* operator new(size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

namespace {

double dist(const vec3& a, const vec3& b) { return reference::len(to_d(a) - to_d(b)); }
constexpr double ulp = 1.0 / 65536.0;

// Largest |f(a) - f(b)| - L |a - b| over random pairs: must not exceed a few ulp of rounding.
// Pairs are short (where a discontinuity shows) and long, around `centre` within `radius`.
double lipschitz_excess(const Field& f, D3 centre, double radius, int pairs, uint64_t seed, double* worst_slope = nullptr) {
  SplitMix64 rng{seed};
  const double lip = to_d(f.lipschitz());
  double excess = -1e9, slope = 0;
  for (int i = 0; i < pairs; ++i) {
    const D3 a = centre + D3{rng.uniform(-radius, radius), rng.uniform(-radius, radius), rng.uniform(-radius, radius)};
    const double scale = (i % 3 == 0) ? 0.5 : (i % 3 == 1 ? 0.01 : 0.0005);
    const D3 b = a + D3{rng.uniform(-scale, scale), rng.uniform(-scale, scale), rng.uniform(-scale, scale)};
    const vec3 fa = to_fx(a), fb = to_fx(b);
    const double d = dist(fa, fb);
    const double df = std::fabs(to_d(f.value(fa)) - to_d(f.value(fb)));
    excess = std::max(excess, df - lip * d);
    if (d > 1e-3) slope = std::max(slope, df / d);
  }
  if (worst_slope != nullptr) *worst_slope = slope;
  return excess;
}

// The guarantee a sphere tracer relies on: from any point p outside (f > 0), no surface lies
// within f(p) / L, so every point of a step that long in any direction is still outside.
// Returns the most negative value found on such steps (>= -rounding when the bound is honest).
double marcher_overshoot(const Field& f, D3 centre, double radius, int steps, uint64_t seed) {
  SplitMix64 rng{seed};
  const double lip = to_d(f.lipschitz());
  double worst = 0;
  for (int i = 0; i < steps; ++i) {
    const D3 p = centre + D3{rng.uniform(-radius, radius), rng.uniform(-radius, radius), rng.uniform(-radius, radius)};
    const double v = to_d(f.value(to_fx(p)));
    if (v <= 0) continue;
    const D3 dir = reference::unit(D3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
    for (int k = 1; k <= 16; ++k) worst = std::min(worst, to_d(f.value(to_fx(p + dir * (v / lip * k / 16)))));
  }
  return worst;
}

// ---------------------------------------------------------------------------------------------
// Voxel grids

VoxelGrid linear_grid(double a, double b, double c, double d) {
  const vec3 origin{to_fx(-1.0), to_fx(-0.5), to_fx(-0.25)};
  VoxelGrid g(9, 7, 5, origin, fx::ratio(1, 4), fx{});
  for (uint32_t k = 0; k < 5; ++k)
    for (uint32_t j = 0; j < 7; ++j)
      for (uint32_t i = 0; i < 9; ++i) {
        const double x = -1.0 + 0.25 * i, y = -0.5 + 0.25 * j, z = -0.25 + 0.25 * k;
        g.at(i, j, k) = to_fx(a * x + b * y + c * z + d);
      }
  g.update_lipschitz();
  return g;
}

void test_grid_reproduces_linear_function(void**) {
  const double a = 0.7, b = -1.3, c = 0.45, d = 0.1;
  const VoxelGrid g = linear_grid(a, b, c, d);
  SplitMix64 rng{1};
  double worst_value = 0, worst_grad = 0;
  for (int n = 0; n < 20000; ++n) {
    const D3 p{rng.uniform(-1.0, 1.0), rng.uniform(-0.5, 1.0), rng.uniform(-0.25, 0.75)};
    const vec3 q = to_fx(p);
    const D3 pq = to_d(q);
    const double expect = a * pq.x + b * pq.y + c * pq.z + d;
    worst_value = std::max(worst_value, std::fabs(to_d(g.value(q)) - expect));
    const vec3 gr = g.gradient(q);
    worst_grad = std::max({worst_grad, std::fabs(to_d(gr.x) - a), std::fabs(to_d(gr.y) - b), std::fabs(to_d(gr.z) - c)});
  }
  std::printf("linear field: worst value error %.2f ulp, worst gradient error %.2f ulp\n", worst_value / ulp, worst_grad / ulp);
  // Samples are rounded to Q16 (0.5 ulp) and each of the 7 lerps rounds once more.
  assert_true(worst_value <= 4 * ulp);
  // A slope from rounded samples 1/4 apart: up to 1 ulp / 0.25 plus the lerp rounding.
  assert_true(worst_grad <= 8 * ulp);
  // The bound is the slope's length (plus its small margin), and outside it is sqrt(1 + face^2).
  const double slope = std::sqrt(a * a + b * b + c * c);
  const double face = std::sqrt(std::max({b * b + c * c, a * a + c * c, a * a + b * b}));
  const double expect_l = std::max(slope, std::sqrt(1 + face * face));
  assert_true(to_d(g.lipschitz()) >= expect_l - 1e-4);
  assert_true(to_d(g.lipschitz()) <= expect_l * 1.01);
}

void test_grid_nodes_equal_samples(void**) {
  VoxelGrid g(6, 5, 4, {to_fx(0.3), to_fx(-0.7), to_fx(0.05)}, fx::ratio(3, 16), fx{});
  SplitMix64 rng{2};
  for (fx& s : const_cast<std::vector<fx>&>(g.samples())) s = fx::from_raw(int32_t(rng.next() % 200000) - 100000);
  g.update_lipschitz();
  for (uint32_t k = 0; k < 4; ++k)
    for (uint32_t j = 0; j < 5; ++j)
      for (uint32_t i = 0; i < 6; ++i) {
        const vec3 p{fx::from_raw(g.origin().x.raw + int32_t(i) * g.cell().raw),
                     fx::from_raw(g.origin().y.raw + int32_t(j) * g.cell().raw),
                     fx::from_raw(g.origin().z.raw + int32_t(k) * g.cell().raw)};
        assert_int_equal(g.value(p).raw, g.at(i, j, k).raw);
      }
  // Random samples: the bound must be honest for the interpolant wherever a marcher steps.
  const Box b = g.bounds();
  const D3 centre = to_d(b.center());
  assert_true(marcher_overshoot(g, centre, 1.5, 60000, 3) >= -4 * ulp);
  // With no solid cell (all samples positive) the bound holds for any pair of points.
  for (fx& s : const_cast<std::vector<fx>&>(g.samples())) s = fabs(s) + fx::from_raw(1);
  g.update_lipschitz();
  assert_true(lipschitz_excess(g, centre, 1.0, 60000, 3) <= 4 * ulp);
}

// Solid cells are left out of the bound: a distance field's kink at the centre of a sphere does
// not slow the marcher down, and a bound that ignored an outside cell would be caught.
void test_grid_bound_ignores_solid_cells(void**) {
  VoxelGrid g(9, 9, 9, {to_fx(-1.0), to_fx(-1.0), to_fx(-1.0)}, fx::ratio(1, 4), fx{});
  for (uint32_t k = 0; k < 9; ++k)
    for (uint32_t j = 0; j < 9; ++j)
      for (uint32_t i = 0; i < 9; ++i) g.at(i, j, k) = to_fx(reference::len(D3{-1.0 + i / 4.0, -1.0 + j / 4.0, -1.0 + k / 4.0}) - 0.9);
  g.update_lipschitz();
  const double kinked = to_d(g.lipschitz());
  // The centre node's kink (slopes of 1 along all three axes) lives in solid cells only.
  assert_true(kinked < 1.5);
  // A steep jump in a cell that touches the outside must raise the bound.
  g.at(8, 8, 8) = to_fx(3.0);
  g.update_lipschitz();
  assert_true(to_d(g.lipschitz()) > (3.0 - 1.0) / 0.25);
}

void test_grid_outside_continues_towards_grid(void**) {
  const VoxelGrid g = linear_grid(0.0, 0.0, 0.0, 0.2);  // constant 0.2 inside the box
  // Outside: distance to the box plus the clamped sample.
  const vec3 p{to_fx(3.0), to_fx(0.25), to_fx(0.0)};
  assert_true(std::fabs(to_d(g.value(p)) - (2.2)) <= 2 * ulp);
  const vec3 corner{to_fx(-2.0), to_fx(-1.5), to_fx(-1.25)};
  assert_true(std::fabs(to_d(g.value(corner)) - (0.2 + std::sqrt(3.0))) <= 2 * ulp);
  // The gradient outside points away from the box, so a marcher walks back along -grad.
  const vec3 gr = g.gradient(p);
  assert_true(std::fabs(to_d(gr.x) - 1.0) <= 2 * ulp);
  assert_true(std::fabs(to_d(gr.y)) <= 2 * ulp && std::fabs(to_d(gr.z)) <= 2 * ulp);
  // Values fall monotonically along a ray towards the grid.
  fx last = fx::max();
  for (int i = 0; i <= 40; ++i) {
    const fx v = g.value({to_fx(8.0 - 0.2 * i), to_fx(0.1), to_fx(0.2)});
    assert_true(v <= last);
    last = v;
  }
}

// A sphere's distance sampled on a grid: an honest bound close to 1, and a ray marcher stepping
// f / L from outside never jumps past the interpolant's surface.
void test_grid_sphere_marching(void**) {
  const uint32_t n = 33;
  const fx cell = fx::ratio(1, 16);
  VoxelGrid g(n, n, n, {to_fx(-1.0), to_fx(-1.0), to_fx(-1.0)}, cell, fx{});
  for (uint32_t k = 0; k < n; ++k)
    for (uint32_t j = 0; j < n; ++j)
      for (uint32_t i = 0; i < n; ++i) {
        const D3 p{-1.0 + i / 16.0, -1.0 + j / 16.0, -1.0 + k / 16.0};
        g.at(i, j, k) = to_fx(reference::len(p) - 0.7);
      }
  g.update_lipschitz();
  const double lip = to_d(g.lipschitz());
  std::printf("sphere grid: lipschitz %.4f\n", lip);
  assert_true(lip >= 1.0 && lip < 1.45);  // the kink at the centre node is in solid cells
  assert_true(marcher_overshoot(g, {0, 0, 0}, 2.0, 60000, 4) >= -4 * ulp);
  SplitMix64 rng{5};
  for (int r = 0; r < 300; ++r) {
    const D3 dir = reference::unit(D3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
    const D3 origin = dir * 3.0;
    // March inwards; at every step the sign must still be positive until we stop.
    double t = 0;
    int steps = 0;
    while (steps < 400) {
      const fx v = g.value(to_fx(origin - dir * t));
      assert_true(v.raw > -4);  // never past the surface
      if (v.raw < 16) break;
      t += to_d(v) / lip;
      ++steps;
    }
    assert_true(steps < 400);
    assert_true(std::fabs(t - 2.3) < 0.01);  // the interpolated sphere is within a cell's error
  }
}

// ---------------------------------------------------------------------------------------------
// .fvol

VoxelGrid small_grid() {
  VoxelGrid g(5, 4, 3, {to_fx(-0.5), to_fx(-0.25), to_fx(0.125)}, fx::ratio(1, 8), fx{});
  SplitMix64 rng{6};
  for (fx& s : const_cast<std::vector<fx>&>(g.samples())) s = fx::from_raw(int32_t(rng.next() % 40000) - 20000);
  g.update_lipschitz();
  return g;
}

void put32(std::vector<uint8_t>& b, size_t off, uint32_t v) {
  const uint8_t le[4] = {uint8_t(v), uint8_t(v >> 8), uint8_t(v >> 16), uint8_t(v >> 24)};
  if (off + 4 <= b.size()) std::copy(le, le + 4, b.begin() + long(off));
}
void fix_header_crc(std::vector<uint8_t>& b) { put32(b, 60, crc32(b.data(), 60)); }

void test_crc32_check_value(void**) {
  const char* s = "123456789";
  assert_int_equal(crc32(reinterpret_cast<const uint8_t*>(s), 9), 0xCBF43926u);  // the standard check
  // Chaining: the CRC of a concatenation continues from the first part's CRC.
  const uint32_t part = crc32(reinterpret_cast<const uint8_t*>(s), 4);
  assert_int_equal(crc32(reinterpret_cast<const uint8_t*>(s) + 4, 5, part), 0xCBF43926u);
}

void test_fvol_round_trip(void**) {
  const VoxelGrid g = small_grid();
  std::vector<uint8_t> bytes;
  g.serialize(bytes);
  assert_int_equal(bytes.size(), fvol_header_size + 5 * 4 * 3 * 4);
  assert_memory_equal(bytes.data(), "FVOL\r\n\x1a\n", 8);
  assert_int_equal(bytes[8], 2);  // version, little-endian
  assert_int_equal(bytes[48], 1);  // sample format: the field alone
  VoxelGrid back;
  assert_int_equal(int(VoxelGrid::parse(bytes.data(), bytes.size(), back)), int(FvolError::ok));
  assert_int_equal(back.nx(), 5);
  assert_int_equal(back.ny(), 4);
  assert_int_equal(back.nz(), 3);
  assert_true(back.origin() == g.origin());
  assert_true(back.cell() == g.cell());
  assert_true(back.lipschitz() == g.lipschitz());
  assert_true(back.samples() == g.samples());
  std::vector<uint8_t> again;
  back.serialize(again);
  assert_true(again == bytes);
  // A writer's more cautious bound survives; a bolder one is overridden by the samples.
  std::vector<uint8_t> cautious = bytes;
  put32(cautious, 44, uint32_t(g.lipschitz().raw * 3));
  fix_header_crc(cautious);
  assert_int_equal(int(VoxelGrid::parse(cautious.data(), cautious.size(), back)), int(FvolError::ok));
  assert_int_equal(back.lipschitz().raw, g.lipschitz().raw * 3);
  std::vector<uint8_t> bold = bytes;
  put32(bold, 44, 1);
  fix_header_crc(bold);
  assert_int_equal(int(VoxelGrid::parse(bold.data(), bold.size(), back)), int(FvolError::ok));
  assert_int_equal(back.lipschitz().raw, g.lipschitz().raw);
}

// Version 1 files (no band, written before the band existed) still read as they did.
void test_fvol_version_1_still_read(void**) {
  const VoxelGrid g = small_grid();
  std::vector<uint8_t> bytes;
  g.serialize(bytes);
  put32(bytes, 8, 1);
  fix_header_crc(bytes);
  VoxelGrid back;
  assert_int_equal(int(VoxelGrid::parse(bytes.data(), bytes.size(), back)), int(FvolError::ok));
  assert_true(back.samples() == g.samples());
  assert_false(back.has_band());
  // Version 1 has no band format.
  std::vector<uint8_t> banded;
  VoxelGrid b = small_grid();
  b.add_band(fx::from_int(-1));
  b.serialize(banded);
  put32(banded, 8, 1);
  fix_header_crc(banded);
  assert_int_equal(int(VoxelGrid::parse(banded.data(), banded.size(), back)), int(FvolError::bad_header));
}

// The band travels with the samples: format 2, twice the payload, the same values back, and the
// field is max(field, band) wherever the band is the larger.
void test_fvol_band_round_trip(void**) {
  VoxelGrid g = small_grid();
  g.add_band(fx{});
  for (uint32_t k = 0; k < g.nz(); ++k)
    for (uint32_t j = 0; j < g.ny(); ++j)
      for (uint32_t i = 0; i < g.nx(); ++i) g.band_at(i, j, k) = fx::from_raw(int32_t(i * 9000) - 15000);
  g.update_lipschitz();
  std::vector<uint8_t> bytes;
  g.serialize(bytes);
  assert_int_equal(bytes.size(), fvol_header_size + 2 * 5 * 4 * 3 * 4);
  assert_int_equal(bytes[48], 2);
  VoxelGrid back;
  assert_int_equal(int(VoxelGrid::parse(bytes.data(), bytes.size(), back)), int(FvolError::ok));
  assert_true(back.has_band());
  assert_true(back.band() == g.band());
  assert_true(back.samples() == g.samples());
  assert_true(back.lipschitz() == g.lipschitz());
  for (uint32_t k = 0; k < g.nz(); ++k)
    for (uint32_t j = 0; j < g.ny(); ++j)
      for (uint32_t i = 0; i < g.nx(); ++i) {
        const vec3 p = g.origin() + vec3{g.cell() * int32_t(i), g.cell() * int32_t(j), g.cell() * int32_t(k)};
        assert_int_equal(back.value(p).raw, fmax(g.at(i, j, k), g.band_at(i, j, k)).raw);
        assert_int_equal(back.node_value(i, j, k).raw, fmax(g.at(i, j, k), g.band_at(i, j, k)).raw);
      }
  // Every truncation of a banded file is still "truncated".
  for (size_t n = 0; n < bytes.size(); n += 7) {
    std::vector<uint8_t> part(bytes.begin(), bytes.begin() + long(n));
    assert_int_equal(int(VoxelGrid::parse(n ? part.data() : nullptr, n, back)), int(FvolError::truncated));
  }
}

void test_fvol_every_truncation(void**) {
  const VoxelGrid g = small_grid();
  std::vector<uint8_t> bytes;
  g.serialize(bytes);
  VoxelGrid out(2, 2, 2, {}, fx::from_int(1), fx::from_int(7));
  for (size_t n = 0; n < bytes.size(); ++n) {
    // A copy of exactly n bytes, so reading past it is caught by the sanitizer.
    std::vector<uint8_t> part(bytes.begin(), bytes.begin() + long(n));
    const FvolError e = VoxelGrid::parse(n ? part.data() : nullptr, n, out);
    if (e != FvolError::truncated) std::printf("length %zu: %s\n", n, fvol_error_text(e));
    assert_int_equal(int(e), int(FvolError::truncated));
    assert_int_equal(out.nx(), 2);  // left unchanged
    assert_int_equal(out.at(0, 0, 0).raw, fx::from_int(7).raw);
  }
  std::vector<uint8_t> longer = bytes;
  longer.push_back(0);
  assert_int_equal(int(VoxelGrid::parse(longer.data(), longer.size(), out)), int(FvolError::trailing_data));
}

void test_fvol_flipped_bytes(void**) {
  const VoxelGrid g = small_grid();
  std::vector<uint8_t> bytes;
  g.serialize(bytes);
  VoxelGrid out;
  for (size_t i = 0; i < bytes.size(); ++i) {
    for (uint8_t mask : {uint8_t(0x01), uint8_t(0x80), uint8_t(0xff)}) {
      std::vector<uint8_t> bad = bytes;
      bad[i] ^= mask;
      const FvolError e = VoxelGrid::parse(bad.data(), bad.size(), out);
      const FvolError expect = i < 8 ? FvolError::bad_magic : (i < 64 ? FvolError::header_checksum : FvolError::payload_checksum);
      if (e != expect) std::printf("byte %zu mask %02x: %s\n", i, mask, fvol_error_text(e));
      assert_int_equal(int(e), int(expect));
    }
  }
}

void test_fvol_bad_headers(void**) {
  const VoxelGrid g = small_grid();
  std::vector<uint8_t> bytes;
  g.serialize(bytes);
  VoxelGrid out;
  auto with = [&](size_t off, uint32_t v) {
    std::vector<uint8_t> b = bytes;
    put32(b, off, v);
    fix_header_crc(b);
    return b;
  };
  auto parse = [&](const std::vector<uint8_t>& b) { return int(VoxelGrid::parse(b.data(), b.size(), out)); };
  std::vector<uint8_t> magic = bytes;
  magic[0] = 'P';
  assert_int_equal(parse(magic), int(FvolError::bad_magic));
  const char* text = "P6\n5 4\n255\n";
  assert_int_equal(int(VoxelGrid::parse(reinterpret_cast<const uint8_t*>(text), std::strlen(text), out)), int(FvolError::bad_magic));
  assert_int_equal(parse(with(8, 3)), int(FvolError::bad_version));
  assert_int_equal(parse(with(8, 0)), int(FvolError::bad_version));
  assert_int_equal(parse(with(48, 3)), int(FvolError::bad_header));    // sample format
  assert_int_equal(parse(with(12, 65)), int(FvolError::bad_header));   // header size
  assert_int_equal(parse(with(48, 2)), int(FvolError::bad_header));    // a band, but no band samples
  assert_int_equal(parse(with(40, 0)), int(FvolError::bad_header));    // cell
  assert_int_equal(parse(with(40, 0x80000000u)), int(FvolError::bad_header));
  assert_int_equal(parse(with(44, 0)), int(FvolError::bad_header));    // lipschitz
  assert_int_equal(parse(with(52, 12)), int(FvolError::bad_header));   // payload size
  assert_int_equal(parse(with(28, 0x7fffc000u)), int(FvolError::bad_header));  // box overflows fx

  // Absurd dimensions are refused from the header alone: no allocation, no read past it.
  std::vector<uint8_t> header(bytes.begin(), bytes.begin() + 64);
  auto header_with_dims = [&](uint32_t nx, uint32_t ny, uint32_t nz) {
    std::vector<uint8_t> h = header;
    put32(h, 16, nx); put32(h, 20, ny); put32(h, 24, nz);
    put32(h, 52, uint32_t(uint64_t(nx) * ny * nz * 4));
    fix_header_crc(h);
    return h;
  };
  const struct { uint32_t nx, ny, nz; FvolError e; } cases[] = {
      {0, 4, 3, FvolError::bad_header},       {5, 0, 3, FvolError::bad_header},
      {5, 4, 0, FvolError::bad_header},       {1, 4, 3, FvolError::bad_header},
      {1025, 4, 3, FvolError::bad_header},    {5, 4, 0xffffffffu, FvolError::bad_header},
      {1024, 1024, 1024, FvolError::too_large}, {1024, 1024, 257, FvolError::too_large},
      {1024, 1024, 200, FvolError::truncated},  // plausible: only then is the payload missing
  };
  for (const auto& c : cases) {
    const std::vector<uint8_t> h = header_with_dims(c.nx, c.ny, c.nz);
    const size_t before = g_allocations;
    const FvolError e = VoxelGrid::parse(h.data(), h.size(), out);
    assert_int_equal(g_allocations, before);
    assert_int_equal(int(e), int(c.e));
  }
}

void test_fvol_garbage_never_crashes(void**) {
  SplitMix64 rng{8};
  VoxelGrid out;
  const VoxelGrid g = small_grid();
  std::vector<uint8_t> good;
  g.serialize(good);
  for (int n = 0; n < 3000; ++n) {
    std::vector<uint8_t> b;
    if (n % 2 == 0) {
      b.resize(rng.next() % 400);
      for (uint8_t& c : b) c = uint8_t(rng.next());
      if (b.size() >= 8 && n % 4 == 0) std::memcpy(b.data(), "FVOL\r\n\x1a\n", 8);
    } else {
      // Valid header checksum over random header fields: exercises every validation path.
      b = good;
      for (size_t i = 8; i < 60; ++i) if (rng.next() % 8 == 0) b[i] = uint8_t(rng.next());
      fix_header_crc(b);
      b.resize(rng.next() % (b.size() + 1));
    }
    const FvolError e = VoxelGrid::parse(b.data(), b.size(), out);
    assert_non_null(fvol_error_text(e));
  }
}

void test_fvol_error_texts(void**) {
  for (int e = 0; e <= int(FvolError::trailing_data); ++e) {
    const char* t = fvol_error_text(FvolError(e));
    assert_non_null(t);
    assert_true(std::strlen(t) > 1);
    for (int f = 0; f < e; ++f) assert_true(std::strcmp(t, fvol_error_text(FvolError(f))) != 0);
  }
}

// ---------------------------------------------------------------------------------------------
// Analytic objects

void test_sphere_torus_values_and_gradients(void**) {
  const Sphere sphere({to_fx(0.1), to_fx(-0.2), to_fx(0.3)}, to_fx(0.6));
  const Torus torus({to_fx(0.1), to_fx(-0.2), to_fx(0.3)}, to_fx(0.62), to_fx(0.26));
  SplitMix64 rng{9};
  double worst_sv = 0, worst_sg = 0, worst_tv = 0, worst_tg = 0;
  for (int n = 0; n < 20000; ++n) {
    const vec3 p = to_fx(D3{rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5)});
    const D3 d = to_d(p) - D3{0.1, -0.2, 0.3};
    worst_sv = std::max(worst_sv, std::fabs(to_d(sphere.value(p)) - (reference::len(d) - 0.6)));
    const D3 sn = reference::unit(d), sg = to_d(sphere.gradient(p));
    worst_sg = std::max(worst_sg, reference::len(sg - sn));
    const double ring = std::hypot(d.x, d.z);
    worst_tv = std::max(worst_tv, std::fabs(to_d(torus.value(p)) - (std::hypot(ring - 0.62, d.y) - 0.26)));
    const D3 tn = reference::unit(D3{d.x / ring * (ring - 0.62), d.y, d.z / ring * (ring - 0.62)});
    worst_tg = std::max(worst_tg, reference::len(to_d(torus.gradient(p)) - tn));
  }
  assert_true(worst_sv <= 2 * ulp && worst_tv <= 3 * ulp);
  assert_true(worst_sg <= 1e-3 && worst_tg <= 1e-3);
  assert_true(lipschitz_excess(sphere, {0, 0, 0}, 1.5, 20000, 10) <= 3 * ulp);
  assert_true(lipschitz_excess(torus, {0, 0, 0}, 1.5, 20000, 11) <= 3 * ulp);
}

// The fields' shared square root: within 0.5 + 6e-7 * root of the exact one (against isqrt64
// on values of every magnitude, bucket edges included), and fast_sqrt_recip gives the same
// root and a reciprocal good to 2e-6.
void test_fast_sqrt(void**) {
  using volume_detail::fast_sqrt;
  using volume_detail::fast_sqrt_recip;
  SplitMix64 rng{30};
  double worst_rel = 0, worst_recip = 0;
  auto check = [&](uint64_t v) {
    const uint64_t r = fast_sqrt(v);
    const double exact = std::sqrt(double(v));
    const double err = std::fabs(double(r) - exact);
    if (err > 0.5 + 6e-7 * exact + 1e-9 * exact) fail_msg("fast_sqrt(%llu) = %llu, exact %.3f", (unsigned long long)v, (unsigned long long)r, exact);
    if (exact > 1e6) worst_rel = std::max(worst_rel, err / exact);
    if (v == 0) return;
    const auto sr = fast_sqrt_recip(v);
    assert_true(sr.root == r);
    const double recip = double(sr.y) * std::ldexp(1.0, sr.half_shift - 62);
    worst_recip = std::max(worst_recip, std::fabs(recip * exact - 1));
  };
  check(0);
  for (uint64_t v = 1; v < 70000; ++v) check(v);
  for (int i = 0; i < 300000; ++i) check(rng.next() >> (rng.next() % 64));
  for (uint64_t k = 256; k <= 1024; ++k)  // the table's bucket edges at every even exponent
    for (int e = 0; e <= 52; e += 2) {
      const uint64_t edge = (k << 22) << e >> 2;
      if (edge == 0) continue;
      check(edge - 1); check(edge); check(edge + 1);
    }
  check(UINT64_MAX);
  std::printf("fast_sqrt: worst relative error %.2e above 1e6, reciprocal %.2e\n", worst_rel, worst_recip);
  assert_true(worst_recip < 2e-6);
}

// value_gradient returns exactly value() and gradient() for every kind of field (so a renderer
// may use it in place of the two), and the analytic objects' gradients are unit vectors along
// the true normal to within a few 1e-5, far tighter than the normals' Q1.14 storage.
void test_value_gradient_agrees(void**) {
  const Sphere sphere({to_fx(0.1), to_fx(-0.2), to_fx(0.3)}, to_fx(0.6));
  const Torus torus({to_fx(0.1), to_fx(-0.2), to_fx(0.3)}, to_fx(0.62), to_fx(0.26));
  const RoundBox box({to_fx(-0.1), fx{}, to_fx(0.05)}, {to_fx(0.5), to_fx(0.4), to_fx(0.3)}, to_fx(0.08));
  const Csg both(CsgOp::subtract, box, sphere);
  const Csg any(CsgOp::unite, both, torus);
  const Seashell shell;
  VoxelGrid grid(12, 12, 12, {-fx::from_int(1), -fx::from_int(1), -fx::from_int(1)}, fx::ratio(2, 11), fx{});
  for (uint32_t k = 0; k < 12; ++k)
    for (uint32_t j = 0; j < 12; ++j)
      for (uint32_t i = 0; i < 12; ++i)
        grid.at(i, j, k) = fx::ratio(int64_t(i * i + j * 3) - int64_t(k * 2) - 40, 40);
  grid.update_lipschitz();
  struct Plain final : Field {  // only value(): the default gradient and value_gradient
    fx value(const vec3& p) const override { return length(p) - fx::ratio(1, 2); }
    fx lipschitz() const override { return fx::from_int(1); }
    Box bounds() const override { return {{-fx::from_int(1), -fx::from_int(1), -fx::from_int(1)}, {fx::from_int(1), fx::from_int(1), fx::from_int(1)}}; }
  } plain;
  const Field* fields[] = {&sphere, &torus, &box, &both, &any, &shell, &grid, &plain};
  SplitMix64 rng{31};
  for (const Field* f : fields) {
    for (int n = 0; n < 20000; ++n) {
      const vec3 p = to_fx(D3{rng.uniform(-1.4, 1.4), rng.uniform(-1.4, 1.4), rng.uniform(-1.4, 1.4)});
      vec3 g;
      const fx v = f->value_gradient(p, g);
      assert_int_equal(v.raw, f->value(p).raw);
      const vec3 g2 = f->gradient(p);
      assert_true(g.x == g2.x && g.y == g2.y && g.z == g2.z);
    }
  }
  // References at the objects' own (Q16-rounded) centres and sizes, away from the centre, the
  // core circle and the core box, where a rounding of the point turns the direction most.
  const D3 c = to_d(to_fx(D3{0.1, -0.2, 0.3})), bc = to_d(to_fx(D3{-0.1, 0, 0.05}));
  const double ring_r = to_d(to_fx(0.62)), round = to_d(to_fx(0.08));
  const D3 core{to_d(to_fx(0.5)) - round, to_d(to_fx(0.4)) - round, to_d(to_fx(0.3)) - round};
  double worst_sphere = 0, worst_torus = 0, worst_box = 0;
  for (int n = 0; n < 50000; ++n) {
    const vec3 p = to_fx(D3{rng.uniform(-1.4, 1.4), rng.uniform(-1.4, 1.4), rng.uniform(-1.4, 1.4)});
    const D3 d = to_d(p) - c;
    if (reference::len(d) > 0.05) worst_sphere = std::max(worst_sphere, reference::len(to_d(sphere.gradient(p)) - reference::unit(d)));
    const double ring = std::hypot(d.x, d.z);
    if (ring > 0.05 && std::hypot(ring - ring_r, d.y) > 0.2) {  // the tube surface is 0.26 out
      const D3 tn = reference::unit(D3{d.x / ring * (ring - ring_r), d.y, d.z / ring * (ring - ring_r)});
      worst_torus = std::max(worst_torus, reference::len(to_d(torus.gradient(p)) - tn));
    }
    // The rounded box outside its core: the normal points from the nearest core point.
    const D3 b = to_d(p) - bc;
    const D3 q{std::fabs(b.x) - core.x, std::fabs(b.y) - core.y, std::fabs(b.z) - core.z};
    const D3 o{std::copysign(std::max(q.x, 0.0), b.x), std::copysign(std::max(q.y, 0.0), b.y), std::copysign(std::max(q.z, 0.0), b.z)};
    if (reference::len(o) > 0.05) worst_box = std::max(worst_box, reference::len(to_d(box.gradient(p)) - reference::unit(o)));
  }
  std::printf("gradients vs exact normals: sphere %.2e, torus %.2e, rounded box %.2e\n", worst_sphere, worst_torus, worst_box);
  assert_true(worst_sphere < 2e-5 && worst_torus < 5e-5 && worst_box < 2e-5);
}

void test_csg_operations(void**) {
  const Sphere a({to_fx(-0.2), fx{}, fx{}}, to_fx(0.5));
  const Sphere b({to_fx(0.2), fx{}, fx{}}, to_fx(0.5));
  const Csg u(CsgOp::unite, a, b), i(CsgOp::intersect, a, b), s(CsgOp::subtract, a, b);
  const vec3 left = to_fx(D3{-0.6, 0, 0}), mid = to_fx(D3{0, 0, 0}), right = to_fx(D3{0.6, 0, 0});
  assert_true(u.value(left).raw < 0 && u.value(mid).raw < 0 && u.value(right).raw < 0);
  assert_true(i.value(left).raw > 0 && i.value(mid).raw < 0 && i.value(right).raw > 0);
  assert_true(s.value(left).raw < 0 && s.value(mid).raw > 0 && s.value(right).raw > 0);
  // Gradients come from the deciding operand: on the subtracted sphere's wall they point into it.
  const vec3 g = s.gradient(to_fx(D3{-0.25, 0, 0}));
  assert_true(to_d(g.x) > 0.99);
  const RoundBox box({}, {to_fx(0.5), to_fx(0.4), to_fx(0.3)}, to_fx(0.05));
  assert_true(std::fabs(to_d(box.value(to_fx(D3{0.8, 0, 0}))) - 0.3) <= 2 * ulp);
  assert_true(std::fabs(to_d(box.value(to_fx(D3{0, 0, 0}))) + 0.3) <= 2 * ulp);
  const D3 corner = D3{0.45, 0.35, 0.25} + reference::unit(D3{1, 1, 1}) * 0.1;
  assert_true(std::fabs(to_d(box.value(to_fx(corner))) - 0.05) <= 3 * ulp);
  assert_true(lipschitz_excess(box, {0, 0, 0}, 1.0, 20000, 12) <= 3 * ulp);
  for (const Field* f : {static_cast<const Field*>(&u), static_cast<const Field*>(&i), static_cast<const Field*>(&s)})
    assert_true(lipschitz_excess(*f, {0, 0, 0}, 1.0, 20000, 13) <= 3 * ulp);
}

// ---------------------------------------------------------------------------------------------
// Noise and the seashell

// A point in the shell's own frame (x, depth below the apex, z around its axis) in world space.
D3 shell_world(D3 c) { return {reference::kAxisX + c.x, reference::kYapex - c.y, reference::kAxisZ + c.z}; }

void test_value_noise(void**) {
  SplitMix64 rng{14};
  double lo = 1, hi = -1, sum = 0, worst_grad = 0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const vec3 p = to_fx(D3{rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-50, 50)});
    const double v = to_d(value_noise(p));
    assert_true(v >= -1.0 && v <= 1.0);
    assert_int_equal(value_noise(p).raw, value_noise(p).raw);
    lo = std::min(lo, v); hi = std::max(hi, v); sum += v;
    // Gradient against a central difference of 1/256 lattice cells.
    const fx h = fx::ratio(1, 256);
    const vec3 g = value_noise_gradient(p);
    const double gx = (to_d(value_noise({p.x + h, p.y, p.z})) - to_d(value_noise({p.x - h, p.y, p.z}))) / (2.0 / 256);
    const double gz = (to_d(value_noise({p.x, p.y, p.z + h})) - to_d(value_noise({p.x, p.y, p.z - h}))) / (2.0 / 256);
    worst_grad = std::max({worst_grad, std::fabs(gx - to_d(g.x)), std::fabs(gz - to_d(g.z))});
    // Same lattice values as the double reference.
    assert_true(std::fabs(v - reference::noise(to_d(p))) < 2e-4);
  }
  assert_true(lo < -0.7 && hi > 0.7);
  assert_true(std::fabs(sum / n) < 0.05);
  // The lattice repeats every 16 cells and nowhere sooner along an axis.
  for (int i = 0; i < 2000; ++i) {
    const vec3 p = to_fx(D3{rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(-8, 8)});
    assert_int_equal(value_noise(p).raw, value_noise({p.x + fx::from_int(16), p.y - fx::from_int(32), p.z + fx::from_int(48)}).raw);
  }
  for (int shift = 1; shift < 16; ++shift) {
    int same = 0;
    for (int i = 0; i < 64; ++i) {
      const vec3 p = to_fx(D3{rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(-8, 8)});
      same += value_noise(p).raw == value_noise({p.x + fx::from_int(shift), p.y, p.z}).raw;
    }
    assert_true(same < 8);
  }
  assert_true(worst_grad < 0.02);
  // Honest bound: the smoothstep slope 1.5 times the largest lattice step 2.
  struct Noise final : Field {
    fx value(const vec3& p) const override { return value_noise(p); }
    fx lipschitz() const override { return value_noise_lipschitz; }
    Box bounds() const override { return {}; }
  } noise;
  assert_true(lipschitz_excess(noise, {0.3, 0.2, 0.1}, 6.0, 60000, 15) <= 3 * ulp);
}

void test_seashell_matches_reference(void**) {
  for (const double amp : {0.01, 0.0}) {
    const Seashell shell(to_fx(amp));
    SplitMix64 rng{16};
    double worst = 0;
    for (int n = 0; n < 60000; ++n) {
      const vec3 p = to_fx(D3{rng.uniform(-1.3, 1.3), rng.uniform(-1.3, 1.3), rng.uniform(-1.3, 1.3)});
      worst = std::max(worst, std::fabs(to_d(shell.value(p)) - reference::seashell(to_d(p), amp)));
    }
    std::printf("seashell (noise %.2f) vs double reference: worst %.1f ulp\n", amp, worst / ulp);
    assert_true(worst <= 16 * ulp);
  }
}

void test_seashell_lipschitz_is_honest(void**) {
  for (const double amp : {0.01, 0.0}) {
    const Seashell shell(to_fx(amp));
    double slope = 0;
    const double excess = lipschitz_excess(shell, {0, 0, 0}, 1.3, 300000, 17, &slope);
    // Around the axis, where the construction changes hands between tube and columella.
    double slope_axis = 0;
    const double excess_axis = lipschitz_excess(shell, {reference::kAxisX, 0, reference::kAxisZ}, 0.06, 100000, 18, &slope_axis);
    // Near the aperture and its lip.
    double slope_lip = 0;
    const double excess_lip = lipschitz_excess(shell, shell_world(reference::centre_at(reference::kTauMax)), 0.45, 100000, 19, &slope_lip);
    // Far away too, out to where coordinates are clamped (64 units) and beyond.
    const double excess_far = lipschitz_excess(shell, {0, 0, 0}, 90.0, 40000, 25);
    std::printf("seashell (noise %.2f): L = %.3f, steepest slope found %.3f (axis %.3f, aperture %.3f)\n", amp,
                to_d(shell.lipschitz()), slope, slope_axis, slope_lip);
    assert_true(excess <= 12 * ulp && excess_axis <= 12 * ulp && excess_lip <= 12 * ulp && excess_far <= 12 * ulp);
    assert_true(marcher_overshoot(shell, {0, 0, 0}, 1.3, 100000, 26) >= -4 * ulp);
    assert_true(to_d(shell.lipschitz()) < 1.4);  // small, so the marcher steps far
  }
}

void test_seashell_gradient_matches_differences(void**) {
  const Seashell shell;
  SplitMix64 rng{20};
  int checked = 0, close = 0;
  double worst_len = 0;
  for (int n = 0; n < 20000; ++n) {
    const vec3 p = to_fx(D3{rng.uniform(-1.1, 1.1), rng.uniform(-1.1, 1.1), rng.uniform(-1.1, 1.1)});
    const D3 g = to_d(shell.gradient(p));
    // Central differences of the double reference: smooth, so only creases can disagree.
    const double h = 1e-6;
    auto f = [&](D3 q) { return reference::seashell(q, 0.01); };
    const D3 pd = to_d(p);
    const D3 fd{(f(pd + D3{h, 0, 0}) - f(pd - D3{h, 0, 0})) / (2 * h), (f(pd + D3{0, h, 0}) - f(pd - D3{0, h, 0})) / (2 * h),
                (f(pd + D3{0, 0, h}) - f(pd - D3{0, 0, h})) / (2 * h)};
    ++checked;
    if (reference::len(g - fd) < 0.005) ++close;
    worst_len = std::max(worst_len, reference::len(g));
  }
  std::printf("seashell gradient: %d of %d within 0.005 of the reference's, largest |grad| %.3f\n", close, checked, worst_len);
  // The rest sit within 1e-6 of a crease (suture, lip, columella), where the side differs.
  assert_true(close >= checked * 995 / 1000);
  assert_true(worst_len <= to_d(shell.lipschitz()));
}

void test_seashell_shape(void**) {
  const Seashell shell;
  const Seashell smooth(fx{});
  auto smooth_at = [&](D3 p) { return to_d(smooth.value(to_fx(p))); };
  const Box b = shell.bounds();
  // The box contains the solid and fits in about [-1, 1]^3.
  for (const fx c : {b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z}) assert_true(std::fabs(to_d(c)) <= 1.0);
  SplitMix64 rng{21};
  int inside = 0;
  for (int n = 0; n < 400000; ++n) {
    const vec3 p = to_fx(D3{rng.uniform(-1.3, 1.3), rng.uniform(-1.3, 1.3), rng.uniform(-1.3, 1.3)});
    if (shell.value(p).raw <= 0) {
      ++inside;
      assert_true(b.contains(p));
    }
  }
  assert_true(inside > 400000 / 40);  // a solid object, not a wisp
  // A spire: some vertical line near the axis crosses the stacked whorls and the grooves between
  // them (sutures) several times.
  int crossings = 0;
  for (const double rho : {0.05, 0.1, 0.15, 0.2, 0.25, 0.3}) {
    int c = 0;
    fx prev = shell.value(to_fx(D3{reference::kAxisX + rho, 1.0, reference::kAxisZ}));
    for (int i = 1; i <= 4000; ++i) {
      const fx v = shell.value(to_fx(D3{reference::kAxisX + rho, 1.0 - i * 0.0005, reference::kAxisZ}));
      if ((v.raw <= 0) != (prev.raw <= 0)) ++c;
      prev = v;
    }
    crossings = std::max(crossings, c);
  }
  std::printf("seashell: up to %d surface crossings on a vertical line through the spire\n", crossings);
  assert_true(crossings >= 4);  // at least two separate whorls stacked on that line
  // Whorls: the tube's centres, each turn 1.7 times further out and H times deeper, are solid,
  // and so is the seam between two turns; the axis above the apex is empty.
  for (int k = -5; k <= -1; ++k) {
    for (const double phi : {0.0, 0.5}) {
      const D3 c = shell_world(reference::centre_at(phi + k));
      assert_true(smooth_at(c) < 0);
      // Halfway to the next turn's centre: the whorls are fused, as on a real shell.
      const D3 fused = shell_world(reference::centre_at(phi + k) * 1.35);
      if (phi + k + 1 <= reference::kTauMax - 0.75) assert_true(smooth_at(fused) < 0);  // not hollowed
    }
  }
  assert_true(smooth_at({reference::kAxisX, reference::kYapex + 0.05, reference::kAxisZ}) > 0);
  // An open aperture: from in front of it, a ray goes into the body whorl's hollow before it
  // meets the shell, i.e. well beyond where the closed tube's surface would be.
  const D3 mouth = shell_world(reference::centre_at(reference::kTauMax));
  assert_true(shell.value(to_fx(mouth)).raw > 0);
  // Ribs: on the outer equator of an inner whorl the smooth shell's field is -rib depth * R,
  // which changes sign twice per rib: 12 ribs a turn.
  int sign_changes = 0;
  double last = 0;
  for (int i = 0; i <= 2000; ++i) {
    const double phi = i / 2000.0, tau = phi - 2;
    const D3 c = reference::centre_at(tau);
    const D3 p = shell_world({c.x * 1.62, c.y, c.z * 1.62});
    const double v = to_d(smooth.value(to_fx(p)));
    if (i > 0 && (v < 0) != (last < 0)) ++sign_changes;
    last = v;
  }
  std::printf("seashell: %d rib sign changes around one whorl\n", sign_changes);
  assert_true(sign_changes >= 22 && sign_changes <= 26);
}

// ---------------------------------------------------------------------------------------------
// Builtin models

void test_builtin_models(void**) {
  const char* const* names = builtin_model_names();
  assert_non_null(names);
  assert_string_equal(names[0], "seashell");  // the default
  int count = 0;
  for (const char* const* n = names; *n != nullptr; ++n, ++count) {
    const Field* f = builtin_model(*n);
    assert_non_null(f);
    assert_ptr_equal(f, builtin_model(*n));  // static storage: the same object every time
    const Box b = f->bounds();
    for (const fx c : {b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z}) assert_true(std::fabs(to_d(c)) <= 1.05);
    // Something solid inside the box, and empty space at its corners.
    SplitMix64 rng{22};
    int inside = 0;
    for (int i = 0; i < 20000; ++i) {
      const vec3 p = to_fx(D3{rng.uniform(to_d(b.lo.x), to_d(b.hi.x)), rng.uniform(to_d(b.lo.y), to_d(b.hi.y)),
                              rng.uniform(to_d(b.lo.z), to_d(b.hi.z))});
      if (f->value(p).raw < 0) ++inside;
    }
    assert_true(inside > 2000);
    assert_true(f->value(to_fx(D3{1.3, 1.3, 1.3})).raw > 0);
    assert_true(lipschitz_excess(*f, {0, 0, 0}, 1.2, 40000, 23) <= 12 * ulp);
  }
  assert_int_equal(count, 4);
  // The simple builtins against their double-precision definitions.
  SplitMix64 rng{24};
  for (int i = 0; i < 20000; ++i) {
    const vec3 p = to_fx(D3{rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)});
    const D3 q = to_d(p);
    assert_true(std::fabs(to_d(builtin_model("sphere")->value(p)) - reference::sphere(q)) <= 3 * ulp);
    assert_true(std::fabs(to_d(builtin_model("torus")->value(p)) - reference::torus(q)) <= 3 * ulp);
    assert_true(std::fabs(to_d(builtin_model("csg")->value(p)) - reference::csg(q)) <= 3 * ulp);
  }
  // The CSG model shows all three operations: the torus groove is cut out of the body at its
  // waist, the cap ball is added on top, and the box corners are cut off by the sphere.
  const Field& csg = *builtin_model("csg");
  assert_true(csg.value(to_fx(D3{0.0, 0.0, 0.6})).raw > 0);    // in the groove (difference)
  assert_true(csg.value(to_fx(D3{0.0, 0.3, 0.6})).raw < 0);    // body above the groove
  assert_true(csg.value(to_fx(D3{0.0, 0.85, 0.0})).raw < 0);   // the cap ball (union)
  assert_true(csg.value(to_fx(D3{0.6, 0.6, 0.6})).raw > 0);    // box corner outside the sphere (intersection)
  for (const char* n : {"sphere", "torus", "csg", "seashell"}) assert_non_null(builtin_model(n));
  assert_null(builtin_model("cube"));
  assert_null(builtin_model(""));
  assert_null(builtin_model("seashel"));
  assert_null(builtin_model("seashells"));
  assert_null(builtin_model(nullptr));
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_grid_reproduces_linear_function),
      cmocka_unit_test(test_grid_nodes_equal_samples),
      cmocka_unit_test(test_grid_bound_ignores_solid_cells),
      cmocka_unit_test(test_grid_outside_continues_towards_grid),
      cmocka_unit_test(test_grid_sphere_marching),
      cmocka_unit_test(test_crc32_check_value),
      cmocka_unit_test(test_fvol_round_trip),
      cmocka_unit_test(test_fvol_version_1_still_read),
      cmocka_unit_test(test_fvol_band_round_trip),
      cmocka_unit_test(test_fvol_every_truncation),
      cmocka_unit_test(test_fvol_flipped_bytes),
      cmocka_unit_test(test_fvol_bad_headers),
      cmocka_unit_test(test_fvol_garbage_never_crashes),
      cmocka_unit_test(test_fvol_error_texts),
      cmocka_unit_test(test_sphere_torus_values_and_gradients),
      cmocka_unit_test(test_fast_sqrt),
      cmocka_unit_test(test_value_gradient_agrees),
      cmocka_unit_test(test_csg_operations),
      cmocka_unit_test(test_value_noise),
      cmocka_unit_test(test_seashell_matches_reference),
      cmocka_unit_test(test_seashell_lipschitz_is_honest),
      cmocka_unit_test(test_seashell_gradient_matches_differences),
      cmocka_unit_test(test_seashell_shape),
      cmocka_unit_test(test_builtin_models),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
