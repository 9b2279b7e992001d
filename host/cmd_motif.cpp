// furrow motif: the motifs the hatcher paints: list the builtin ones, check a motif file, and
// save a hand-drawn stroke from a pen recording as a polyline motif (turtle commands).

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "device/lsystem/lsystem.hpp"
#include "files/files.hpp"
#include "gesture/gesture.hpp"
#include "host/commands.hpp"
#include "host/motif_file.hpp"
#include "host/recordings.hpp"
#include "host/stroke_feeder.hpp"

namespace furrow::host {

namespace {

struct MotifOptions {
  std::string file;
  std::string recording;
  int stroke = 1;
  std::string output;
  int order = -1;
};

void run_list() {
  size_t n = 0;
  const BuiltinMotif* m = builtin_motifs(n);
  for (size_t i = 0; i < n; ++i) {
    LSystem l;
    builtin_lsystem(m[i].name, l);
    const LSystemCounts c = l.counts(3);
    std::printf("%-11s angle %6.2f  order 3: %llu segments\n", m[i].name, double(l.angle_degrees()),
                static_cast<unsigned long long>(c.draws));
  }
}

void run_check(const MotifOptions& o) {
  const Motif motif = load_motif(o.file, true);
  if (motif.is_polyline()) {
    if (o.order >= 0) throw CommandError(o.file + ": a polyline motif has no order (--order is for L-systems)");
    std::printf("%s: polyline, %zu steps\n", o.file.c_str(), motif.polyline.size());
    return;
  }
  const LSystem& l = motif.lsystem;
  const int order = o.order >= 0 ? o.order : l.default_order();
  check_motif_order(motif, order);
  const LSystemCounts c = l.counts(order);
  std::printf("%s: L-system '%s', angle %.4f, order %d: %llu segments, %llu commands\n", o.file.c_str(), l.name(),
              double(l.angle_degrees()), order, static_cast<unsigned long long>(c.draws),
              static_cast<unsigned long long>(c.commands));
}

// The stroke's screen points become turn/forward pairs; lengths are in units of the stroke's
// larger side / 16, so the motif keeps its shape at any --motif-size.
void run_from_recording(const MotifOptions& o) {
  std::string error;
  if (!files::check_outputs({o.recording}, {o.output}, error)) throw CommandError(error);
  const hal::Recording rec = load_recording_file(o.recording);
  const Size screen{4096, 4096};
  gesture::StrokeSegmenter seg(rec.info, screen_mapping(rec.info, screen));
  std::vector<std::vector<std::pair<double, double>>> strokes;
  for (const hal::PenSample& s : rec.samples) {
    seg.feed(s, [&](const gesture::StrokeEvent& ev) {
      if (ev.type == gesture::StrokeEventType::begin) strokes.emplace_back();
      if (ev.type != gesture::StrokeEventType::end && !strokes.empty())
        strokes.back().emplace_back(double(ev.x), double(ev.y));
    });
  }
  if (o.stroke < 1 || size_t(o.stroke) > strokes.size())
    throw CommandError(o.recording + ": has " + std::to_string(strokes.size()) + " strokes, no stroke " + std::to_string(o.stroke));
  const auto& pts = strokes[size_t(o.stroke) - 1];
  double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
  for (const auto& [x, y] : pts) {
    lo_x = std::fmin(lo_x, x); hi_x = std::fmax(hi_x, x);
    lo_y = std::fmin(lo_y, y); hi_y = std::fmax(hi_y, y);
  }
  const double side = std::fmax(hi_x - lo_x, hi_y - lo_y);
  if (pts.size() < 2 || side <= 0) throw CommandError(o.recording + ": stroke " + std::to_string(o.stroke) + " does not move");
  const double unit = side / 16, min_piece = side / 200;
  std::string text = "furrow-polyline 1\n# from " + o.recording + ", stroke " + std::to_string(o.stroke) +
                     "; TURN_DEGREES FORWARD per line, 16 units across\n";
  // Screen y points down; turtle turns are counter-clockwise seen from outside.
  double heading = 0, px = pts[0].first, py = pts[0].second;
  int lines = 0;
  for (size_t i = 1; i < pts.size(); ++i) {
    const double dx = pts[i].first - px, dy = -(pts[i].second - py);
    const double len = std::hypot(dx, dy);
    if (len < min_piece && i + 1 < pts.size()) continue;
    const double dir = std::atan2(dy, dx) * 180.0 / M_PI;
    double turn = dir - heading;
    while (turn > 180) turn -= 360;
    while (turn < -180) turn += 360;
    char line[64];
    std::snprintf(line, sizeof line, "%.3f %.4f\n", lines == 0 ? dir : turn, len / unit);
    text += line;
    heading = dir;
    px = pts[i].first;
    py = pts[i].second;
    ++lines;
  }
  if (!files::write_file_atomically(o.output, text, error)) throw CommandError(error);
  std::printf("%s: %d steps from stroke %d of %s\n", o.output.c_str(), lines, o.stroke, o.recording.c_str());
}

}  // namespace

void add_motif_command(CLI::App& app) {
  auto o = std::make_shared<MotifOptions>();
  CLI::App* cmd = app.add_subcommand("motif", "Motifs for furrow hatch: list, check, or save a hand-drawn stroke.");
  cmd->require_subcommand(1);
  CLI::App* list = cmd->add_subcommand("list", "List the builtin L-system motifs.");
  list->callback([] { run_list(); });
  CLI::App* check = cmd->add_subcommand("check", "Read a motif (a builtin name, an L-system or a polyline file) and print its size.");
  check->add_option("FILE", o->file, "Motif file (L-system text or furrow-polyline), or a builtin name")->required();
  check->add_option("--order", o->order, "Order to size (default: the file's own)")->check(CLI::Range(0, LSystem::max_order));
  check->callback([o] { run_check(*o); });
  CLI::App* from = cmd->add_subcommand("from-recording", "Save one stroke of a pen recording as a polyline motif.");
  from->add_option("RECORDING", o->recording, "Pen recording (.fpen)")->required();
  from->add_option("--stroke", o->stroke, "Which stroke (1 = first)")->capture_default_str();
  from->add_option("-o,--output", o->output, "Motif file to write")->required();
  from->callback([o] { run_from_recording(*o); });
}

}  // namespace furrow::host
