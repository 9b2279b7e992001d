// furrow hatch: paint many motifs (L-system curves or a hand-drawn polyline) onto a model, the
// paper's hatching, headless and deterministic; optionally the skeletons as SVG polylines.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <optional>
#include <string>
#include <vector>

#include <time.h>
#include <unistd.h>

#include "device/hatch/hatch.hpp"
#include "host/commands.hpp"
#include "host/png.hpp"
#include "host/session.hpp"

namespace furrow::host {

namespace {

// A motif's expansion longer than this is refused before any painting starts.
constexpr uint64_t max_motif_commands = 4'000'000;
constexpr uint64_t max_motif_file_bytes = LSystem::max_text;

struct HatchOptions {
  std::string model = default_model_spec;
  std::string motif = "gosper";
  int order = 3;
  int count = 200;
  std::string size = format_size(default_size);
  std::string view;  // empty: the model's preferred view
  std::string motif_size = "0.12";
  uint32_t seed = 0;
  std::string tone = "width";
  bool light = false;
  std::string reference = "view-up";
  std::string rotation = "0";
  std::string rotation_jitter = "0";
  std::string step_noise = "0";
  std::string heading_noise = "0";
  std::string dash = "0";
  std::string gap = "0";
  std::string color = "2b2f3a";
  std::string width = "0.6,2.2";
  int budget = HatchPainter::frame_budget;
  std::string output;
  std::string svg;
  bool stats = false;
};

fx decimal(const std::string& text, const char* what) {
  fx v;
  if (!parse_decimal(text, v)) throw CommandError(std::string(what) + ": not a decimal number: '" + text + "'");
  return v;
}

fx degrees_to_radians(fx deg) { return deg * fx_pi / 180; }

// "furrow-polyline 1", then one "TURN_DEGREES FORWARD" pair per line ('#' comments).
bool parse_polyline(const std::string& path, const std::string& text, std::vector<PolylineStep>& out) {
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string a, b, extra;
    if (!(words >> a)) continue;
    if (!header) {
      if (a != "furrow-polyline") return false;
      if (!(words >> b) || b != "1" || (words >> extra))
        throw CommandError(path + ":" + std::to_string(number) + ": unsupported polyline version (expected 'furrow-polyline 1')");
      header = true;
      continue;
    }
    fx turn, forward;
    if (!(words >> b) || (words >> extra) || !parse_decimal(a, turn) || !parse_decimal(b, forward))
      throw CommandError(path + ":" + std::to_string(number) + ": expected 'TURN_DEGREES FORWARD'");
    if (forward.raw < 0) throw CommandError(path + ":" + std::to_string(number) + ": negative forward length");
    if (out.size() >= 100000) throw CommandError(path + ":" + std::to_string(number) + ": more than 100000 steps");
    out.push_back({degrees_to_radians(turn), forward});
  }
  if (!header) return false;
  if (out.empty()) throw CommandError(path + ": polyline motif has no steps");
  return true;
}

ToneMode parse_tone(const std::string& text, fx& threshold) {
  const std::string name = text.substr(0, text.find(':'));
  if (name == "threshold") {
    if (text.size() > name.size()) {
      threshold = decimal(text.substr(name.size() + 1), "--tone threshold level");
      if (threshold.raw < 0 || threshold > fx::from_int(1)) throw CommandError("--tone: threshold level must be in 0..1");
    }
    return ToneMode::threshold;
  }
  if (text.size() > name.size()) throw CommandError("--tone: only threshold takes a level: '" + text + "'");
  if (name == "none") return ToneMode::none;
  if (name == "width") return ToneMode::width;
  if (name == "color") return ToneMode::color;
  if (name == "density") return ToneMode::density;
  throw CommandError("--tone: expected none, width, color, density or threshold[:LEVEL], got '" + text + "'");
}

uint32_t parse_color(const std::string& text) {
  std::string hex = text[0] == '#' ? text.substr(1) : text;
  if (hex.size() != 6 || hex.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
    throw CommandError("--color: expected RRGGBB, got '" + text + "'");
  return 0xff000000u | uint32_t(std::stoul(hex, nullptr, 16));
}

void write_svg(const std::string& path, const Canvas& canvas, const PenStyle& style) {
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  {
    std::ofstream out(tmp);
    if (!out) throw CommandError(path + ": cannot create file");
    char color[8];
    std::snprintf(color, sizeof color, "#%06x", style.color & 0xffffffu);
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << canvas.width() << "\" height=\"" << canvas.height()
        << "\" viewBox=\"0 0 " << canvas.width() << " " << canvas.height() << "\">\n"
        << "<g fill=\"none\" stroke=\"" << color << "\" stroke-linecap=\"round\" stroke-linejoin=\"round\" stroke-width=\""
        << (style.min_width.raw + style.max_width.raw) / 131072.0 << "\">\n";
    // Only what the picture shows: pieces whose points the surface does not hide.
    const SurfaceBuffers& s = canvas.surface();
    auto visible = [&](const Projected& p) {
      const int x = p.x.to_int_floor(), y = p.y.to_int_floor();
      if (!p.in_front || x < 0 || y < 0 || x >= s.width || y >= s.height) return false;
      const int32_t d = s.depth[size_t(y) * s.width + x];
      if (d == depth_none) return false;
      const fx tolerance = canvas.camera().pixel_size_at(p.depth) * 8;
      return p.depth <= fx::from_raw(d) + tolerance;
    };
    bool open = false;
    for (const SkeletonPoint& sp : canvas.skeleton()) {
      const Projected p = canvas.camera().project(sp.point);
      const bool draw = sp.pen_down && visible(p);
      if (!draw) {
        if (open) out << "\"/>\n";
        open = false;
        if (visible(p)) {
          out << "<path d=\"M" << p.x.raw / 65536.0 << " " << p.y.raw / 65536.0;
          open = true;
        }
        continue;
      }
      if (!open) {
        out << "<path d=\"M" << p.x.raw / 65536.0 << " " << p.y.raw / 65536.0;
        open = true;
      } else {
        out << " L" << p.x.raw / 65536.0 << " " << p.y.raw / 65536.0;
      }
    }
    if (open) out << "\"/>\n";
    out << "</g>\n</svg>\n";
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw CommandError(path + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw CommandError(path + ": cannot rename temporary file into place");
  }
}

void run_hatch(const HatchOptions& o) {
  std::string error;
  if (!check_output_path(o.output, error)) throw CommandError(error);
  if (!o.svg.empty() && !check_output_path(o.svg, error)) throw CommandError(error);
  const Size size = parse_size(o.size);
  std::optional<ViewAngles> asked_view;
  if (!o.view.empty()) asked_view = parse_view(o.view);

  // The motif: a builtin name, or a file (L-system text or a polyline).
  LSystem lsys;
  std::vector<PolylineStep> polyline;
  LSystemError le = builtin_lsystem(o.motif.c_str(), lsys);
  if (le.code == LSystemErrorCode::unknown_motif) {
    if (access(o.motif.c_str(), R_OK) != 0)
      throw CommandError(o.motif + ": not a builtin motif (meander, dragon, hilbert, gosper, sierpinski, koch) nor a readable file");
    const std::vector<uint8_t> bytes = read_file(o.motif, max_motif_file_bytes);
    const std::string text(bytes.begin(), bytes.end());
    if (!parse_polyline(o.motif, text, polyline)) {
      le = LSystem::parse(text.data(), text.size(), lsys);
      if (le) {
        char buf[256];
        throw CommandError(o.motif + ": " + describe(le, buf, sizeof buf));
      }
    }
  } else if (le) {
    char buf[256];
    throw CommandError(o.motif + ": " + describe(le, buf, sizeof buf));
  }
  if (polyline.empty()) {
    const LSystemError ce = lsys.check(o.order, max_motif_commands);
    if (ce) {
      char buf[256];
      throw CommandError(o.motif + ": " + describe(ce, buf, sizeof buf));
    }
  }

  HatchParams params;
  params.count = o.count;
  params.order = o.order;
  params.seed = o.seed;
  params.tone = parse_tone(o.tone, params.threshold);
  params.tone_source = o.light ? ToneSource::light : ToneSource::view;
  if (o.reference == "view-up") params.reference = HatchReference::view_up;
  else if (o.reference == "curvature") params.reference = HatchReference::curvature;
  else throw CommandError("--reference: expected view-up or curvature, got '" + o.reference + "'");
  params.rotation = degrees_to_radians(decimal(o.rotation, "--rotation"));
  params.rotation_jitter = degrees_to_radians(decimal(o.rotation_jitter, "--rotation-jitter"));
  params.step_noise = decimal(o.step_noise, "--step-noise");
  params.heading_noise = degrees_to_radians(decimal(o.heading_noise, "--heading-noise"));
  params.style.color = parse_color(o.color);
  const size_t comma = o.width.find(',');
  if (comma == std::string::npos) throw CommandError("--width: expected MIN,MAX in pixels, got '" + o.width + "'");
  params.style.min_width = decimal(o.width.substr(0, comma), "--width");
  params.style.max_width = decimal(o.width.substr(comma + 1), "--width");
  if (params.style.min_width.raw <= 0 || params.style.max_width < params.style.min_width ||
      params.style.max_width > fx::from_int(64))
    throw CommandError("--width: need 0 < MIN <= MAX <= 64");

  Model model = Model::load(o.model);
  // Sizes are fractions of the model's larger side, so one command suits every model.
  const Box b = model.field().bounds();
  const fx side = fmax(fmax(b.hi.x - b.lo.x, b.hi.y - b.lo.y), b.hi.z - b.lo.z);
  const fx motif_fraction = decimal(o.motif_size, "--motif-size");
  if (motif_fraction.raw <= 0 || motif_fraction > fx::from_int(4)) throw CommandError("--motif-size: must be in (0, 4]");
  params.motif_size = motif_fraction * side;
  params.dash = decimal(o.dash, "--dash") * side;
  params.gap = decimal(o.gap, "--gap") * side;
  if (params.dash.raw < 0 || params.gap.raw < 0) throw CommandError("--dash/--gap: must not be negative");
  // Sub-steps follow the surface at about a pixel and a half, never coarser than the motif's step.
  const ViewAngles view = asked_view ? *asked_view : model.preferred_view();
  Session session(std::move(model), size, view);
  const Camera& cam = session.camera();
  const fx pixel = cam.pixel_size_at(dot(b.center() - cam.eye(), cam.forward()));
  params.turtle.max_substep = fmax(pixel * 3 / 2, fx::ratio(1, 2048));

  const int64_t t0 = monotonic_us();
  session.render_background();
  session.canvas().dirty().clear();
  const int64_t t1 = monotonic_us();

  std::unique_ptr<HatchPainter> painter =
      polyline.empty() ? std::make_unique<HatchPainter>(session.canvas(), lsys, params)
                       : std::make_unique<HatchPainter>(session.canvas(), polyline.data(), int(polyline.size()), params);
  // Wall time is what a frame waits; the thread's CPU time is the work itself, which a loaded
  // machine does not stretch (a preempted increment shows in the first, not in the second).
  auto cpu_us = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e6 + double(ts.tv_nsec) / 1e3;
  };
  std::vector<double> increments, increments_cpu;
  const double painting_cpu0 = cpu_us();
  while (!painter->finished()) {
    const int64_t a = monotonic_us();
    const double c = cpu_us();
    painter->run(o.budget);
    increments_cpu.push_back(cpu_us() - c);
    increments.push_back(double(monotonic_us() - a));
    session.canvas().dirty().clear();
    if (quit_requested()) throw CommandError("interrupted");
  }
  const int64_t t2 = monotonic_us();
  const double painting_cpu = cpu_us() - painting_cpu0;

  const Canvas& canvas = session.canvas();
  if (!write_png(o.output, canvas.framebuffer(), canvas.width(), canvas.height(), error)) throw CommandError(error);
  if (!o.svg.empty()) write_svg(o.svg, canvas, params.style);
  std::printf("hash: %s\n", hash_hex(frame_hash(canvas.framebuffer(), canvas.width(), canvas.height())).c_str());
  if (o.stats) {
    std::sort(increments.begin(), increments.end());
    std::sort(increments_cpu.begin(), increments_cpu.end());
    auto pct_of = [](const std::vector<double>& v, double p) {
      return v.empty() ? 0.0 : v[std::min(v.size() - 1, size_t(p * double(v.size() - 1) + 0.5))];
    };
    auto pct = [&](double p) { return pct_of(increments, p); };
    const HatchProgress& pr = painter->progress();
    std::printf("stats: background %.1f ms; painting %.1f ms (thread CPU time %.1f ms): %d motifs (%d skipped), %llu turtle "
                "steps, %d skeleton points\n",
                double(t1 - t0) / 1000.0, double(t2 - t1) / 1000.0, painting_cpu / 1000.0, pr.motifs_done, pr.motifs_skipped,
                static_cast<unsigned long long>(pr.turtle_steps), canvas.skeleton_size());
    std::printf("stats: %zu increments of %d steps: median %.2f ms, p99 %.2f ms, max %.2f ms; thread CPU time median %.2f ms, "
                "p99 %.2f ms, max %.2f ms\n",
                increments.size(), o.budget, pct(0.5) / 1000.0, pct(0.99) / 1000.0, pct(1.0) / 1000.0,
                pct_of(increments_cpu, 0.5) / 1000.0, pct_of(increments_cpu, 0.99) / 1000.0, pct_of(increments_cpu, 1.0) / 1000.0);
    const TurtleCounters& k = painter->turtle_counters();
    std::printf("stats: settles: %llu values, %llu gradients, %llu to the locator, %llu rescaled, %llu walked again shorter\n",
                static_cast<unsigned long long>(k.values), static_cast<unsigned long long>(k.gradients),
                static_cast<unsigned long long>(k.locator), static_cast<unsigned long long>(k.rescaled),
                static_cast<unsigned long long>(k.shortened));
  }
  std::fflush(stdout);
}

}  // namespace

void add_hatch_command(CLI::App& app) {
  auto o = std::make_shared<HatchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "hatch", "Hatch a model with motifs walked by the surface turtle (the paper's procedure); write a PNG, "
               "optionally an SVG of the visible skeletons, and print the frame's hash.");
  cmd->add_option("-m,--model", o->model, "builtin:NAME, FILE.fvol, or a point file (.off .obj .xyz .pwn .ply: built once, then cached)")->type_name("SPEC")->capture_default_str();
  cmd->add_option("--motif", o->motif, "meander, dragon, hilbert, gosper, sierpinski, koch, or a motif file")
      ->type_name("NAME|FILE")->capture_default_str();
  cmd->add_option("--order", o->order, "L-system order (a motif without rules repeats this many times)")
      ->check(CLI::Range(0, LSystem::max_order))->capture_default_str();
  cmd->add_option("--count", o->count, "Motifs to paint")->check(CLI::Range(1, 1000000))->capture_default_str();
  cmd->add_option("--size", o->size, "Image size in pixels")->type_name("WxH")->capture_default_str();
  cmd->add_option("--view", o->view, "Camera yaw and pitch in degrees (default: the model's own, 30,20 for the analytic objects, -60,10 for the head)")->type_name("YAW,PITCH");
  cmd->add_option("--motif-size", o->motif_size, "Motif extent as a fraction of the model's larger side")
      ->type_name("S")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the start points and the noise")->capture_default_str();
  cmd->add_option("--tone", o->tone, "none | width | color | density | threshold[:LEVEL] from the normal-to-view angle")
      ->capture_default_str();
  cmd->add_flag("--light", o->light, "Take the tone from the background's light instead of the view angle");
  cmd->add_option("--reference", o->reference, "Motif x axis: view-up (projected) or curvature (principal direction)")
      ->capture_default_str();
  cmd->add_option("--rotation", o->rotation, "Degrees added to each motif's orientation")->capture_default_str();
  cmd->add_option("--rotation-jitter", o->rotation_jitter, "Each motif turned by up to +- this many degrees")
      ->capture_default_str();
  cmd->add_option("--step-noise", o->step_noise, "Relative noise on each step's length (0.2 = +-20%)")->capture_default_str();
  cmd->add_option("--heading-noise", o->heading_noise, "Degrees of noise on the heading per step")->capture_default_str();
  cmd->add_option("--dash", o->dash, "Dash length (fraction of the model's side); 0 draws solid")->capture_default_str();
  cmd->add_option("--gap", o->gap, "Gap length between dashes (fraction of the model's side)")->capture_default_str();
  cmd->add_option("--color", o->color, "Ink colour")->type_name("RRGGBB")->capture_default_str();
  cmd->add_option("--width", o->width, "Stroke width range in pixels (tone picks within it)")->type_name("MIN,MAX")
      ->capture_default_str();
  cmd->add_option("--budget", o->budget, "Work per increment (one kiosk frame), in turtle sub-steps")
      ->check(CLI::Range(1, 10000000))->capture_default_str();
  cmd->add_option("-o,--output", o->output, "PNG file to write")->type_name("FILE")->required();
  cmd->add_option("--svg", o->svg, "Also write the visible skeletons as SVG polylines")->type_name("FILE");
  cmd->add_flag("--stats", o->stats, "Print timings: background, painting, increment latency");
  cmd->footer(
      "Motif files: L-system text (see docs/MOTIFS.md), or 'furrow-polyline 1' followed by one\n"
      "'TURN_DEGREES FORWARD' pair per line for a hand-drawn motif.");
  cmd->callback([o] { run_hatch(*o); });
}

}  // namespace furrow::host
