// Double-precision references for the volume fields, shared by tests/test_volume.cpp,
// tests/test_volume_locator.cpp and bench/bench_volume.cpp. The seashell follows device/volume/seashell.cpp step by step with libm
// functions (atan2, pow, log, hypot), so a difference between the two is the error of the fast
// integer kernels, and a timing ratio is the cost of doing it in integers.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "device/fixed/fixed.hpp"
#include "tests/support/fixed_double.hpp"

namespace furrow::reference {

struct D3 {
  double x, y, z;
};
inline D3 operator+(D3 a, D3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline D3 operator-(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline D3 operator*(D3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double len(D3 a) { return std::sqrt(dot(a, a)); }
inline D3 unit(D3 a) { const double l = len(a); return l > 0 ? a * (1 / l) : a; }

// The core's fixed point as the reference's doubles and back (to the nearest raw unit).
using furrow_test::to_d;
using furrow_test::to_fx;
inline vec3 to_fx(D3 p) { return {to_fx(p.x), to_fx(p.y), to_fx(p.z)}; }
inline D3 to_d(const vec3& p) { return {to_d(p.x), to_d(p.y), to_d(p.z)}; }

// The lattice repeats every 16 cells (cells -8 .. 7 on each axis hold the values).
inline double lattice(int i, int j, int k) {
  auto wrap = [](int c) { return ((c + 8) & 15) - 8; };
  i = wrap(i); j = wrap(j); k = wrap(k);
  uint32_t h = uint32_t(i) * 0x8da6b343u ^ uint32_t(j) * 0xd8163841u ^ uint32_t(k) * 0xcb1ab31fu;
  h ^= h >> 16; h *= 0x7feb352du; h ^= h >> 15;
  return (double(int32_t(h >> 15)) - 65536.0) / 65536.0;
}
inline double noise(D3 p) {
  const double fx0 = std::floor(p.x), fy0 = std::floor(p.y), fz0 = std::floor(p.z);
  const int i = int(fx0), j = int(fy0), k = int(fz0);
  auto ss = [](double t) { return t * t * (3 - 2 * t); };
  const double u = ss(p.x - fx0), v = ss(p.y - fy0), w = ss(p.z - fz0);
  auto L = [](double a, double b, double t) { return a + (b - a) * t; };
  return L(L(L(lattice(i, j, k), lattice(i + 1, j, k), u), L(lattice(i, j + 1, k), lattice(i + 1, j + 1, k), u), v),
           L(L(lattice(i, j, k + 1), lattice(i + 1, j, k + 1), u), L(lattice(i, j + 1, k + 1), lattice(i + 1, j + 1, k + 1), u), v), w);
}

inline constexpr int kNoiseFrequency = 5;
inline constexpr double kLambda = 1.7, kH = 1.7, kT = 0.62, kTin = 0.46, kRmax = 0.65, kYapex = 0.75;
inline constexpr double kAxisX = -0.063, kAxisZ = 0.113, kTauMax = 11.0 / 12, kCavLo = kTauMax - 0.45, kCavHi = kTauMax + 0.30;
inline constexpr double kRibs = 12, kRibDepth = 0.62 * 0.035, kEndT = 0.62 * 1.035;
inline constexpr double kColUp = 0.25, kColTip = 0.65 * (1.7 + 0.62), kColDn = 0.8 / 0.62;
inline constexpr double kPi = 3.14159265358979323846;

inline double radius_at(double tau) { return kRmax * std::pow(kLambda, tau - kTauMax); }
inline D3 centre_at(double tau) {
  const double r = radius_at(tau);
  return {r * std::cos(2 * kPi * tau), kH * r, r * std::sin(2 * kPi * tau)};
}

inline double seashell(D3 p, double noise_amplitude) {
  const double qx = p.x - kAxisX, qz = p.z - kAxisZ, v = kYapex - p.y;
  const double rho = std::hypot(qx, qz);
  double phi = std::atan2(qz, qx) / (2 * kPi);
  if (phi < 0) phi += 1;
  const double rib = kRibDepth * std::cos(2 * kPi * kRibs * phi);
  const double c = std::sqrt(1 + kH * kH);
  const double s = (rho + kH * v) / (1 + kH * kH), e = std::fabs(kH * rho - v) / c;
  const double r_star = std::max(s + kT / (c * std::sqrt(c * c - kT * kT)) * e, 16 / 65536.0);
  const double kappa = std::log(r_star / kRmax) / std::log(kLambda) + kTauMax - phi;
  const double k_last = std::floor(kTauMax - phi);
  const double k0 = std::min(std::floor(kappa), k_last);
  double best = 1e300;
  auto disc = [&](double r) {
    const double d = std::hypot(rho - r, v - kH * r);
    best = std::min(best, d - kT * r - rib * std::min(r, rho));
  };
  disc(radius_at(phi + k0));
  if (k0 < k_last) disc(radius_at(phi + k0 + 1));
  const D3 q{qx, v, qz};
  const D3 end = centre_at(kTauMax);
  best = std::min(best, len(q - end) - kEndT * radius_at(kTauMax));
  const double up = (rho - kColUp * v) / std::sqrt(1 + kColUp * kColUp);
  const double down = (rho - kColDn * (kColTip - v)) / std::sqrt(1 + kColDn * kColDn);
  best = std::min(best, std::max(up, down));
  const double k = std::floor(kCavHi - phi);
  const double tau = phi + k;
  if (tau >= kCavLo && tau <= kCavHi) {
    const double r = radius_at(tau);
    best = std::max(best, kTin * r - std::hypot(rho - r, v - kH * r));
  }
  for (double t : {kCavLo, kCavHi}) best = std::max(best, kTin * radius_at(t) - len(q - centre_at(t)));
  return best + noise_amplitude * noise(p * kNoiseFrequency);
}

inline double sphere(D3 p) { return len(p) - 0.85; }
inline double torus(D3 p) { return std::hypot(std::hypot(p.x, p.z) - 0.62, p.y) - 0.26; }

// The builtin "csg": (rounded box ∩ sphere) − torus ∪ sphere, as in device/volume/volume.cpp.
inline double round_box(D3 p, D3 half, double round) {
  const D3 q{std::fabs(p.x) - half.x + round, std::fabs(p.y) - half.y + round, std::fabs(p.z) - half.z + round};
  const D3 out{std::max(q.x, 0.0), std::max(q.y, 0.0), std::max(q.z, 0.0)};
  return len(out) + std::min(std::max(q.x, std::max(q.y, q.z)), 0.0) - round;
}
inline double csg(D3 p) {
  const double body = std::max(round_box(p, {0.62, 0.62, 0.62}, 0.06), len(p) - 0.84);
  const double groove = std::hypot(std::hypot(p.x, p.z) - 0.70, p.y) - 0.14;
  const double cap = len(p - D3{0, 0.62, 0}) - 0.30;
  return std::min(std::max(body, -groove), cap);
}


}  // namespace furrow::reference
