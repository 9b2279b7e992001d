// Per pen sample latency (sample in -> dirty rectangle composited) and the cost of presenting
// dirty rectangles against presenting the whole frame, replaying the bundled demo.
//
//   build/bin/bench_canvas [--model NAME] [--size WxH] [--repeat N] [RECORDING]
#include <SDL.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "calib/calib.hpp"
#include "device/canvas/canvas.hpp"
#include "gesture/gesture.hpp"
#include "hal/replay/replay.hpp"

using namespace furrow;
using Clock = std::chrono::steady_clock;

namespace {

double us_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, size_t(p * double(v.size() - 1) + 0.5));
  return v[i];
}

void render_background(Canvas& canvas) {
  const int h = canvas.height();
  std::thread other([&] { canvas.render_background_rows(h / 2, h); });
  canvas.render_background_rows(0, h / 2);
  other.join();
  canvas.finish_background();
}

}  // namespace

int main(int argc, char** argv) {
  std::string model = "seashell", recording = std::string(FURROW_SOURCE_DIR) + "/data/demo.fpen";
  int width = 1920, height = 1080, repeat = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--model" && i + 1 < argc) model = argv[++i];
    else if (a == "--size" && i + 1 < argc) std::sscanf(argv[++i], "%dx%d", &width, &height);
    else if (a == "--repeat" && i + 1 < argc) repeat = std::atoi(argv[++i]);
    else recording = a;
  }
  const Field* field = builtin_model(model.c_str());
  if (!field) { std::fprintf(stderr, "bench_canvas: unknown model %s\n", model.c_str()); return 1; }
  hal::Recording rec;
  std::string error;
  if (!hal::load_recording(recording, rec, error)) { std::fprintf(stderr, "bench_canvas: %s\n", error.c_str()); return 1; }

  const Camera camera = Camera::framing(field->bounds(), fx::from_int(25), fx::from_int(20), width, height);
  const calib::Area area{rec.info.x.min, rec.info.y.min, rec.info.x.max, rec.info.y.max};
  const calib::PenToScreen mapping(area, width, height);

  if (!std::getenv("SDL_VIDEODRIVER")) setenv("SDL_VIDEODRIVER", "offscreen", 1);
  if (SDL_Init(SDL_INIT_VIDEO) != 0) { std::fprintf(stderr, "bench_canvas: SDL: %s\n", SDL_GetError()); return 1; }
  SDL_Window* window = SDL_CreateWindow("bench", 0, 0, width, height, 0);
  SDL_Renderer* renderer = window ? SDL_CreateRenderer(window, -1, SDL_RENDERER_SOFTWARE) : nullptr;
  SDL_Texture* texture = renderer ? SDL_CreateTexture(renderer, SDL_PIXELFORMAT_ARGB8888, SDL_TEXTUREACCESS_STREAMING, width, height) : nullptr;
  if (!texture) { std::fprintf(stderr, "bench_canvas: SDL: %s\n", SDL_GetError()); return 1; }

  std::vector<double> sample_us, dirty_us, full_us, present_us;
  uint64_t dirty_bytes = 0, full_bytes = 0, frames = 0;
  for (int r = 0; r < repeat; ++r) {
    Canvas canvas(*field, camera);
    render_background(canvas);
    canvas.dirty().clear();
    gesture::StrokeSegmenter segmenter(rec.info, mapping);
    PenStyle style;
    for (const hal::PenSample& s : rec.samples) {
      const auto t0 = Clock::now();
      segmenter.feed(s, [&](const gesture::StrokeEvent& ev) {
        if (ev.type == gesture::StrokeEventType::begin) canvas.stroke_begin(style);
        if (ev.type != gesture::StrokeEventType::end) canvas.stroke_to(ev.x, ev.y, ev.pressure);
        else canvas.stroke_end();
      });
      const double took = us_since(t0);
      if (s.tip_down) sample_us.push_back(took);
      if (canvas.dirty().size() == 0) continue;
      // The same frame presented both ways, one after the other.
      const auto t1 = Clock::now();
      for (const Rect& d : canvas.dirty()) {
        const SDL_Rect sr{d.x0, d.y0, d.x1 - d.x0, d.y1 - d.y0};
        SDL_UpdateTexture(texture, &sr, canvas.framebuffer() + size_t(d.y0) * width + d.x0, width * 4);
        dirty_bytes += uint64_t(sr.w) * sr.h * 4;
      }
      dirty_us.push_back(us_since(t1));
      const auto t2 = Clock::now();
      SDL_UpdateTexture(texture, nullptr, canvas.framebuffer(), width * 4);
      full_bytes += uint64_t(width) * height * 4;
      full_us.push_back(us_since(t2));
      // Copy and present cost the same either way; measured once every 64 frames.
      if (frames % 64 == 0) {
        const auto t3 = Clock::now();
        SDL_RenderCopy(renderer, texture, nullptr, nullptr);
        SDL_RenderPresent(renderer);
        present_us.push_back(us_since(t3));
      }
      ++frames;
      canvas.dirty().clear();
    }
  }
  std::printf("model %s, %dx%d, %zu pen-down samples over %d runs\n", model.c_str(), width, height, sample_us.size(), repeat);
  std::printf("per sample (map + raster + composite): median %.1f us, p99 %.1f us, max %.1f us\n",
              percentile(sample_us, 0.5), percentile(sample_us, 0.99), percentile(sample_us, 1.0));
  const double md = percentile(dirty_us, 0.5), mf = percentile(full_us, 0.5);
  std::printf("texture upload, %llu frames: dirty rects median %.2f us (%.1f KiB/frame), full frame median %.1f us (%.1f KiB/frame), full/dirty %.1fx time, %.1fx bytes\n",
              (unsigned long long)frames, md, dirty_bytes / 1024.0 / double(frames ? frames : 1), mf,
              full_bytes / 1024.0 / double(frames ? frames : 1), mf / (md > 0 ? md : 1),
              double(full_bytes) / double(dirty_bytes ? dirty_bytes : 1));
  std::printf("copy + present of the whole texture (SDL software renderer, same for both): median %.1f us\n",
              percentile(present_us, 0.5));
  SDL_DestroyTexture(texture);
  SDL_DestroyRenderer(renderer);
  SDL_DestroyWindow(window);
  SDL_Quit();
  return 0;
}
