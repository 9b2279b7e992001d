// The journal's cost per finished stroke, side by side in one run: drawing the stroke on the
// canvas (what the visitor waits for), appending it to the journal as the kiosk does (write()
// on the drawing thread, fdatasync on the syncing thread), and what writing and fdatasync on
// the drawing thread would cost instead. Strokes: the bundled demo's 11, drawn on the sphere at
// 1280x800 and appended `rounds` times (a journal of 11 * rounds strokes) in a folder on disk.
//
//   bench_journal [FOLDER] [rounds]      (default: the current folder, 20)
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "hal/replay/replay.hpp"
#include "host/kiosk/journal.hpp"
#include "host/model.hpp"
#include "host/recordings.hpp"
#include "host/session.hpp"
#include "host/stroke_feeder.hpp"

using namespace furrow;
using namespace furrow::host;
using Clock = std::chrono::steady_clock;

namespace {

double us_since(Clock::time_point t0) { return std::chrono::duration<double, std::micro>(Clock::now() - t0).count(); }
double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

const Size size{1280, 800};

// The demo drawn live: its strokes and each stroke's drawing time (begin to end).
std::vector<Stroke> draw_demo(Session& session, std::vector<double>& draw_us) {
  std::vector<Stroke> strokes;
  hal::ReplayOptions fast;
  fast.pace = hal::ReplayPace::fast;
  StrokeFeeder feeder(open_embedded_demo(fast), size);
  feeder.on_stroke_end([&](const Stroke& c) { strokes.push_back(c); });
  feeder.play_to_end(session.canvas());
  // Timed again stroke by stroke on the same canvas, as the journal's replay draws them.
  for (const Stroke& c : strokes) {
    const Clock::time_point t0 = Clock::now();
    draw_stroke(session.canvas(), c);
    draw_us.push_back(us_since(t0));
  }
  return strokes;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string folder = argc > 1 ? argv[1] : ".";
  const int rounds = argc > 2 ? std::max(1, std::atoi(argv[2])) : 20;
  Model model = Model::load("builtin:sphere");
  const ViewAngles view = model.preferred_view();
  Session session(std::move(model), size, view);
  session.render_background();
  std::vector<double> draw_us;
  const std::vector<Stroke> strokes = draw_demo(session, draw_us);

  // As the kiosk does it.
  const std::string path = folder + "/bench-journal";
  std::remove(path.c_str());
  std::vector<double> append_us;
  std::string error;
  JournalStats kiosk{};
  {
    std::unique_ptr<Journal> journal = Journal::open(path, JournalScene{"builtin:sphere", size, view}, error);
    if (!journal) {
      std::fprintf(stderr, "bench_journal: %s\n", error.c_str());
      return 1;
    }
    for (int r = 0; r < rounds; ++r)
      for (const Stroke& c : strokes) {
        const Clock::time_point t0 = Clock::now();
        journal->append_stroke(c);
        append_us.push_back(us_since(t0));
        // A visitor draws strokes apart; the syncing thread catches up in between.
        journal->flush();
      }
    kiosk = journal->stats();
  }
  std::remove(path.c_str());

  // Writing and syncing on the drawing thread instead.
  std::vector<double> inline_us;
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0600);
  for (int r = 0; r < rounds && fd >= 0; ++r)
    for (const Stroke& c : strokes) {
      const std::string record = encode_stroke(c);
      const Clock::time_point t0 = Clock::now();
      if (write(fd, record.data(), record.size()) != ssize_t(record.size()) || fdatasync(fd) != 0) return 1;
      inline_us.push_back(us_since(t0));
    }
  if (fd >= 0) close(fd);
  std::remove(path.c_str());

  size_t points = 0, bytes = 0;
  for (const Stroke& c : strokes) {
    points += c.points.size();
    bytes += encode_stroke(c).size();
  }
  std::printf("journal: %zu strokes (%zu points, %zu bytes a stroke on average), %d rounds, in %s\n", strokes.size(),
              points, bytes / strokes.size(), rounds, folder.c_str());
  std::printf("  drawing a stroke on the canvas       median %9.1f us\n", median(draw_us));
  std::printf("  kiosk: append (write, drawing thread) median %9.1f us  (%.4f of drawing it)\n", median(append_us),
              median(append_us) / median(draw_us));
  std::printf("  kiosk: fdatasync (syncing thread)     median %9.1f us  (max %lld)\n", double(kiosk.sync_us_median),
              static_cast<long long>(kiosk.sync_us_max));
  std::printf("  inline: write + fdatasync, drawing    median %9.1f us  (%.1f x the kiosk's append)\n", median(inline_us),
              median(inline_us) / median(append_us));
  return 0;
}
