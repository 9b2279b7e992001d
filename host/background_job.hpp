// Renders the background of a canvas over worker threads while the caller keeps control, so a
// display can show finished rows and stay responsive. Rows go out in bands of
// render_band_rows to whichever thread is free; the pixels do not depend on the split.
#pragma once

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "device/canvas/canvas.hpp"
#include "device/render/render.hpp"

namespace furrow::host {

class BackgroundJob {
 public:
  // threads <= 0: one per core.
  BackgroundJob(Canvas& canvas, int threads);
  ~BackgroundJob();  // cancels and joins
  BackgroundJob(const BackgroundJob&) = delete;
  BackgroundJob& operator=(const BackgroundJob&) = delete;

  // Appends the row ranges [begin, end) finished since the last call. Their rows of
  // canvas.surface() are complete and will not change again (Canvas::compose_rows shows them).
  void take_finished(std::vector<Rect>& rows);
  bool done() const { return finished_bands_.load(std::memory_order_acquire) == bands_; }
  // Waits for every band, then composes the frame (Canvas::finish_background). Returns false
  // when the job was cancelled before the end.
  bool wait();
  void cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  int threads() const { return int(workers_.size()) + (workers_.empty() ? 1 : 0); }
  RenderStats stats() const;

 private:
  void work(int worker);
  Canvas& canvas_;
  int bands_ = 0;
  std::atomic<int> next_band_{0};
  std::atomic<int> finished_bands_{0};
  std::atomic<bool> cancelled_{false};
  std::unique_ptr<std::atomic<bool>[]> band_done_;
  std::vector<bool> band_taken_;  // bands already reported by take_finished
  std::vector<RenderStats> worker_stats_;
  std::vector<std::thread> workers_;
  bool finished_ = false;
};

}  // namespace furrow::host
