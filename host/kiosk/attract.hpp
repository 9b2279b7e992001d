// Attract mode: while no visitor is near, the kiosk draws by itself. It plays its recordings in
// turn (the [kiosk] attract-folder's, else the bundled demo) at their recorded pace, each stroke
// drawn as a visitor's would be (a StrokeFeeder of its own, the kiosk's brush), then paints one
// of the paper's motifs over the object a frame's budget per turn, holds the picture a moment,
// clears it and begins the next. Its pen is not the visitor's: nothing it draws reaches the
// journal, the history or the gallery, and the loop still reads the real pen every frame.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "device/hatch/hatch.hpp"
#include "hal/replay/replay.hpp"
#include "host/model.hpp"
#include "host/motif_file.hpp"
#include "host/stroke_feeder.hpp"

namespace furrow::host {

// How long a finished picture stays before the next recording begins.
inline constexpr int64_t attract_hold_us = 6'000'000;
// The builtin motifs painted in turn when the kiosk was given none.
inline constexpr const char* attract_motifs[] = {"gosper", "dragon", "hilbert", "meander", "sierpinski"};

struct AttractSetup {
  std::vector<std::string> recordings;  // .fpen files, checked; none: the bundled demo
  std::vector<Motif> motifs;            // painted in turn after each recording; none: no painting
  std::vector<HatchParams> hatch;       // one for each motif, fitted to the view
  int64_t max_pause_us = 0;             // a recording's pauses cut to this (0: as recorded)
  // Rounds from one start() to the next (0: no limit). A headless replay plays one, so a long
  // pause in it is skipped rather than drawn through on the simulated clock.
  int rounds_per_start = 0;
  FeederOptions drawing;                // the brush and filters; hooks, pad actions unused
};

// The recordings of the [kiosk] attract-folder, each checked whole (throws CommandError naming
// the file and line); none for "" (the bundled demo).
std::vector<std::string> checked_attract_recordings(const std::string& folder);
// What attract mode plays: `recordings`, then the kiosk's --hatch motif (when given), else the
// builtins in turn, each with its look fitted to the view.
AttractSetup attract_setup(std::vector<std::string> recordings, const Motif* hatch_motif, const HatchParams* hatch_params,
                           const Model& model, const Camera& camera);

class AttractMode {
 public:
  AttractMode(Canvas& canvas, Size screen, AttractSetup setup);

  // Begins with the next recording in turn, on a canvas the caller has cleared.
  void start(int64_t now_us);
  // Ends at once; the ink it drew is the caller's to clear.
  void stop();
  bool active() const { return phase_ != Phase::off; }
  // One turn of the loop: the samples due by now drawn, or a frame's budget of the motif, or
  // the hold. True when something was drawn.
  bool turn(int64_t now_us);
  // Drawing goes on without waiting for input (a motif is being painted).
  bool painting() const { return phase_ == Phase::painting; }
  // When the next sample or the end of the hold is due on the loop's clock; -1: none.
  int64_t next_due_us() const;
  // Strokes drawn and rounds begun since the kiosk started.
  uint64_t strokes() const { return strokes_done_ + (feeder_ ? feeder_->strokes() : 0); }
  uint64_t rounds() const { return rounds_; }

 private:
  // resting: the rounds of this start are done; active, drawing nothing, until stopped.
  enum class Phase : uint8_t { off, playing, painting, holding, resting };
  void next_round(int64_t now_us);
  std::unique_ptr<hal::PenSource> open_next();
  void begin_painting(int64_t now_us);

  Canvas& canvas_;
  Size screen_;
  AttractSetup setup_;
  Phase phase_ = Phase::off;
  std::unique_ptr<StrokeFeeder> feeder_;
  std::unique_ptr<HatchPainter> painter_;
  size_t next_recording_ = 0, next_motif_ = 0;
  uint64_t rounds_ = 0, strokes_done_ = 0;
  int rounds_this_start_ = 0;
  int64_t hold_until_us_ = 0;
};

}  // namespace furrow::host
