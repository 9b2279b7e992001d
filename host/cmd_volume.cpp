// furrow volume: make .fvol volumes from point scans or builtin objects, and inspect them.

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "device/volume/volume.hpp"
#include "host/commands.hpp"
#include "host/progress_bar.hpp"
#include "host/scene_options.hpp"
#include "host/values.hpp"
#include "files/files.hpp"
#include "scan/scan.hpp"

namespace furrow::host {

namespace {

std::string base_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// ---------------------------------------------------------------------------------------------
// --res, --support and --levels are taken as typed and checked here: a message repeats what was
// given (a number beyond any integer type, a support of 1e308), and a wrong value is a usage
// error (exit status 2), like a wrong flag.

long long whole_option(const char* option, const std::string& text, long long lo, long long hi, const std::string& range) {
  long long v = 0;
  const char* begin = text.data() + (text.rfind('+', 0) == 0 ? 1 : 0);
  const auto [end, ec] = std::from_chars(begin, text.data() + text.size(), v);
  if (end != text.data() + text.size() || (ec != std::errc() && ec != std::errc::result_out_of_range) || begin == end)
    usage_error(std::string(option) + " " + single_quoted(files::printable(text, 40)) + ": not a whole number");
  if (ec == std::errc::result_out_of_range || v < lo || v > hi)
    usage_error(std::string(option) + " " + single_quoted(files::printable(text, 40)) + ": out of range (" + range + ")");
  return v;
}

uint32_t resolution_option(const std::string& text) {
  return uint32_t(whole_option("--res", text, scan::min_resolution, scan::max_resolution,
                               std::to_string(scan::min_resolution) + ".." + std::to_string(scan::max_resolution)));
}

double support_option(const std::string& text) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  const std::string given = "--support " + single_quoted(files::printable(text, 40));
  if (end != text.data() + text.size() || (ec != std::errc() && ec != std::errc::result_out_of_range) || text.empty())
    usage_error(given + ": not a number");
  if (ec == std::errc::result_out_of_range || !std::isfinite(v) || v < 0 || v > scan::max_support)
    usage_error(given + ": out of range (0 for automatic, or up to " + std::to_string(int(scan::max_support)) +
                " diagonal)");
  return v;
}

int levels_option(const std::string& text) {
  return int(whole_option("--levels", text, 0, scan::max_levels,
                          "0 for automatic, or 1.." + std::to_string(scan::max_levels)));
}

CLI::Option* add_resolution_option(CLI::App* cmd, std::string& resolution) {
  return cmd
      ->add_option("--res", resolution,
                   "Samples along the grid's longest side (" + std::to_string(scan::min_resolution) + ".." +
                       std::to_string(scan::max_resolution) + ")")
      ->type_name("N")
      ->capture_default_str();
}

CLI::Option* add_worker_threads_option(CLI::App* cmd, int& threads, const char* help) {
  return cmd->add_option("--threads", threads, help)
      ->type_name("N")
      ->check(CLI::Range(0, max_threads).description(""))
      ->capture_default_str();
}

// ---------------------------------------------------------------------------------------------

struct BuildArgs {
  std::string input, output;
  std::string resolution = "128", support = "0", levels = "0";
  int threads = 0;
  bool quiet = false;
  bool measure = false;
  bool close_holes = false, open_holes = false;
};

void run_build(const BuildArgs& a) {
  // Everything that can be refused is refused before the fit starts.
  scan::BuildOptions options;
  options.resolution = resolution_option(a.resolution);
  options.support = support_option(a.support);
  options.levels = levels_option(a.levels);
  options.threads = a.threads;
  options.holes = a.close_holes ? scan::BuildOptions::Holes::close
                  : a.open_holes  ? scan::BuildOptions::Holes::open
                                  : scan::BuildOptions::Holes::automatic;
  std::string problem;
  if (!scan::check_options(options, problem)) throw CommandError(a.input + ": " + problem);
  if (scan::point_format_of(a.input) == scan::PointFormat::unknown)
    throw CommandError(a.input + ": unknown extension (expected .off, .obj, .xyz, .pwn or .ply)");
  std::string error;
  if (!files::check_outputs({a.input}, {a.output}, error)) throw CommandError(error);

  const auto t0 = std::chrono::steady_clock::now();
  ProgressBar bar(base_name(a.input), !a.quiet);
  VoxelGrid grid;
  scan::BuildReport report;
  const bool ok = scan::build_volume_from_file(
      a.input, options, grid, &report, [&](double f, const char* stage) { bar.update(f, stage); }, error);
  bar.finish();
  if (!ok && report.grid_too_large) usage_error(error);
  if (!ok) throw CommandError(error);
  if (!scan::save_fvol(grid, a.output, error)) throw CommandError(error);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (report.duplicates_merged > 0)
    std::fprintf(stderr, "furrow: %s: warning: %zu duplicate points merged\n", a.input.c_str(), report.duplicates_merged);
  if (a.quiet && !a.measure) return;
  const std::string thinned =
      report.points_fitted < report.points_used ? ", thinned to " + std::to_string(report.points_fitted) + " for the grid" : "";
  std::printf("%s: %ux%ux%u samples from %zu points (%s%s), %zu levels, %s, %.2f s\n", a.output.c_str(), grid.nx(),
              grid.ny(), grid.nz(), report.points_used, scan::describe_normals(report).c_str(), thinned.c_str(),
              report.levels.size(), scan::describe_holes(report, options).c_str(), seconds);
  if (a.measure) {
    scan::PointCloud cloud;
    if (!scan::read_point_file(a.input, cloud, error)) throw CommandError(error);
    scan::CleanReport clean;
    scan::clean_points(cloud, clean, problem);
    std::vector<scan::Point3> points(cloud.points.size());
    for (size_t i = 0; i < points.size(); ++i) points[i] = report.normalization.to_model(cloud.points[i]);
    std::vector<scan::Triangle> surface;
    scan::extract_zero_set(grid, surface);
    const scan::Residual r = scan::point_residual(points, surface, 0.1, a.threads);
    const scan::CrossingReport c = scan::crossing_report(grid, points);
    std::printf("residual: mean %.4f%%, max %.4f%% of the diagonal%s\n", 100 * r.mean, 100 * r.max,
                r.beyond_limit ? " (some points have no surface within 10%)" : "");
    std::printf("zero crossings: %zu cells, farthest %.2f%% of the diagonal from a point, %zu beyond 5%%\n", c.cells,
                100 * c.farthest, c.far_cells.size());
  }
  std::fflush(stdout);
}

// ---------------------------------------------------------------------------------------------

struct FunctionArgs {
  std::string name, output;
  std::string resolution = "128";
  int threads = 0;
};

void run_from_function(const FunctionArgs& a) {
  std::string name = a.name;
  if (name.rfind("builtin:", 0) == 0) name = name.substr(8);
  const Field* field = builtin_model(name.c_str());
  if (!field) {
    std::string known;
    for (const char* const* n = builtin_model_names(); n && *n; ++n) known += std::string(known.empty() ? "" : ", ") + *n;
    usage_error(a.name + ": unknown builtin object (known: " + known + ")");
  }
  const uint32_t resolution = resolution_option(a.resolution);
  std::string error;
  if (!files::check_output_path(a.output, error)) throw CommandError(error);

  // The object's box plus a few cells, so the surface never touches the grid's faces.
  const Box b = field->bounds();
  scan::Bounds box{{double(b.lo.x), double(b.lo.y), double(b.lo.z)},
                   {double(b.hi.x), double(b.hi.y), double(b.hi.z)}};
  const scan::Point3 e = box.extent();
  const double longest = std::max({e.x, e.y, e.z});
  const double pad = std::max(0.05 * longest, 3 * longest / double(resolution));
  box.lo = box.lo - scan::Point3{pad, pad, pad};
  box.hi = box.hi + scan::Point3{pad, pad, pad};
  scan::GridShape shape;
  // Decided by the options alone (the object is builtin): a usage error.
  if (!scan::grid_shape(box, resolution, shape, error)) usage_error(a.name + ": " + error);

  VoxelGrid grid(shape.n[0], shape.n[1], shape.n[2], shape.origin, shape.cell, fx{});
  // Planes of z in parallel; the samples are the core's own fixed-point values.
  const int threads = a.threads > 0 ? a.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (uint32_t k = uint32_t(t); k < shape.n[2]; k += uint32_t(threads))
        for (uint32_t j = 0; j < shape.n[1]; ++j)
          for (uint32_t i = 0; i < shape.n[0]; ++i) {
            const vec3 p{shape.origin.x + shape.cell * int32_t(i), shape.origin.y + shape.cell * int32_t(j),
                         shape.origin.z + shape.cell * int32_t(k)};
            grid.at(i, j, k) = field->value(p);
          }
    });
  for (std::thread& t : pool) t.join();
  grid.update_lipschitz();
  if (!scan::save_fvol(grid, a.output, error)) throw CommandError(error);
  std::printf("%s: %ux%ux%u samples of builtin:%s, Lipschitz bound %.3f\n", a.output.c_str(), grid.nx(), grid.ny(),
              grid.nz(), name.c_str(), double(grid.lipschitz()));
  std::fflush(stdout);
}

// ---------------------------------------------------------------------------------------------

uint32_t le32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

void run_info(const std::string& path) {
  std::vector<uint8_t> bytes;
  std::string error;
  if (!scan::read_scan_file(path, bytes, error)) throw CommandError(error);
  VoxelGrid grid;
  const FvolError e = VoxelGrid::parse(bytes.data(), bytes.size(), grid);
  if (e == FvolError::ok) {
    const Box b = grid.bounds();
    fx lo = fx::max(), hi = fx::min();
    size_t inside = 0;
    // The field's values at the nodes (an open scan's band included).
    for (uint32_t k = 0; k < grid.nz(); ++k)
      for (uint32_t j = 0; j < grid.ny(); ++j)
        for (uint32_t i = 0; i < grid.nx(); ++i) {
          const fx s = grid.node_value(i, j, k);
          lo = fmin(lo, s);
          hi = fmax(hi, s);
          inside += s < fx{};
        }
    std::printf("%s: %u x %u x %u samples, cell %.5f\n", path.c_str(), grid.nx(), grid.ny(), grid.nz(),
                double(grid.cell()));
    std::printf("  bounds (%.4f, %.4f, %.4f) .. (%.4f, %.4f, %.4f)\n", double(b.lo.x), double(b.lo.y),
                double(b.lo.z), double(b.hi.x), double(b.hi.y), double(b.hi.z));
    std::printf("  size %zu bytes; values %.4f .. %.4f, %.1f%% of samples inside; Lipschitz bound %.3f\n",
                bytes.size(), double(lo), double(hi), 100.0 * double(inside) / double(grid.samples().size()),
                double(grid.lipschitz()));
    if (grid.has_band()) std::printf("  \"no surface\" band: yes (an open scan: no surface beyond the band)\n");
    std::printf("  checksums: header ok, payload ok\n");
    std::fflush(stdout);
    return;
  }
  // A damaged file: say what its header claims and which checksum fails, then fail.
  static constexpr uint8_t magic[8] = {'F', 'V', 'O', 'L', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() >= fvol_header_size && std::equal(magic, magic + 8, bytes.begin())) {
    const uint8_t* h = bytes.data();
    const bool header_ok = crc32(h, 60) == le32(h + 60);
    const uint64_t payload = le32(h + 52);
    const bool complete = bytes.size() >= fvol_header_size + payload;
    const bool payload_ok = complete && crc32(h + fvol_header_size, size_t(payload)) == le32(h + 56);
    std::printf("%s: header claims %u x %u x %u samples, %zu bytes present\n", path.c_str(), le32(h + 16), le32(h + 20),
                le32(h + 24), bytes.size());
    std::printf("  checksums: header %s, payload %s\n", header_ok ? "ok" : "MISMATCH",
                !complete ? "incomplete" : (payload_ok ? "ok" : "MISMATCH"));
    std::fflush(stdout);
  }
  throw CommandError(path + ": not a usable .fvol volume: " + fvol_error_text(e));
}

}  // namespace

void add_volume_command(CLI::App& app) {
  CLI::App* volume = app.add_subcommand(
      "volume", "Make .fvol volumes from scanned points (compactly supported RBF fit) or builtin objects, and "
                "inspect them.");
  volume->require_subcommand(1);

  auto b = std::make_shared<BuildArgs>();
  CLI::App* build = volume->add_subcommand(
      "build", "Fit a scan (.off, .obj vertices, .xyz, .pwn, .ply) with Wendland RBFs and write its signed-distance grid.");
  build->add_option("INPUT", b->input, "Point file; its normals, else its faces' normals, are used when present")
      ->type_name("FILE")
      ->required();
  build->add_option("-o,--output", b->output, ".fvol file to write (replaced atomically)")->type_name("FILE")->required();
  add_resolution_option(build, b->resolution);
  build->add_option("--support", b->support,
                    "Finest support radius as a fraction of the bounding-box diagonal; 0: from the point spacing")
      ->type_name("R")
      ->capture_default_str();
  build->add_option("--levels", b->levels,
                    "Levels of the coarse-to-fine fit (up to " + std::to_string(scan::max_levels) +
                        "); 0: enough to span a quarter diagonal")
      ->type_name("L")
      ->capture_default_str();
  add_worker_threads_option(build, b->threads, "Worker threads; 0: one per core (the result is the same)");
  CLI::Option* close = build->add_flag(
      "--close-holes", b->close_holes,
      "Close the scan's openings with the fit's smooth caps (default: an open scan, one whose closed fit puts more "
      "than 1% of its surface beyond a few point spacings from the points, stays open where the points end)");
  build->add_flag("--open-holes", b->open_holes, "Leave the surface only near the points, even on a closed scan")
      ->excludes(close);
  build->add_flag("-q,--quiet", b->quiet, "No progress bar and no summary");
  build->add_flag("--measure", b->measure,
                  "Also print the residual (points to the grid's zero set) and the zero crossings' distance to the data");
  build->footer(
      "The model is centred and scaled so its longest side spans [-0.8, 0.8], with a margin of 0.2 around it\n"
      "(the grid grows where a closed-up hole bulges further). See docs/SCAN.md.");
  build->callback([b] { run_build(*b); });

  auto f = std::make_shared<FunctionArgs>();
  CLI::App* from = volume->add_subcommand("from-function", "Sample a builtin analytic object on a grid.");
  from->add_option("NAME", f->name, "sphere, torus, seashell, csg, ... (builtin:NAME also accepted)")->required();
  from->add_option("-o,--output", f->output, ".fvol file to write (replaced atomically)")->type_name("FILE")->required();
  add_resolution_option(from, f->resolution);
  add_worker_threads_option(from, f->threads, "Worker threads; 0: one per core");
  from->callback([f] { run_from_function(*f); });

  auto path = std::make_shared<std::string>();
  CLI::App* info = volume->add_subcommand("info", "Print an .fvol file's resolution, bounds, size and checksum state.");
  info->add_option("FILE", *path, ".fvol file")->required();
  info->callback([path] { run_info(*path); });
}

}  // namespace furrow::host
