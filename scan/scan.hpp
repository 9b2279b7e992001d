// Scattered range data to volumes: point files in, voxel grids (.fvol) out.
//
// A scan is a set of surface points, with or without normals. It becomes a signed field with
// compactly supported radial basis functions (Wendland's phi_3,1), the method of the hatching
// paper: f = 0 at the points, f = +-e a little way out and in along the normals, solved level by
// level from coarse to fine so open scans still close. Neighbour queries and the ordering of the
// unknowns come from an octree, each level's system is sparse and goes to an Eigen sparse
// solver. The fitted field is then sampled on a grid, turned into a signed distance (so the
// renderer's Lipschitz bound stays near 1) and stored as fixed-point samples.
//
// Host-side code: doubles and threads are fine here. docs/SCAN.md describes the method, the
// parameters and the measurements.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "device/volume/volume.hpp"

namespace furrow::scan {

struct Point3 {
  double x = 0, y = 0, z = 0;
  friend Point3 operator+(const Point3& a, const Point3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  friend Point3 operator-(const Point3& a, const Point3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  friend Point3 operator-(const Point3& a) { return {-a.x, -a.y, -a.z}; }
  friend Point3 operator*(const Point3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
  friend Point3 operator*(double s, const Point3& a) { return a * s; }
  friend bool operator==(const Point3& a, const Point3& b) = default;
  double operator[](int axis) const { return axis == 0 ? x : (axis == 1 ? y : z); }
  double& operator[](int axis) { return axis == 0 ? x : (axis == 1 ? y : z); }
};
inline double dot(const Point3& a, const Point3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Point3 cross(const Point3& a, const Point3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm2(const Point3& a) { return dot(a, a); }
inline double norm(const Point3& a) { return std::sqrt(dot(a, a)); }
inline double distance2(const Point3& a, const Point3& b) { return norm2(a - b); }

struct Bounds {
  Point3 lo, hi;
  Point3 extent() const { return hi - lo; }
  Point3 center() const { return (lo + hi) * 0.5; }
  double diagonal() const { return norm(hi - lo); }
};
Bounds bounds_of(const std::vector<Point3>& points);

// ---------------------------------------------------------------------------------------------
// Point files: positions, normals where the file has them, and faces (OFF, OBJ and PLY meshes),
// which give the points oriented normals. Colours and other properties are skipped.

enum class PointFormat { unknown, off, obj, xyz, pwn, ply };
// By extension, case-insensitive: .off .obj .xyz .pwn .ply.
PointFormat point_format_of(const std::string& path);

struct Face {
  uint32_t v[3];  // indices into PointCloud::points; polygons are split into fans of triangles
};
struct PointCloud {
  std::vector<Point3> points;
  std::vector<Point3> normals;  // empty, or one per point as given by the file
  std::vector<Face> faces;      // empty for point sets
};

// The most points and triangles a file may hold. Reading keeps 24 bytes a point (48 with
// normals) and 12 a triangle, a build before thinning about 60 bytes more a point (docs/SCAN.md),
// so a build stays within a few GB. A file beyond them is refused as soon as the reader counts
// past them, or at once when a header (OFF, PLY) declares more.
inline constexpr uint64_t max_points = 40000000;
inline constexpr uint64_t max_triangles = 80000000;

// Parses a file image. On failure returns false and `problem` says what is wrong (without the
// file name), e.g. "line 12: non-finite coordinate".
bool parse_points(const uint8_t* data, size_t size, PointFormat format, PointCloud& out, std::string& problem);
// Reads and parses a file; `error` is one line: "PATH: problem".
bool read_point_file(const std::string& path, PointCloud& out, std::string& error);

// Makes a parsed cloud ready for fitting: fewer than min_points, all points identical or on
// one line are errors; exact duplicates are merged (first one kept); normals that are zero or
// not finite make the whole set count as unoriented (they are estimated instead).
inline constexpr size_t min_points = 10;
// Faces follow the merge (a duplicate's faces go to the copy that stays); faces left with a
// repeated corner are dropped.
struct CleanReport {
  size_t duplicates_merged = 0;
  bool normals_dropped = false;  // the file had normals but some were unusable
  size_t degenerate_faces = 0;   // faces dropped because two of their corners are one point
};
bool clean_points(PointCloud& cloud, CleanReport& report, std::string& problem);

// ---------------------------------------------------------------------------------------------
// Wendland's compactly supported phi_3,1 (positive definite in R^3, C2): r is distance over
// support radius, zero for r >= 1.
inline double wendland(double r) {
  if (r >= 1) return 0;
  const double s = 1 - r;
  const double s2 = s * s;
  return s2 * s2 * (4 * r + 1);
}
// d phi / d r = -20 r (1 - r)^3 for r < 1.
inline double wendland_derivative(double r) {
  if (r >= 1) return 0;
  const double s = 1 - r;
  return -20 * r * s * s * s;
}

// ---------------------------------------------------------------------------------------------
// Octree over a point set: cells split in eight until a leaf holds at most `leaf_size` points.
// Points are stored in depth-first octant order (a Morton order), which is also the order used
// for the unknowns of a fit so that neighbours get nearby indices.
class Octree {
 public:
  void build(const std::vector<Point3>& points, int leaf_size = 12);
  size_t size() const { return order_.size(); }
  bool empty() const { return order_.empty(); }
  // order()[i] is the original index of the i-th point in octree order.
  const std::vector<uint32_t>& order() const { return order_; }
  const Point3& point_in_order(size_t i) const { return sorted_[i]; }

  // Calls visit(original_index, squared_distance) for every point with |p - q| <= radius.
  template <class Visit>
  void for_each_in_radius(const Point3& q, double radius, Visit&& visit) const;
  // Original indices of points within `radius` (unsorted).
  void radius_search(const Point3& q, double radius, std::vector<uint32_t>& out) const;
  // The k nearest points (fewer if the set is smaller), nearest first, with squared distances.
  void nearest(const Point3& q, size_t k, std::vector<uint32_t>& index, std::vector<double>& dist2) const;
  // Nearest point's original index; its squared distance in *dist2. SIZE_MAX when empty.
  size_t nearest_one(const Point3& q, double* dist2 = nullptr) const;

  size_t node_count() const { return nodes_.size(); }
  int depth() const { return depth_; }

 private:
  struct Node {
    Point3 lo, hi;  // tight box of the points below
    uint32_t begin = 0, end = 0;
    int32_t first_child = -1;  // children are contiguous; -1 for a leaf
    uint8_t child_count = 0;
  };
  static double box_distance2(const Node& n, const Point3& q) {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double d = q[a] < n.lo[a] ? n.lo[a] - q[a] : (q[a] > n.hi[a] ? q[a] - n.hi[a] : 0);
      d2 += d * d;
    }
    return d2;
  }
  void build_node(size_t node, uint32_t begin, uint32_t end, Point3 cube_lo, double cube_size, int depth,
                  int leaf_size, std::vector<uint32_t>& scratch);

  std::vector<Node> nodes_;
  std::vector<Point3> sorted_;
  std::vector<uint32_t> order_;
  int depth_ = 0;
};

template <class Visit>
void Octree::for_each_in_radius(const Point3& q, double radius, Visit&& visit) const {
  if (nodes_.empty()) return;
  const double r2 = radius * radius;
  int32_t stack[256];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[size_t(stack[--top])];
    if (box_distance2(n, q) > r2) continue;
    if (n.first_child < 0) {
      for (uint32_t i = n.begin; i < n.end; ++i) {
        const double d2 = distance2(sorted_[i], q);
        if (d2 <= r2) visit(order_[i], d2);
      }
    } else {
      for (int c = 0; c < n.child_count; ++c) stack[top++] = n.first_child + c;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Normals for unoriented scans: PCA of the nearest neighbours gives each point's tangent plane
// (24 of them, or where those are far from flat the flattest of 12, 16, 24 and 32: the
// neighbourhood follows the local density); orientation is propagated over the symmetric
// k-neighbour graph along a minimum spanning tree of the weights 1 - |n_i . n_j| (Hoppe et al.
// 1992) plus how far the edge leaves the tangent planes (so it does not cut through thin parts).
// Each connected piece is grown from known normals where it has some, else from one point and
// then turned as a whole so that its outermost points along 64 directions face those directions.
// The consistency check: points that disagree with most of their neighbours along the surface
// follow them (four rounds); orient_normals returns how many still disagree after that.
// The neighbourhoods the builder uses: up to 32 points for the planes, a sparser graph for the
// orientation (fewer edges through thin parts).
inline constexpr int normal_neighbours = 32;
inline constexpr int orientation_neighbours = 12;
void estimate_normals(const std::vector<Point3>& points, const Octree& tree, int k, std::vector<Point3>& normals,
                      int threads = 0);
size_t orient_normals(const std::vector<Point3>& points, const Octree& tree, int k, std::vector<Point3>& normals,
                      int threads = 0, const std::vector<uint8_t>* known = nullptr);
// What the builder does for points without normals: estimate, then orient. Points marked in
// `known` (when given) keep their normals and orient their neighbours.
// Returns orient_normals' count of points that still disagree with their neighbours.
size_t estimate_oriented_normals(const std::vector<Point3>& points, const Octree& tree, std::vector<Point3>& normals,
                                 int threads = 0, const std::vector<uint8_t>* known = nullptr);
// How far estimated normals are from reference ones (unit vectors, one per point).
struct NormalAgreement {
  size_t points = 0;
  size_t within_30_degrees = 0;
  size_t flipped = 0;  // more than 90 degrees off
};
NormalAgreement compare_normals(const std::vector<Point3>& reference, const std::vector<Point3>& estimated);
// Given normals may all point inward; flips them all when the extreme points say so.
// Returns true when it flipped.
bool make_normals_outward(const std::vector<Point3>& points, std::vector<Point3>& normals);

// Normals from a mesh's faces. Faces are walked across the edges that exactly two of them share
// and their corner orders made to agree (the file's majority order wins in each edge-connected
// piece), a piece whose faces enclose negative volume is turned, and each point gets the sum of
// its faces' area vectors, made unit length. Points on no face (or whose faces cancel) get
// has_normal 0 and a zero normal. `faces` is rewritten in the agreeing order.
struct MeshReport {
  size_t faces = 0;
  size_t faces_turned = 0;        // corner orders reversed to agree with their neighbours
  size_t pieces = 0;              // edge-connected pieces
  size_t pieces_turned = 0;       // turned as a whole to face outward
  size_t non_manifold_edges = 0;  // shared by three or more faces: orientation does not cross them
  size_t boundary_edges = 0;      // on one face only: the mesh is open there
  size_t conflicting_edges = 0;   // where no order agrees (a Moebius-like piece)
  size_t points_without_faces = 0;
};
void mesh_normals(const std::vector<Point3>& points, std::vector<Face>& faces, std::vector<Point3>& normals,
                  std::vector<uint8_t>& has_normal, MeshReport& report);

// ---------------------------------------------------------------------------------------------
// Building a volume.

// The options' ranges, one definition for the library and the command line.
inline constexpr uint32_t min_resolution = 2;
inline constexpr uint32_t max_resolution = 1024;
inline constexpr double max_support = 1;  // bounding-box diagonals
inline constexpr int max_levels = 12;

struct BuildOptions {
  uint32_t resolution = 128;  // samples along the longest axis of the grid (min_resolution..max_resolution)
  double support = 0;         // finest level's support radius, fraction of the bbox diagonal; 0 = auto
  int levels = 0;             // number of levels (up to max_levels), 0 = auto (coarsest support 1/4 to 1/2 of the diagonal)
  int threads = 0;            // 0 = all cores
  // What to do with the scan's openings: keep the fit's smooth closure, or end the surface where
  // the points end (the "no surface" band). Automatic: a mesh is open when it has edges on one
  // face only (its faces say where the data ends); a point set when more than
  // open_scan_fraction of the closed fit's surface lies beyond the band.
  enum class Holes : uint8_t { automatic, close, open } holes = Holes::automatic;
};
inline constexpr double open_scan_fraction = 0.01;
// A scan whose median spacing is below thin_below_cells grid cells holds more detail than the
// grid can store: it is thinned to one point per cell of thin_cell_cells grid cells (the cell of
// its finest level's representatives) after its normals from the file or the faces are taken,
// before normals are estimated and fitted.
inline constexpr double thin_below_cells = 0.5;
inline constexpr double thin_cell_cells = 0.75;
// The band an open scan's surface is kept in: within band_spacings of its point's spacing (the
// mean distance to its six nearest neighbours) of some point, and at least band_cells cells
// (so the grid resolves it); a mesh's band also holds every face (a ball around its centroid
// through its farthest corner), so sparse faces are never cut. Beyond it the band's samples rise to band_cap_cells cells. The
// solid is a shell band_shell_cells thick under the surface, so an opening shows the inside.
inline constexpr double band_spacings = 2.0;
inline constexpr double band_cells = 1.5;
inline constexpr double band_cap_cells = 2.0;
inline constexpr double band_shell_cells = 2.0;
// "resolution 0 is out of range (2..1024)" and the like.
bool check_options(const BuildOptions& options, std::string& problem);
// A short stable text of the options that change the result (for cache keys).
std::string options_key(const BuildOptions& options);

// Points are moved and scaled so the bounding box is centred on the origin and its longest side
// spans [-model_half_extent, model_half_extent]; the grid adds model_margin on every side, so
// along the longest axis the grid spans exactly [-1, 1].
inline constexpr double model_half_extent = 0.8;
inline constexpr double model_margin = 0.2;
struct Normalization {
  Point3 center;
  double scale = 1;  // model units per file unit
  Point3 to_model(const Point3& p) const { return (p - center) * scale; }
  Point3 to_file(const Point3& p) const { return p * (1 / scale) + center; }
};
Normalization normalization_for(const Bounds& file_bounds);

struct LevelReport {
  size_t centers = 0;          // unknowns (surface points plus off-surface points)
  size_t nonzeros = 0;         // in the full symmetric matrix
  double support = 0;          // model units
  double offset = 0;           // off-surface distance, model units
  int iterations = 0;          // solver iterations (0 for a direct solve)
  double solver_error = 0;     // relative residual |Ax - b| / |b|
  bool direct = false;
};

struct BuildReport {
  bool grid_too_large = false;  // the failure was --res too large for the points' shape (a usage error)
  size_t points_read = 0;
  size_t points_used = 0;
  size_t points_fitted = 0;  // after thinning a scan far denser than the grid (thin_below_cells)
  size_t duplicates_merged = 0;
  bool normals_from_file = false;   // the file's own normals
  bool normals_from_faces = false;  // the file's faces (mesh_normals); points on no face estimated
  bool normals_flipped = false;     // the file's normals all pointed inward and were turned
  MeshReport mesh;                  // when normals_from_faces
  size_t normals_disagreeing = 0;   // estimated normals still at odds with their neighbours
  Normalization normalization;
  std::vector<LevelReport> levels;
  size_t components_flipped = 0;  // unsupported blobs removed from the sign grid
  bool open = false;              // the grid has the "no surface" band
  double surface_beyond_band = 0; // of the closed fit's surface (zero-crossing cells); 0 if not asked
  int grid_growths = 0;           // times the box grew because the surface ran out of it
  double seconds_read = 0, seconds_normals = 0, seconds_fit = 0, seconds_grid = 0;
};

// Progress in [0, 1] with a short stage name; called from the building thread only.
using Progress = std::function<void(double fraction, const char* stage)>;

// The fitted field in model units: f < 0 inside, roughly a signed distance near the points.
class RbfField {
 public:
  struct Level {
    double support = 0;
    std::vector<Point3> centers;   // octree order
    std::vector<double> weights;
    Octree tree;                   // over centers
  };
  double value(const Point3& p) const;
  Point3 gradient(const Point3& p) const;
  double base() const { return base_; }
  const std::vector<Level>& levels() const { return levels_; }

 private:
  friend bool fit_field(const std::vector<Point3>&, const std::vector<Point3>&, const BuildOptions&, RbfField&,
                        std::vector<LevelReport>*, const Progress&, std::string&);
  double base_ = 0;  // value where no basis function reaches (outside)
  std::vector<Level> levels_;
};

// Fits points (model units) with oriented unit normals. False with `problem` if the system
// cannot be solved.
bool fit_field(const std::vector<Point3>& points, const std::vector<Point3>& normals, const BuildOptions& options,
               RbfField& out, std::vector<LevelReport>* report, const Progress& progress, std::string& problem);

// The grid that covers `box` (model units): `resolution` samples along its longest side, cubic
// cells, centred on the box. origin and cell are rounded to fx, and every sample position is
// computed from the rounded values. False if the grid would exceed the .fvol limits.
struct GridShape {
  uint32_t n[3] = {0, 0, 0};
  vec3 origin{};
  fx cell{};
  Point3 origin_model() const;
  double cell_model() const { return double(cell.raw) / fx::one_raw; }
  uint64_t samples() const { return uint64_t(n[0]) * n[1] * n[2]; }
};
bool grid_shape(const Bounds& box, uint32_t resolution, GridShape& out, std::string& problem);

// Samples `field` on the grid, then makes the samples a signed distance to the zero set:
// first-order distance |f| / |grad f| at the corners of the cells the surface crosses, a
// Euclidean distance transform from those beyond, the sign of f everywhere except blobs of one
// sign that touch no input point, which take the sign around them. False (with `problem`) if
// the field has no surface inside the grid.
struct VoxelizeReport {
  size_t components_flipped = 0;
  bool cut[6] = {};  // the inside reaches the grid's -x, +x, -y, +y, -z, +z face
};
// The sampler evaluates f exactly only in the blocks of cells the surface may cross, and takes
// the rest from a coarse lattice (docs/SCAN.md); exact_everywhere evaluates every sample, which
// is slower and must give the same grid (the tests hold it to that).
bool voxelize(const RbfField& field, const GridShape& shape, const std::vector<Point3>& model_points,
              int threads, VoxelGrid& out, VoxelizeReport* report, const Progress& progress,
              std::string& problem, bool exact_everywhere = false);
// One representative per occupied cell of edge `cell`: the point nearest the cell's centroid,
// with the cell's mean normal (or its own if the cell's normals disagree, as across a thin
// sheet). `normals` may be empty (then rep_normals is too). Output in the points' own order;
// `rep_index`, if given, gets each representative's index in `points`.
void thin_points(const std::vector<Point3>& points, const std::vector<Point3>& normals, double cell,
                 std::vector<Point3>& rep_points, std::vector<Point3>& rep_normals,
                 std::vector<size_t>* rep_index = nullptr);
// Each point's spacing: the mean distance to its six nearest neighbours (model units).
std::vector<double> local_spacing(const std::vector<Point3>& points, const Octree& tree, int threads);
// The "no surface" band of an open scan (VoxelGrid::band), in three steps. The distances at the
// grid's nodes: min(cap, min over points p of |x - p| - radius[p]), cap band_cap_cells cells, so
// negative within the union of the balls of those radii around the points.
std::vector<float> band_distances(const VoxelGrid& grid, const std::vector<Point3>& points,
                                  const std::vector<double>& radius, int threads);
// The fraction of the zero-crossing cells of the grid's field that lie wholly beyond the band.
double surface_beyond_band(const VoxelGrid& grid, const std::vector<float>& distances);
// The band itself, max(distance, -f - shell) with shell band_shell_cells cells: the surface is
// kept within the balls, and the solid ends `shell` under it. Recomputes the Lipschitz bound.
void add_band(VoxelGrid& grid, const std::vector<float>& distances);

// The whole pipeline on a cloud read from a file (file units). `problem` has no file name.
bool build_volume(PointCloud cloud, const BuildOptions& options, VoxelGrid& out, BuildReport* report,
                  const Progress& progress, std::string& problem);
// Where the normals came from, for the build's summary line: "normals from the faces, 3 faces
// turned to agree", "normals estimated", and the like.
std::string describe_normals(const BuildReport& report);
// Whether the result is open, for the same line: "open: 6.2% of the closed fit beyond the points".
std::string describe_holes(const BuildReport& report, const BuildOptions& options);
// Reads, builds; `error` is one line naming the file.
bool build_volume_from_file(const std::string& path, const BuildOptions& options, VoxelGrid& out,
                            BuildReport* report, const Progress& progress, std::string& error);

// ---------------------------------------------------------------------------------------------
// Measuring a grid against its points.

struct Triangle {
  Point3 a, b, c;
};
// The zero level set of the grid's trilinear field, cut into triangles (each cell split into six
// tetrahedra, linear along every edge), from the nodes' values (VoxelGrid::node_value: an open
// scan's band included). Model units.
void extract_zero_set(const VoxelGrid& grid, std::vector<Triangle>& out);

// Exact point-to-triangle-soup distance with a uniform bucket grid.
class MeshDistance {
 public:
  explicit MeshDistance(const std::vector<Triangle>& triangles);
  // Distance to the nearest triangle, or `limit` if none is within `limit`.
  double distance(const Point3& p, double limit) const;

 private:
  std::vector<Triangle> triangles_;
  Point3 lo_;
  double cell_ = 1;
  int n_[3] = {1, 1, 1};
  std::vector<uint32_t> start_, items_;
};

struct Residual {
  double mean = 0;  // fractions of the points' bounding-box diagonal
  double max = 0;
  size_t points = 0;
  size_t beyond_limit = 0;  // points with no surface within the search limit (counted at the limit)
};
// Distance from each point to the triangles; limit is a fraction of the diagonal (default 10 %).
Residual point_residual(const std::vector<Point3>& points, const std::vector<Triangle>& surface,
                        double limit_fraction = 0.1, int threads = 0);
// Zero-crossing cells (cells whose corners change sign) against the points: the largest
// distance from a crossing cell's centre to the nearest point, as a fraction of the points'
// bounding-box diagonal, and the crossing cells farther than `fraction` (the "no spurious
// sheets" check asks that there be none beyond 0.05, except where a hole of the scan is closed).
struct CrossingReport {
  double farthest = 0;
  size_t cells = 0;
  std::vector<Point3> far_cells;  // centres of the cells beyond `fraction`
};
CrossingReport crossing_report(const VoxelGrid& grid, const std::vector<Point3>& points, double fraction = 0.05);

// ---------------------------------------------------------------------------------------------
// Files and the cache.

// Point and volume files larger than this are refused rather than read (no real scan is this big).
inline constexpr uint64_t max_input_bytes = uint64_t(4) << 30;
// A scan or volume file, whole (files::read_file with the scan module's size limit).
bool read_scan_file(const std::string& path, std::vector<uint8_t>& bytes, std::string& error);
// Written through a temporary file and a rename (files::AtomicFile): never half-written.
bool save_fvol(const VoxelGrid& grid, const std::string& path, std::string& error);
bool load_fvol(const std::string& path, VoxelGrid& grid, std::string& error);

// 64-bit FNV-1a, for cache keys.
uint64_t content_hash(const uint8_t* data, size_t size, uint64_t seed = 0xcbf29ce484222325ull);
// $XDG_CACHE_HOME/furrow, else $HOME/.cache/furrow; empty if neither is set.
std::string cache_directory();
// The hash of what a file holds (its points, normals and faces as parsed).
uint64_t content_hash(const PointCloud& cloud);
// The cache file a point set with these options maps to (content hash + options).
std::string cache_path_for(const PointCloud& cloud, const BuildOptions& options);
// A point file given as a model: loads the cached grid if one exists for this content and these
// options, otherwise builds it and stores it in the cache (a cache that cannot be written is not
// an error). `error` is one line naming the file.
bool load_or_build_cached(const std::string& path, const BuildOptions& options, VoxelGrid& out, std::string& error,
                          const Progress& progress = {});
// The same for a file image already in memory (`name` is what errors call it).
bool load_or_build_cached(const std::string& name, const std::vector<uint8_t>& bytes, PointFormat format,
                          const BuildOptions& options, VoxelGrid& out, std::string& error, const Progress& progress = {});

}  // namespace furrow::scan
