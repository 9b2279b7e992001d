// The build pipeline, files and the cache.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "files/files.hpp"
#include "scan/parallel.hpp"
#include "scan/scan.hpp"

namespace furrow::scan {

namespace {

constexpr int max_grid_growths = 2;
// Bumped whenever a change to the method changes the grids it makes, so cached grids of an
// older build are not reused.
constexpr const char* cache_format = "scan-v5";

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string hex64(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

bool read_scan_file(const std::string& path, std::vector<uint8_t>& bytes, std::string& error) {
  return files::read_file(path, max_input_bytes, bytes, error);
}

bool save_fvol(const VoxelGrid& grid, const std::string& path, std::string& error) {
  std::vector<uint8_t> bytes;
  grid.serialize(bytes);
  return files::write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), error);
}

bool load_fvol(const std::string& path, VoxelGrid& grid, std::string& error) {
  std::vector<uint8_t> bytes;
  if (!read_scan_file(path, bytes, error)) return false;
  const FvolError e = VoxelGrid::parse(bytes.data(), bytes.size(), grid);
  if (e != FvolError::ok) {
    error = path + ": not a usable .fvol volume: " + fvol_error_text(e);
    return false;
  }
  return true;
}

uint64_t content_hash(const uint8_t* data, size_t size, uint64_t seed) {
  uint64_t h = seed;
  for (size_t i = 0; i < size; ++i) {
    h ^= data[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string cache_directory() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && xdg[0] == '/') return std::string(xdg) + "/furrow";
  const char* home = std::getenv("HOME");
  if (home && home[0] != '\0') return std::string(home) + "/.cache/furrow";
  return {};
}

uint64_t content_hash(const PointCloud& cloud) {
  auto bytes_of = [](const auto& v) { return reinterpret_cast<const uint8_t*>(v.data()); };
  uint64_t h = content_hash(bytes_of(cloud.points), cloud.points.size() * sizeof(Point3));
  h = content_hash(bytes_of(cloud.normals), cloud.normals.size() * sizeof(Point3), h);
  return content_hash(bytes_of(cloud.faces), cloud.faces.size() * sizeof(Face), h);
}

std::string cache_path_for(const PointCloud& cloud, const BuildOptions& options) {
  const std::string dir = cache_directory();
  if (dir.empty()) return {};
  const std::string key = std::string(cache_format) + " " + options_key(options);
  const uint64_t h = content_hash(reinterpret_cast<const uint8_t*>(key.data()), key.size(), content_hash(cloud));
  return dir + "/" + hex64(h) + ".fvol";
}

bool build_volume(PointCloud cloud, const BuildOptions& options, VoxelGrid& out, BuildReport* report,
                  const Progress& progress, std::string& problem) {
  BuildReport local;
  BuildReport& r = report ? *report : local;
  r = BuildReport{};
  if (!check_options(options, problem)) return false;
  auto t0 = std::chrono::steady_clock::now();
  r.points_read = cloud.points.size();
  CleanReport clean;
  if (!clean_points(cloud, clean, problem)) return false;
  r.points_used = cloud.points.size();
  r.duplicates_merged = clean.duplicates_merged;

  r.normalization = normalization_for(bounds_of(cloud.points));
  std::vector<Point3> points(cloud.points.size());
  for (size_t i = 0; i < points.size(); ++i) points[i] = r.normalization.to_model(cloud.points[i]);
  const Bounds model_bounds = bounds_of(points);
  const Point3 margin{model_margin, model_margin, model_margin};
  Bounds box{model_bounds.lo - margin, model_bounds.hi + margin};
  GridShape shape;
  if (!grid_shape(box, options.resolution, shape, problem)) {
    r.grid_too_large = true;
    return false;
  }

  auto t1 = std::chrono::steady_clock::now();
  if (progress) progress(0, "normals");
  std::vector<Point3> normals = std::move(cloud.normals);
  Octree tree;
  tree.build(points);
  std::vector<uint8_t> known;
  if (!normals.empty()) {
    r.normals_from_file = true;
    r.normals_flipped = make_normals_outward(points, normals);
  } else if (!cloud.faces.empty()) {
    // Faces say which way the surface faces; points on no face are estimated around them.
    r.normals_from_faces = true;
    mesh_normals(points, cloud.faces, normals, known, r.mesh);
    if (r.mesh.points_without_faces == 0) known.clear();
  }
  r.points_fitted = points.size();
  std::vector<double> all_spacing = local_spacing(points, tree, options.threads);
  if (progress) progress(0.3, "normals");
  std::nth_element(all_spacing.begin(), all_spacing.begin() + long(all_spacing.size() / 2), all_spacing.end());
  if (all_spacing[all_spacing.size() / 2] < thin_below_cells * shape.cell_model()) {
    std::vector<Point3> kept, kept_normals;
    // Points on no face are estimated on the thinned set like a point set's.
    thin_points(points, known.empty() ? normals : std::vector<Point3>{}, thin_cell_cells * shape.cell_model(), kept,
                kept_normals);
    points = std::move(kept);
    normals = std::move(kept_normals);
    known.clear();
    cloud.faces.clear();  // they number the points before thinning
    tree.build(points);
    r.points_fitted = points.size();
  }
  if (progress) progress(0.5, "normals");
  if (normals.empty()) {
    r.normals_disagreeing = estimate_oriented_normals(points, tree, normals, options.threads);
  } else if (!known.empty()) {
    r.normals_disagreeing = estimate_oriented_normals(points, tree, normals, options.threads, &known);
  }
  if (progress) progress(1, "normals");
  r.seconds_normals = seconds_since(t1);

  auto t2 = std::chrono::steady_clock::now();
  RbfField field;
  const Progress fit_progress = [&](double f, const char* stage) {
    if (progress) progress(f, stage);
  };
  if (!fit_field(points, normals, options, field, &r.levels, fit_progress, problem)) return false;
  r.seconds_fit = seconds_since(t2);

  auto t3 = std::chrono::steady_clock::now();
  // Closing a large hole can bulge past the margin; the box then grows on that side (the fit
  // does not depend on the grid) so the closure is not cut flat. An open scan's band ends its
  // surface well inside the margin, so its box never needs to grow.
  const std::vector<double> spacing = options.holes == BuildOptions::Holes::close
                                          ? std::vector<double>{}
                                          : local_spacing(points, tree, options.threads);
  for (int attempt = 0;; ++attempt) {
    VoxelizeReport vr;
    if (!voxelize(field, shape, points, options.threads, out, &vr, progress, problem)) return false;
    r.components_flipped = vr.components_flipped;
    if (attempt == 0 && options.holes != BuildOptions::Holes::close) {
      const double least = band_cells * shape.cell_model();
      std::vector<Point3> centres = points;
      std::vector<double> radius(spacing.size());
      for (size_t i = 0; i < radius.size(); ++i) radius[i] = std::max(band_spacings * spacing[i], least);
      for (const Face& f : cloud.faces) {
        const Point3 c = (points[f.v[0]] + points[f.v[1]] + points[f.v[2]]) * (1.0 / 3);
        centres.push_back(c);
        radius.push_back(std::max({norm(points[f.v[0]] - c), norm(points[f.v[1]] - c), norm(points[f.v[2]] - c), least}));
      }
      const std::vector<float> distances = band_distances(out, centres, radius, options.threads);
      r.surface_beyond_band = surface_beyond_band(out, distances);
      const bool has_rim = r.normals_from_faces ? r.mesh.boundary_edges > 0 : r.surface_beyond_band > open_scan_fraction;
      r.open = options.holes == BuildOptions::Holes::open || has_rim;
      if (r.open) {
        add_band(out, distances);
        break;
      }
    }
    bool grew = false;
    if (attempt < max_grid_growths)
      for (int side = 0; side < 6; ++side) {
        if (!vr.cut[side]) continue;
        const int axis = side / 2;
        if (side % 2 == 0) box.lo[axis] -= model_margin;
        else box.hi[axis] += model_margin;
        grew = true;
      }
    if (!grew) break;
    ++r.grid_growths;
    if (!grid_shape(box, options.resolution, shape, problem)) return false;
  }
  r.seconds_grid = seconds_since(t3);
  r.seconds_read = std::chrono::duration<double>(t1 - t0).count();
  return true;
}

std::string describe_normals(const BuildReport& r) {
  auto count = [](size_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
  };
  if (r.normals_from_file) return r.normals_flipped ? "normals from the file, flipped outward" : "normals from the file";
  if (!r.normals_from_faces) return "normals estimated";
  std::string s = "normals from the faces";
  if (r.mesh.faces_turned > 0) s += ", " + count(r.mesh.faces_turned, "face", "faces") + " turned to agree";
  if (r.mesh.pieces_turned > 0) s += ", " + count(r.mesh.pieces_turned, "piece", "pieces") + " turned outward";
  if (r.mesh.points_without_faces > 0)
    s += ", " + count(r.mesh.points_without_faces, "point", "points") + " on no face estimated";
  return s;
}

std::string describe_holes(const BuildReport& r, const BuildOptions& o) {
  if (o.holes == BuildOptions::Holes::close) return "holes closed";
  char text[96];
  if (r.normals_from_faces && o.holes == BuildOptions::Holes::automatic)
    std::snprintf(text, sizeof text, "%s: %zu edges on one face, %.1f%% of the closed fit beyond the faces",
                  r.open ? "open" : "closed", r.mesh.boundary_edges, 100 * r.surface_beyond_band);
  else
    std::snprintf(text, sizeof text, "%s: %.1f%% of the closed fit beyond the points", r.open ? "open" : "closed",
                  100 * r.surface_beyond_band);
  return text;
}

bool build_volume_from_file(const std::string& path, const BuildOptions& options, VoxelGrid& out,
                            BuildReport* report, const Progress& progress, std::string& error) {
  std::string problem;
  if (!check_options(options, problem)) {
    error = path + ": " + problem;
    return false;
  }
  const auto t0 = std::chrono::steady_clock::now();
  PointCloud cloud;
  if (!read_point_file(path, cloud, error)) return false;
  const double read_seconds = seconds_since(t0);
  if (!build_volume(std::move(cloud), options, out, report, progress, problem)) {
    error = path + ": " + problem;
    return false;
  }
  if (report) report->seconds_read += read_seconds;
  return true;
}

namespace {

// The cached grid of this cloud and these options, else built and stored in the cache.
bool cached_or_built(const std::string& name, PointCloud cloud, const BuildOptions& options, VoxelGrid& out,
                     std::string& error, const Progress& progress) {
  const std::string cached = cache_path_for(cloud, options);
  if (!cached.empty()) {
    std::string ignored;
    VoxelGrid grid;
    // A damaged or foreign cache file is rebuilt, never trusted.
    if (::access(cached.c_str(), R_OK) == 0 && load_fvol(cached, grid, ignored)) {
      out = std::move(grid);
      return true;
    }
  }
  VoxelGrid grid;
  std::string problem;
  if (!build_volume(std::move(cloud), options, grid, nullptr, progress, problem)) {
    error = name + ": " + problem;
    return false;
  }
  if (!cached.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(cached).parent_path(), ec);
    std::string ignored;
    if (!ec) save_fvol(grid, cached, ignored);  // a read-only cache only costs a rebuild next time
  }
  out = std::move(grid);
  return true;
}

}  // namespace

bool load_or_build_cached(const std::string& path, const BuildOptions& options, VoxelGrid& out, std::string& error,
                          const Progress& progress) {
  std::string problem;
  if (!check_options(options, problem)) {
    error = path + ": " + problem;
    return false;
  }
  PointCloud cloud;
  if (!read_point_file(path, cloud, error)) return false;
  return cached_or_built(path, std::move(cloud), options, out, error, progress);
}

bool load_or_build_cached(const std::string& name, const std::vector<uint8_t>& bytes, PointFormat format,
                          const BuildOptions& options, VoxelGrid& out, std::string& error, const Progress& progress) {
  std::string problem;
  PointCloud cloud;
  if (!check_options(options, problem) || !parse_points(bytes.data(), bytes.size(), format, cloud, problem)) {
    error = name + ": " + problem;
    return false;
  }
  return cached_or_built(name, std::move(cloud), options, out, error, progress);
}

}  // namespace furrow::scan
