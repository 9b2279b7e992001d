#include "host/background_job.hpp"

#include <algorithm>
#include <system_error>

namespace furrow::host {

BackgroundJob::BackgroundJob(Canvas& canvas, int threads) : canvas_(canvas) {
  bands_ = (canvas.height() + render_band_rows - 1) / render_band_rows;
  band_done_ = std::make_unique<std::atomic<bool>[]>(size_t(bands_));
  for (int i = 0; i < bands_; ++i) band_done_[i].store(false, std::memory_order_relaxed);
  band_taken_.assign(size_t(bands_), false);
  if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::clamp(threads, 1, std::max(1, bands_));
  worker_stats_.resize(size_t(threads));
  for (int t = 0; t < threads; ++t) {
    try {
      workers_.emplace_back([this, t] { work(t); });
    } catch (const std::system_error&) {
      break;  // fewer threads than asked: the ones running share all bands
    }
  }
  if (workers_.empty()) work(0);  // no thread at all could start: render here
}

BackgroundJob::~BackgroundJob() {
  cancel();
  for (auto& w : workers_)
    if (w.joinable()) w.join();
}

void BackgroundJob::work(int worker) {
  for (;;) {
    if (cancelled_.load(std::memory_order_relaxed)) return;
    const int band = next_band_.fetch_add(1, std::memory_order_relaxed);
    if (band >= bands_) return;
    const int begin = band * render_band_rows;
    const int end = std::min(canvas_.height(), begin + render_band_rows);
    canvas_.render_background_rows(begin, end, &worker_stats_[size_t(worker)]);
    band_done_[band].store(true, std::memory_order_release);
    finished_bands_.fetch_add(1, std::memory_order_acq_rel);
  }
}

void BackgroundJob::take_finished(std::vector<Rect>& rows) {
  for (int band = 0; band < bands_; ++band) {
    if (band_taken_[size_t(band)] || !band_done_[band].load(std::memory_order_acquire)) continue;
    band_taken_[size_t(band)] = true;
    const int begin = band * render_band_rows;
    const int end = std::min(canvas_.height(), begin + render_band_rows);
    if (!rows.empty() && rows.back().y1 == begin) {
      rows.back().y1 = end;
    } else {
      rows.push_back({0, begin, canvas_.width(), end});
    }
  }
}

bool BackgroundJob::wait() {
  for (auto& w : workers_)
    if (w.joinable()) w.join();
  if (finished_bands_.load(std::memory_order_acquire) != bands_) return false;
  if (!finished_) {
    canvas_.finish_background();
    finished_ = true;
  }
  return true;
}

RenderStats BackgroundJob::stats() const {
  RenderStats sum;
  for (const auto& s : worker_stats_) sum += s;
  return sum;
}

}  // namespace furrow::host
