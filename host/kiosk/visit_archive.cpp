#include "host/kiosk/visit_archive.hpp"

#include <cstdio>
#include <ctime>

#include "files/files.hpp"
#include "host/recordings.hpp"

namespace furrow::host {

void VisitRecorder::sample(const hal::PenDeviceInfo& info, const hal::PenSample& s) {
  if (visit_.samples.empty()) {
    if (!s.in_proximity) return;
    visit_.info = info;
  }
  if (visit_.samples.size() >= max_visit_samples) {
    if (!full_) std::fprintf(stderr, "furrow: visit longer than %zu samples: the rest is not recorded\n", max_visit_samples);
    full_ = true;
    return;
  }
  visit_.samples.push_back(s);
}

hal::Recording VisitRecorder::take() {
  hal::Recording r = std::move(visit_);
  visit_ = {};
  full_ = false;
  return r;
}

void VisitArchive::record(const hal::Recording& input, int64_t when_s) {
  if (setup_.record_folder.empty() || input.samples.empty()) return;
  std::string error;
  const std::string path = setup_.record_folder + "/" + unused_name(setup_.record_folder, when_s, ".fpen");
  if (!write_fpen(input, path, error)) std::fprintf(stderr, "furrow: record-sessions: %s (the kiosk goes on)\n", error.c_str());
}

void VisitArchive::idle_reset() {
  hal::Recording input = recorder_.take();
  const int64_t now = int64_t(std::time(nullptr));
  const StrokeList strokes = strokes_();
  record(input, now);
  if (setup_.gallery && !strokes.empty()) setup_.gallery->save(VisitWork{canvas_, strokes, std::move(input), setup_.dpi, now});
  if (setup_.journal) setup_.journal->restart();
}

void VisitArchive::finish() { record(recorder_.take(), int64_t(std::time(nullptr))); }

}  // namespace furrow::host
