// What is kept of each visitor: their pen input (from the pen's first proximity after an idle
// reset to the next reset, spooled to disk as it comes), and at the reset, before the canvas is cleaned, the gallery's
// session (gallery.hpp) and the input as an .fpen file of its own (`--record-sessions DIR`);
// then the journal restarts empty for the next visitor.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "device/canvas/canvas.hpp"
#include "hal/replay/replay.hpp"
#include "host/kiosk/gallery.hpp"
#include "host/kiosk/idle.hpp"
#include "host/kiosk/journal.hpp"

namespace furrow::host {

// A visit is recorded up to this many samples (half an hour at 200 Hz, about 13 MB on disk);
// the rest of a longer visit is not recorded (one log line).
inline constexpr size_t max_visit_samples = 360'000;

// The visitor's input, written to a spool file as it arrives (RecordingWriter: one line per
// sample, so a crash keeps every sample read before it), from the first sample in proximity on.
// It holds no samples: 344 bytes and its folders' names, whatever the visit's length. A spool that cannot be
// made, or a write that fails (a full disk), costs one log line a visit; the drawing goes on.
class VisitRecorder {
 public:
  // `folders`: where the spool may go, the first that can be written (none: nothing is recorded).
  explicit VisitRecorder(std::vector<std::string> folders) : folders_(std::move(folders)) {}
  // Every sample read; recorded from the first one in proximity on.
  void sample(const hal::PenDeviceInfo& info, const hal::PenSample& s);
  bool recording() const { return writer_.is_open(); }
  // Closes the visit's spool: the closed recording (the caller moves or removes it), or "" when
  // nothing was recorded. The next visitor starts at the pen's next proximity.
  std::string take();

 private:
  void start(const hal::PenDeviceInfo& info);

  std::vector<std::string> folders_;
  hal::RecordingWriter writer_;
  std::string spool_;  // where take() finds the closed spool
  int64_t visits_ = 0;  // makes each spool's name unique
  bool started_ = false, full_ = false, failed_ = false;
};

// The name every spool file starts with, in its folder (hidden: `furrow gallery` lists no such).
inline constexpr const char* visit_spool_prefix = ".visit-input-";

// Spools a kiosk that stopped without closing them left in `folders` (a crash, a power cut):
// each is kept as that visitor's recording in `record_folder` (named after its last write) when
// there is one, else removed; one log line each. A spool another process still writes is left.
void recover_visit_spools(const std::vector<std::string>& folders, const std::string& record_folder);

struct VisitArchiveSetup {
  Gallery* gallery = nullptr;  // none: no gallery
  std::string record_folder;   // --record-sessions, or ""
  Journal* journal = nullptr;  // compacted at each reset
  double dpi = 96;             // the screen's, for the SVG's millimetres
};

class VisitArchive : public IdleListener {
 public:
  // `strokes`: the strokes in force now (the kiosk loop's).
  // The spool goes into the gallery's folder, else the --record-sessions folder; spools a crash
  // left there are recovered first (recover_visit_spools).
  VisitArchive(const Canvas& canvas, std::function<StrokeList()> strokes, VisitArchiveSetup setup);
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
  // The closed spool `input` becomes the --record-sessions file (a copy when the gallery takes
  // it too), or is removed when there is no such folder.
  void record(const std::string& input, int64_t when_s, bool gallery_takes_it);

  const Canvas& canvas_;
  std::function<StrokeList()> strokes_;
  VisitArchiveSetup setup_;
  VisitRecorder recorder_;
};

}  // namespace furrow::host
