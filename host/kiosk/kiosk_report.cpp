#include "host/kiosk/kiosk_report.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "host/commands.hpp"
#include "host/frame_hash.hpp"
#include "host/png.hpp"

namespace furrow::host {

std::string default_snapshot_path() {
  const char* runtime = std::getenv("XDG_RUNTIME_DIR");
  const std::string folder = runtime && *runtime ? runtime : "/tmp";
  return folder + "/furrow-kiosk.png";
}

void save_snapshot(const std::string& path, const Canvas& canvas) {
  std::string error;
  if (!write_png(path, canvas.framebuffer(), canvas.width(), canvas.height(), error)) throw CommandError(error);
  std::printf("snapshot: %s\n", path.c_str());
  std::printf("hash: %s\n", hash_hex(frame_hash(canvas.framebuffer(), canvas.width(), canvas.height())).c_str());
}

void print_kiosk_stats(const Display& display, const DisplayStats& drawing, const StrokeFeeder* feeder) {
  const DisplayStats& all = display.stats();
  const auto u = [](uint64_t v) { return static_cast<unsigned long long>(v); };
  std::printf("stats: video driver %s, renderer %s, present path %s, frame %dx%d, refresh %d Hz%s\n", display.driver().c_str(),
              display.renderer_name().c_str(), display.path() == PresentPath::surface ? "window surface" : "texture",
              display.frame_width(), display.frame_height(), display.refresh_hz(),
              display.headless() ? " (headless: simulated frame clock)" : "");
  std::printf("stats: frames presented %llu, upload batches %llu, rectangles %llu\n", u(all.frames_presented),
              u(all.frames_with_upload), u(all.rects_uploaded));
  std::printf("stats: uploaded %llu bytes in total, %llu in the largest batch, %.1f ms uploading, %.1f ms presenting, "
              "%llu pixels sent to the window system\n",
              u(all.bytes_uploaded), u(all.max_bytes_in_frame), double(all.upload_us) / 1000.0, double(all.present_us) / 1000.0,
              u(all.pixels_sent));
  const double ratio = drawing.full_frame_bytes ? double(drawing.bytes_uploaded) / double(drawing.full_frame_bytes) : 0.0;
  const double batches = double(drawing.frames_with_upload);
  std::printf("stats: while drawing: %llu batches, %llu bytes uploaded (%.0f per batch); full frames would be %llu "
              "bytes (%.0f per batch); dirty/full = %.3g\n",
              u(drawing.frames_with_upload), u(drawing.bytes_uploaded), batches ? double(drawing.bytes_uploaded) / batches : 0.0,
              u(drawing.full_frame_bytes), batches ? double(drawing.full_frame_bytes) / batches : 0.0, ratio);
  if (!feeder) return;
  const GestureCounts& g = feeder->counts();
  std::printf("stats: pen samples %llu, strokes %llu, taps %llu, long presses %llu, button presses %llu, tool changes %llu, "
              "arrivals in range %llu\n",
              u(feeder->samples_read()), u(g.strokes), u(g.taps), u(g.long_presses), u(g.button_presses), u(g.tool_changes),
              u(g.proximity_ins));
  if (g.pad_events) std::printf("stats: pad events %llu, actions %llu\n", u(g.pad_events), u(g.pad_actions));
}

void print_hatching_stats(const HatchPainter& painter, int hatch_count, const std::string& motif) {
  const HatchProgress& pr = painter.progress();
  std::printf("stats: hatching %s: %d motifs painted, %d skipped, %llu turtle steps%s\n", motif.c_str(), pr.motifs_done,
              pr.motifs_skipped, static_cast<unsigned long long>(pr.turtle_steps),
              pr.motifs_done + pr.motifs_skipped < hatch_count ? " (stopped)" : "");
}

void print_display_check(Display& display, const Canvas& canvas) {
  std::vector<uint32_t> shown;
  std::string error;
  if (!display.headless() || !display.read_back(shown, error)) return;
  // The overlays (tool strip, hint, cursor) lie over the frame on the way to the screen only.
  const std::vector<Rect> overlays = display.overlay_rects();
  bool same = shown.size() == size_t(canvas.width()) * size_t(canvas.height());
  for (int y = 0; same && y < canvas.height(); ++y)
    for (int x = 0; same && x < canvas.width(); ++x) {
      const bool covered = std::any_of(overlays.begin(), overlays.end(),
                                       [&](const Rect& r) { return x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1; });
      const size_t i = size_t(y) * size_t(canvas.width()) + size_t(x);
      same = covered || shown[i] == canvas.framebuffer()[i];
    }
  std::printf("stats: displayed frame %s the canvas framebuffer%s\n", same ? "matches" : "DIFFERS FROM",
              overlays.empty() ? "" : " outside the overlays");
}

void print_drawing_stats(const VisitorTools& tools) {
  const Visit& v = tools.visit();
  size_t entries = 0;
  for (size_t m = 0; m < v.models(); ++m) entries += v.history(m).entries();
  std::printf("stats: drawing %zu KiB and hatching %zu KiB of their %zu KiB bound (%zu entries on %zu models), %llu strokes "
              "or stamps refused at the bound\n",
              v.bytes() >> 10, v.underlay_bytes() >> 10, v.budget() >> 10, entries, v.models(),
              static_cast<unsigned long long>(tools.refused()));
}

}  // namespace furrow::host
