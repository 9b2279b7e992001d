// What the kiosk prints when it stops: the snapshot it saved, and with --stats what the display
// uploaded and presented (against what full-frame uploads would have cost) and the hatching's
// progress.
#pragma once

#include <string>

#include "device/hatch/hatch.hpp"
#include "host/display/display.hpp"
#include "host/kiosk/tools.hpp"
#include "host/stroke_feeder.hpp"

namespace furrow::host {

// $XDG_RUNTIME_DIR/furrow-kiosk.png, else /tmp/furrow-kiosk.png.
std::string default_snapshot_path();
// Writes the frame as PNG and prints its path and hash. Throws CommandError.
void save_snapshot(const std::string& path, const Canvas& canvas);
// `feeder` may be null (no pen came).
void print_kiosk_stats(const Display& display, const DisplayStats& drawing, const StrokeFeeder* feeder);
// The visitor's drawing against its memory bound.
void print_drawing_stats(const VisitorTools& tools);
// Headless: whether the texture the display holds is the canvas's framebuffer.
void print_display_check(Display& display, const Canvas& canvas);
// `hatch_count` is how many motifs were asked for.
void print_hatching_stats(const HatchPainter& painter, int hatch_count, const std::string& motif);

}  // namespace furrow::host
