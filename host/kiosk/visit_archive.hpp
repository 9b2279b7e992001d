// What is kept of each visitor: their pen input (from the pen's first proximity after an idle
// reset to the next reset), and at the reset, before the canvas is cleaned, the gallery's
// session (gallery.hpp) and the input as an .fpen file of its own (`--record-sessions DIR`);
// then the journal restarts empty for the next visitor.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "device/canvas/canvas.hpp"
#include "hal/replay/replay.hpp"
#include "host/kiosk/gallery.hpp"
#include "host/kiosk/idle.hpp"
#include "host/kiosk/journal.hpp"

namespace furrow::host {

// A visitor's input is kept in memory up to this many samples (half an hour at 200 Hz, about
// 14 MB); the rest of a longer visit is not recorded (one log line).
inline constexpr size_t max_visit_samples = 360'000;

class VisitRecorder {
 public:
  // Every sample read; kept from the first one in proximity on.
  void sample(const hal::PenDeviceInfo& info, const hal::PenSample& s);
  bool empty() const { return visit_.samples.empty(); }
  // The visitor's input; the next visitor starts at the pen's next proximity.
  hal::Recording take();

 private:
  hal::Recording visit_;
  bool full_ = false;
};

struct VisitArchiveSetup {
  Gallery* gallery = nullptr;  // none: no gallery
  std::string record_folder;   // --record-sessions, or ""
  Journal* journal = nullptr;  // compacted at each reset
  double dpi = 96;             // the screen's, for the SVG's millimetres
};

class VisitArchive : public IdleListener {
 public:
  // `strokes`: the strokes in force now (the kiosk loop's).
  VisitArchive(const Canvas& canvas, std::function<StrokeList()> strokes, VisitArchiveSetup setup)
      : canvas_(canvas), strokes_(std::move(strokes)), setup_(std::move(setup)) {}
  // The feeder's sample_read: the input of the visitor.
  std::function<void(const hal::PenDeviceInfo&, const hal::PenSample&)> sample_tap() {
    return [this](const hal::PenDeviceInfo& info, const hal::PenSample& s) { recorder_.sample(info, s); };
  }
  // Before the reset: the gallery's session when the visitor drew anything, the recording, then
  // the journal restarts.
  void idle_reset() override;
  // At exit: the visitor still drawing is recorded too (the journal keeps their picture).
  void finish();

 private:
  void record(const hal::Recording& input, int64_t when_s);

  const Canvas& canvas_;
  std::function<StrokeList()> strokes_;
  VisitArchiveSetup setup_;
  VisitRecorder recorder_;
};

}  // namespace furrow::host
