#include "host/kiosk/attract.hpp"

#include <cstdio>

#include "hal/settings/settings.hpp"
#include "host/commands.hpp"
#include "host/hatch_options.hpp"
#include "host/recordings.hpp"

namespace furrow::host {

std::vector<std::string> checked_attract_recordings(const std::string& folder) {
  std::vector<std::string> recordings;
  if (folder.empty()) return recordings;
  std::string error;
  if (!hal::settings::attract_recordings(folder, recordings, error)) throw CommandError("attract-folder: " + error);
  for (const std::string& path : recordings) check_recording_file(path);
  return recordings;
}

AttractSetup attract_setup(std::vector<std::string> recordings, const Motif* hatch_motif, const HatchParams* hatch_params,
                           const Model& model, const Camera& camera) {
  AttractSetup setup;
  setup.recordings = std::move(recordings);
  if (hatch_motif && hatch_params) {
    setup.motifs.push_back(*hatch_motif);
    setup.hatch.push_back(*hatch_params);
  } else {
    for (const char* name : attract_motifs) {
      setup.motifs.push_back(load_motif(name, false));
      setup.hatch.push_back(resolve_hatch_params(HatchOptionText{HatchOptionNames::kiosk, name}, model));
    }
  }
  for (HatchParams& p : setup.hatch) fit_hatch_to_view(p, model, camera);
  return setup;
}

AttractMode::AttractMode(Canvas& canvas, Size screen, AttractSetup setup)
    : canvas_(canvas), screen_(screen), setup_(std::move(setup)) {
  // The attract pen draws and does nothing else.
  setup_.drawing.hooks = FeederHooks{};
  setup_.drawing.pad_actions = gesture::PadActions{};
  setup_.drawing.sample_read = nullptr;  // nor is its input a visitor's to keep
  setup_.drawing.kept_strokes_budget_bytes = 0;  // nor its strokes
}

// The next recording in turn. One that cannot be read now (it was removed or changed since the
// kiosk started) is said once and passed over for the bundled demo: attract mode goes on.
std::unique_ptr<hal::PenSource> AttractMode::open_next() {
  hal::ReplayOptions options;
  options.pace = hal::ReplayPace::realtime;
  options.max_pause_us = setup_.max_pause_us;
  if (!setup_.recordings.empty()) {
    const std::string& path = setup_.recordings[next_recording_++ % setup_.recordings.size()];
    try {
      return open_recording(path, options);
    } catch (const CommandError& e) {
      std::fprintf(stderr, "furrow: attract: %s (playing the demo instead)\n", e.what());
    }
  }
  try {
    return open_embedded_demo(options);
  } catch (const CommandError& e) {
    std::fprintf(stderr, "furrow: attract: %s\n", e.what());
    return nullptr;
  }
}

void AttractMode::start(int64_t now_us) {
  stop();
  rounds_this_start_ = 0;
  next_round(now_us);
}

void AttractMode::next_round(int64_t now_us) {
  if (setup_.rounds_per_start > 0 && rounds_this_start_ >= setup_.rounds_per_start) {
    phase_ = Phase::resting;
    return;
  }
  ++rounds_this_start_;
  ++rounds_;
  std::unique_ptr<hal::PenSource> source = open_next();
  if (!source) {
    begin_painting(now_us);
    return;
  }
  feeder_ = std::make_unique<StrokeFeeder>(std::move(source), screen_, setup_.drawing);
  phase_ = Phase::playing;
}

void AttractMode::stop() {
  if (feeder_) strokes_done_ += feeder_->strokes();
  feeder_.reset();
  painter_.reset();
  phase_ = Phase::off;
}

void AttractMode::begin_painting(int64_t now_us) {
  if (feeder_) {
    feeder_->finish(canvas_);
    strokes_done_ += feeder_->strokes();
    feeder_.reset();
  }
  if (setup_.motifs.empty()) {
    phase_ = Phase::holding;
    hold_until_us_ = now_us + attract_hold_us;
    return;
  }
  const size_t i = next_motif_++ % setup_.motifs.size();
  const Motif& m = setup_.motifs[i];
  painter_ = m.is_polyline() ? std::make_unique<HatchPainter>(canvas_, m.polyline.data(), int(m.polyline.size()), setup_.hatch[i])
                             : std::make_unique<HatchPainter>(canvas_, m.lsystem, setup_.hatch[i]);
  phase_ = Phase::painting;
}

bool AttractMode::turn(int64_t now_us) {
  switch (phase_) {
    case Phase::off: return false;
    case Phase::playing: {
      const uint64_t before = feeder_->samples_read();
      const hal::SourceState state = feeder_->pump(canvas_, now_us);
      const bool drawn = feeder_->samples_read() != before;
      if (state == hal::SourceState::failed) std::fprintf(stderr, "furrow: attract: %s\n", feeder_->source().error().c_str());
      if (state == hal::SourceState::finished || state == hal::SourceState::failed) begin_painting(now_us);
      return drawn;
    }
    case Phase::painting:
      painter_->run(HatchPainter::frame_budget);
      if (painter_->finished()) {
        painter_.reset();
        phase_ = Phase::holding;
        hold_until_us_ = now_us + attract_hold_us;
      }
      return true;
    case Phase::holding:
      if (now_us < hold_until_us_) return false;
      canvas_.clear_ink();
      next_round(now_us);
      return true;
    case Phase::resting: return false;
  }
  return false;
}

int64_t AttractMode::next_due_us() const {
  switch (phase_) {
    case Phase::playing: return feeder_->source().next_due_us();
    case Phase::holding: return hold_until_us_;
    default: return -1;
  }
}

}  // namespace furrow::host
