// Volumes: the objects the visitor paints on.
//
// Every object is a scalar field f over space with the sign convention f < 0 inside, f > 0
// outside and the surface at f = 0. A field also promises a Lipschitz bound L (|grad f| <= L
// wherever the renderer may step), so |f(p)| / L is a distance the ray marcher can skip safely,
// and a box that contains the whole surface.
//
// Two kinds exist: voxel grids (from scans, stored as .fvol files) sampled trilinearly, and
// analytic objects (sphere, torus, CSG, a procedural seashell) evaluated directly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "device/fixed/fixed.hpp"

namespace furrow {

struct Box {
  vec3 lo, hi;
  constexpr vec3 center() const { return {(lo.x + hi.x) / 2, (lo.y + hi.y) / 2, (lo.z + hi.z) / 2}; }
  constexpr bool contains(const vec3& p) const {
    return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
  }
};

class Field {
 public:
  virtual ~Field() = default;
  virtual fx value(const vec3& p) const = 0;
  // Default: central differences with step gradient_step().
  virtual vec3 gradient(const vec3& p) const;
  // value(p), returned, and gradient(p), stored in `gradient`, in one call: the same results
  // as the two calls, for about the cost of one where a field computes both in one pass (the
  // renderer needs both at every hit). Default: the two calls.
  virtual fx value_gradient(const vec3& p, vec3& gradient) const;
  // The gradient that shading and the turtle's normals use. The same as gradient() unless that
  // is only piecewise continuous: a voxel grid's exact gradient jumps at every cell face, which
  // shows the cells as facets in a picture, so grids blend their nodes' central differences.
  virtual vec3 shading_gradient(const vec3& p) const { return gradient(p); }
  // Whether gradient() is already smooth enough to shade with (so a gradient computed along
  // the way, e.g. by value_gradient(), can be used as it is).
  virtual bool gradient_is_smooth() const { return true; }
  virtual fx lipschitz() const = 0;
  virtual Box bounds() const = 0;
  // Finite-difference step that resolves the field's detail (a voxel for grids).
  virtual fx gradient_step() const { return fx::ratio(1, 512); }
};

// ---------------------------------------------------------------------------------------------
// Voxel grids and the .fvol file (format documented in docs/FVOL.md).

enum class FvolError : uint8_t {
  ok,
  truncated,         // fewer bytes than the header or the payload needs
  bad_magic,         // not an .fvol file
  bad_version,       // a version this build does not read
  bad_header,        // inconsistent sizes, zero or oversized dimensions, non-positive cell
  header_checksum,   // header bytes do not match their CRC-32
  payload_checksum,  // sample bytes do not match their CRC-32
  too_large,         // more samples than fvol_max_samples
  trailing_data,     // bytes after the payload (the file is not what its header describes)
};
const char* fvol_error_text(FvolError e);

// Version 2 added the "no surface" band (sample format 2); version 1 files are still read.
inline constexpr uint32_t fvol_version = 2;
inline constexpr size_t fvol_header_size = 64;
inline constexpr uint32_t fvol_max_dim = 1024;
inline constexpr uint64_t fvol_max_samples = uint64_t(1) << 28;
// Sample format codes (header field `sample_format`).
inline constexpr uint32_t fvol_format_q16_16 = 1;       // int32 little-endian, Q16.16
inline constexpr uint32_t fvol_format_q16_16_band = 2;  // the same, then as many band samples

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc = 0);

class VoxelGrid final : public Field {
 public:
  VoxelGrid() = default;
  // Allocates nx*ny*nz samples at `origin` with cubic cells of edge `cell`, all set to `fill`.
  VoxelGrid(uint32_t nx, uint32_t ny, uint32_t nz, vec3 origin, fx cell, fx fill);

  uint32_t nx() const { return nx_; }
  uint32_t ny() const { return ny_; }
  uint32_t nz() const { return nz_; }
  vec3 origin() const { return origin_; }
  fx cell() const { return cell_; }
  fx& at(uint32_t i, uint32_t j, uint32_t k) { return samples_[index(i, j, k)]; }
  fx at(uint32_t i, uint32_t j, uint32_t k) const { return samples_[index(i, j, k)]; }
  const std::vector<fx>& samples() const { return samples_; }

  // The "no surface" band of an open scan: a second grid of samples, negative within the band
  // around the scanned points and positive beyond it, where the field has no surface (the fitted
  // field's closure of an opening lies there). With a band the grid's field is
  // max(field, band), both interpolated trilinearly: rays pass through an opening, and the
  // surface ends in a rim where the band cuts it. No band: the field alone.
  bool has_band() const { return !band_.empty(); }
  void add_band(fx fill) { band_.assign(samples_.size(), fill); }
  fx& band_at(uint32_t i, uint32_t j, uint32_t k) { return band_[index(i, j, k)]; }
  fx band_at(uint32_t i, uint32_t j, uint32_t k) const { return band_[index(i, j, k)]; }
  const std::vector<fx>& band() const { return band_; }
  // The field's value at a node: the sample, or the band's where that is larger.
  fx node_value(uint32_t i, uint32_t j, uint32_t k) const {
    const size_t n = index(i, j, k);
    return band_.empty() || band_[n] < samples_[n] ? samples_[n] : band_[n];
  }

  // Outside the grid the field is continued as distance-to-grid plus the clamped sample, so
  // rays that start outside still march towards it.
  fx value(const vec3& p) const override;
  // Gradient of the trilinear interpolant (exact derivative, not finite differences).
  vec3 gradient(const vec3& p) const override;
  // Central differences at the cell's eight nodes (one-sided on the grid's faces), blended
  // trilinearly: continuous across cells. Outside the grid, gradient().
  vec3 shading_gradient(const vec3& p) const override;
  bool gradient_is_smooth() const override { return false; }
  fx lipschitz() const override { return lipschitz_; }
  Box bounds() const override;
  fx gradient_step() const override { return cell_; }

  // Recomputes the Lipschitz bound from the samples: per cell, the largest neighbour difference
  // along each axis over the cell bounds that component of the interpolant's gradient; outside
  // the grid the distance term adds a unit component orthogonal to the face's own gradient.
  // Cells with all eight node values negative are solid and skipped (a marcher never steps
  // there). With a band, a cell counts the slopes of the field, of the band, or of both,
  // according to which is larger at its nodes.
  // Called by parse and by tools after filling the grid.
  void update_lipschitz();
  void set_lipschitz(fx l) { lipschitz_ = l; }

  // Serialises to the .fvol layout; `out` is resized to the file size.
  void serialize(std::vector<uint8_t>& out) const;
  // Parses an .fvol image already in memory; on error `out` is left unchanged.
  static FvolError parse(const uint8_t* data, size_t size, VoxelGrid& out);

 private:
  size_t index(uint32_t i, uint32_t j, uint32_t k) const { return (size_t(k) * ny_ + j) * nx_ + i; }
  struct Local;
  bool locate_cell(const vec3& p, Local& l) const;
  // Trilinear value (raw) and gradients of one set of samples, samples_ or band_, at l.
  int64_t interpolate(const std::vector<fx>& s, const Local& l) const;
  vec3 interpolant_gradient(const std::vector<fx>& s, const Local& l) const;
  vec3 node_gradient(const std::vector<fx>& s, const Local& l) const;
  // The samples that decide the value at l: the band where it interpolates larger.
  const std::vector<fx>& deciding(const Local& l) const;
  fx cell_slope(const std::vector<fx>& s, size_t base) const;
  fx face_slope(const std::vector<fx>& s, size_t base, int b, int c) const;
  uint32_t nx_ = 0, ny_ = 0, nz_ = 0;
  vec3 origin_{};
  fx cell_ = fx::from_int(1);
  fx lipschitz_ = fx::from_int(1);
  uint64_t inv_cell_ = 0;  // ceil(2^47 / cell.raw): world offset to Q16 cell units by a multiply
  std::vector<fx> samples_;
  std::vector<fx> band_;  // empty, or one per sample
};

// ---------------------------------------------------------------------------------------------
// Analytic objects. They own no heap memory and may be nested by reference. Each computes its
// value and exact gradient in one pass; gradient() is that pass's.
class AnalyticField : public Field {
 public:
  vec3 gradient(const vec3& p) const final {
    vec3 g;
    value_gradient(p, g);
    return g;
  }
  fx value_gradient(const vec3& p, vec3& gradient) const override = 0;
};

class Sphere final : public AnalyticField {
 public:
  constexpr Sphere(vec3 center, fx radius) : c_(center), r_(radius) {}
  fx value(const vec3& p) const override;
  fx value_gradient(const vec3& p, vec3& gradient) const override;
  fx lipschitz() const override { return fx::from_int(1); }
  Box bounds() const override;
 private:
  vec3 c_;
  fx r_;
};

// Torus around the y axis through `center`: ring radius R, tube radius r.
class Torus final : public AnalyticField {
 public:
  constexpr Torus(vec3 center, fx ring_radius, fx tube_radius) : c_(center), R_(ring_radius), r_(tube_radius) {}
  fx value(const vec3& p) const override;
  fx value_gradient(const vec3& p, vec3& gradient) const override;
  fx lipschitz() const override { return fx::from_int(1); }
  Box bounds() const override;
 private:
  vec3 c_;
  fx R_, r_;
};

// Box with rounded edges: half extents `half` (including the rounding), corner radius `round`.
class RoundBox final : public AnalyticField {
 public:
  constexpr RoundBox(vec3 center, vec3 half, fx round) : c_(center), h_(half), r_(round) {}
  fx value(const vec3& p) const override;
  fx value_gradient(const vec3& p, vec3& gradient) const override;
  fx lipschitz() const override { return fx::from_int(1); }
  Box bounds() const override { return {c_ - h_, c_ + h_}; }
 private:
  vec3 c_, h_;
  fx r_;
};

enum class CsgOp : uint8_t { unite, intersect, subtract };

// min / max combinations keep the Lipschitz bound of the larger operand.
class Csg final : public AnalyticField {
 public:
  constexpr Csg(CsgOp op, const Field& a, const Field& b) : op_(op), a_(a), b_(b) {}
  fx value(const vec3& p) const override;
  // Gradient of the operand that decides the value (negated for the subtracted one).
  fx value_gradient(const vec3& p, vec3& gradient) const override;
  fx lipschitz() const override { return fmax(a_.lipschitz(), b_.lipschitz()); }
  Box bounds() const override;
  fx gradient_step() const override { return fmin(a_.gradient_step(), b_.gradient_step()); }
 private:
  CsgOp op_;
  const Field& a_;
  const Field& b_;
};

// Deterministic 3D value noise in [-1, 1] with unit feature size: hashed lattice values blended
// with smoothstep weights, so it is C1 and its gradient is bounded by value_noise_lipschitz.
fx value_noise(const vec3& p);
vec3 value_noise_gradient(const vec3& p);
inline constexpr fx value_noise_lipschitz = fx::from_int(3);

// A spiral seashell like the paper's Figure 1(b): a tube wound on a logarithmic spiral around
// a vertical axis (each turn 1.7 times wider than the last, descending from the apex so the
// whorls form a conical spire), with ribs across the tube, a spindle-shaped columella along the
// axis, an open aperture with a rounded lip, and a little deterministic value noise ("noisy
// objects"). It fits in [-1, 1]^3. noise_amplitude 0 gives the smooth shell.
//
// The field is the distance, in the half-plane through the axis, to the tube's circular cross-
// sections (two candidates, chosen in closed form); docs/performance/volume.md gives its cost.
class Seashell final : public AnalyticField {
 public:
  constexpr explicit Seashell(fx noise_amplitude = fx::ratio(1, 100))
      : noise_(fabs(noise_amplitude)),
        lipschitz_(smooth_lipschitz() + noise_ * (noise_frequency * value_noise_lipschitz.to_int_floor())) {}
  fx value(const vec3& p) const override;
  // Exact derivative of the evaluated pieces (no finite differences): one evaluation's cost.
  fx value_gradient(const vec3& p, vec3& gradient) const override;
  fx lipschitz() const override { return lipschitz_; }
  Box bounds() const override;
  fx gradient_step() const override { return fx::ratio(1, 256); }
  fx noise_amplitude() const { return noise_; }

  // Bound on |grad| of the noise-free shell (measured sup 1.133 over [-1.5, 1.5]^3, plus 4%).
  static constexpr fx smooth_lipschitz() { return fx::ratio(118, 100); }
  // Frequency of the noise lattice in cells per world unit.
  static constexpr int32_t noise_frequency = 5;

 private:
  template <bool WithGradient>
  fx evaluate(const vec3& p, vec3* gradient) const;
  fx noise_;
  fx lipschitz_;
};

// ---------------------------------------------------------------------------------------------
// Builtin models by name: "seashell" (the default, first in builtin_model_names), "sphere",
// "torus" and "csg" (a rounded box intersected with a sphere, a torus groove cut out of it, a
// ball united on top), each sized to fit about [-1, 1]^3. The objects live in static storage,
// constant-initialized; the returned pointer is valid for the program's life. nullptr for an
// unknown name.
const Field* builtin_model(const char* name);
// Names accepted by builtin_model, nullptr-terminated.
const char* const* builtin_model_names();

// ---------------------------------------------------------------------------------------------
// Locator: moves a point near the surface onto it along the gradient (the paper's ray
// marching locator): Newton steps p -= f grad / |grad|^2, each clamped to `max_step`, bracketed
// by bisection once the sign changes.
struct Located {
  bool ok = false;
  vec3 point{};
  vec3 normal{};  // unit outward normal (grad f / |grad f|)
  int iterations = 0;
};
struct LocatorParams {
  fx tolerance = fx::from_raw(8);  // stop when |f| / L is below this (world units)
  fx max_step = fx::ratio(1, 8);   // no single move longer than this
  int max_iterations = 24;
};
Located locate(const Field& field, const vec3& near, const LocatorParams& params = {});

}  // namespace furrow
