// The bundled demo drawn in the process on a small sphere, stroke by stroke: the reference that
// the journal's tests compare restored pictures with; and a longer recording made of the demo
// drawn again and again, each time shifted, for the test that kills the kiosk while it draws.
#pragma once

#include <cstdint>
#include <fstream>
#include <sstream>
#include <memory>
#include <string>
#include <vector>

#include "hal/replay/replay.hpp"
#include "host/frame_hash.hpp"
#include "host/kiosk/journal.hpp"
#include "host/model.hpp"
#include "host/recordings.hpp"
#include "host/session.hpp"
#include "host/stroke_feeder.hpp"

namespace furrow_test {

inline const furrow::host::Size demo_size{160, 120};
inline const std::string model_spec = "builtin:sphere";
// The kiosk's options for the same picture.
inline const std::vector<std::string> demo_scene_options{"--model", model_spec, "--size", "160x120"};

inline std::unique_ptr<furrow::host::Session> fresh_session() {
  furrow::host::Model model = furrow::host::Model::load(model_spec);
  const furrow::host::ViewAngles view = model.preferred_view();
  auto s = std::make_unique<furrow::host::Session>(std::move(model), demo_size, view);
  s->render_background(1);
  return s;
}

inline furrow::host::JournalScene scene_of(const furrow::host::Session& s) {
  return {model_spec, s.size(), furrow::host::Model::load(model_spec).preferred_view()};
}

inline uint64_t hash_of(const furrow::host::Session& s) {
  return furrow::host::frame_hash(s.canvas().framebuffer(), s.size().width, s.size().height);
}

// The demo's finished strokes and the hash after each one (hashes[0]: before any).
struct DemoDrawn {
  std::vector<furrow::Stroke> strokes;
  std::vector<uint64_t> hashes;
};

// A recording (empty path: the bundled demo) drawn live.
inline DemoDrawn drawn_from(const std::string& recording) {
  DemoDrawn out;
  std::unique_ptr<furrow::host::Session> s = fresh_session();
  out.hashes.push_back(hash_of(*s));
  furrow::hal::ReplayOptions fast;
  fast.pace = furrow::hal::ReplayPace::fast;
  furrow::host::StrokeFeeder feeder(recording.empty() ? furrow::host::open_embedded_demo(fast)
                                                      : furrow::host::open_recording(recording, fast),
                                    demo_size);
  feeder.on_stroke_end([&](const furrow::Stroke& c) {
    out.strokes.push_back(c);
    out.hashes.push_back(hash_of(*s));
  });
  feeder.play_to_end(s->canvas());
  return out;
}

inline const DemoDrawn& demo_drawn() {
  static const DemoDrawn drawn = drawn_from("");
  return drawn;
}

// Writes data/demo.fpen `repetitions` times over as one recording at `path`: each copy later
// than the one before and shifted on the tablet (the demo keeps within x 14955..32355 of
// 0..44704 and y 8973..22372 of 0..27940), so every stroke adds pixels of its own.
inline void write_repeated_demo(const std::string& path, int repetitions) {
  std::ifstream in(std::string(FURROW_SOURCE_DIR) + "/data/demo.fpen");
  std::string line, header, samples_text;
  std::vector<std::string> samples;
  bool in_samples = false;
  while (std::getline(in, line)) {
    if (!in_samples) {
      header += line + "\n";
      in_samples = line == "samples";
    } else if (!line.empty() && line[0] != '#') {
      samples.push_back(line);
    }
  }
  std::ofstream out(path);
  out << header;
  int64_t t0 = 0, last = 0;
  for (int r = 0; r < repetitions; ++r) {
    const int dx = (r % 5) * 2400 - 4800, dy = (r / 5 % 4) * 1500 - 2250;
    for (const std::string& s : samples) {
      std::istringstream fields(s);
      int64_t t = 0, x = 0, y = 0;
      std::string rest;
      fields >> t >> x >> y;
      std::getline(fields, rest);
      last = t0 + t;
      out << last << ' ' << x + dx << ' ' << y + dy << rest << '\n';
    }
    t0 = last + 100'000;
  }
}

}  // namespace furrow_test
