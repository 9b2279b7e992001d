#include "host/display/display.hpp"

#include <SDL.h>
#include <poll.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace furrow::host {

namespace {

int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

bool env_set(const char* name) {
  const char* v = std::getenv(name);
  return v && *v;
}

// SDL would try X11 and Wayland and fail; a machine without either is a build machine or a
// kiosk whose display is not up, and headless output is what it can use.
void choose_default_video_driver() {
  if (!env_set("SDL_VIDEODRIVER") && !env_set("DISPLAY") && !env_set("WAYLAND_DISPLAY")) {
    SDL_SetHint(SDL_HINT_VIDEODRIVER, "offscreen");
  }
}

bool is_headless_driver(const std::string& driver) { return driver == "offscreen" || driver == "dummy"; }

}  // namespace

std::unique_ptr<Display> Display::open(const DisplayOptions& options, std::string& error) {
  choose_default_video_driver();
  // The program handles SIGINT/SIGTERM itself; SDL would turn them into SDL_QUIT, which a
  // full-screen kiosk ignores on purpose.
  SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  SDL_SetHint(SDL_HINT_VIDEO_MINIMIZE_ON_FOCUS_LOSS, "0");
  if (SDL_InitSubSystem(SDL_INIT_VIDEO) != 0) {
    const char* want = SDL_GetHint(SDL_HINT_VIDEODRIVER);
    error = std::string("cannot start video") + (want ? std::string(" driver '") + want + "'" : std::string()) +
            ": " + SDL_GetError();
    return nullptr;
  }
  std::unique_ptr<Display> d(new Display());
  const char* driver = SDL_GetCurrentVideoDriver();
  d->driver_ = driver ? driver : "";
  d->headless_ = is_headless_driver(d->driver_);
  d->fullscreen_ = options.fullscreen && !d->headless_;
  d->full_frame_upload_ = options.full_frame_upload;
  // Headless, nothing is looked at: the software renderer needs no GL stack.
  if (d->headless_) SDL_SetHint(SDL_HINT_RENDER_DRIVER, "software");
  SDL_SetHint(SDL_HINT_RENDER_SCALE_QUALITY, "linear");

  Uint32 flags = SDL_WINDOW_ALLOW_HIGHDPI;
  if (d->fullscreen_) flags |= SDL_WINDOW_FULLSCREEN_DESKTOP | SDL_WINDOW_BORDERLESS;
  if (d->headless_) flags |= SDL_WINDOW_HIDDEN;
  d->window_ = SDL_CreateWindow(options.title.c_str(), SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED,
                                options.window_width, options.window_height, flags);
  if (!d->window_) {
    error = "cannot open a window on video driver '" + d->driver_ + "': " + SDL_GetError();
    return nullptr;
  }
  d->renderer_ = SDL_CreateRenderer(d->window_, -1, d->headless_ ? 0 : SDL_RENDERER_PRESENTVSYNC);
  if (!d->renderer_) d->renderer_ = SDL_CreateRenderer(d->window_, -1, SDL_RENDERER_SOFTWARE);
  if (!d->renderer_) {
    error = "cannot create a renderer on video driver '" + d->driver_ + "': " + SDL_GetError();
    return nullptr;
  }
  SDL_RendererInfo info;
  if (SDL_GetRendererInfo(d->renderer_, &info) == 0) {
    d->renderer_name_ = info.name ? info.name : "";
    d->vsync_ = (info.flags & SDL_RENDERER_PRESENTVSYNC) != 0;
  }
  SDL_DisplayMode mode;
  const int index = SDL_GetWindowDisplayIndex(d->window_);
  if (SDL_GetCurrentDisplayMode(index < 0 ? 0 : index, &mode) == 0 && mode.refresh_rate > 0) {
    d->refresh_hz_ = std::clamp(mode.refresh_rate, 24, 360);
  }
  if (d->fullscreen_) SDL_ShowCursor(SDL_DISABLE);
  // Black until the first frame arrives, rather than whatever the screen held.
  SDL_SetRenderDrawColor(d->renderer_, 0, 0, 0, 255);
  SDL_RenderClear(d->renderer_);
  SDL_RenderPresent(d->renderer_);
  d->last_present_us_ = now_us();
  return d;
}

Display::~Display() {
  if (texture_) SDL_DestroyTexture(texture_);
  if (renderer_) SDL_DestroyRenderer(renderer_);
  if (window_) SDL_DestroyWindow(window_);
  SDL_QuitSubSystem(SDL_INIT_VIDEO);
  SDL_Quit();
}

int Display::output_width() const {
  int w = 0, h = 0;
  if (SDL_GetRendererOutputSize(renderer_, &w, &h) != 0) SDL_GetWindowSize(window_, &w, &h);
  return w;
}

int Display::output_height() const {
  int w = 0, h = 0;
  if (SDL_GetRendererOutputSize(renderer_, &w, &h) != 0) SDL_GetWindowSize(window_, &w, &h);
  return h;
}

bool Display::create_frame(int width, int height, std::string& error) {
  if (texture_) SDL_DestroyTexture(texture_);
  // ARGB8888 is a packed 32-bit format, so its memory layout is the canvas's uint32 0xAARRGGBB
  // on any byte order.
  texture_ = SDL_CreateTexture(renderer_, SDL_PIXELFORMAT_ARGB8888, SDL_TEXTUREACCESS_STREAMING, width, height);
  if (!texture_) {
    error = "cannot create a " + std::to_string(width) + "x" + std::to_string(height) + " texture: " + SDL_GetError();
    return false;
  }
  SDL_SetTextureBlendMode(texture_, SDL_BLENDMODE_NONE);
  frame_w_ = width;
  frame_h_ = height;
  // Scales the frame to the output with its aspect kept (letterboxed); follows window resizes.
  SDL_RenderSetLogicalSize(renderer_, width, height);
  return true;
}

void Display::upload_rect(const uint32_t* frame, const Rect& r) {
  const Rect c = rect_intersection(r, Rect{0, 0, frame_w_, frame_h_});
  if (c.empty()) return;
  const SDL_Rect area{c.x0, c.y0, c.x1 - c.x0, c.y1 - c.y0};
  const uint32_t* first = frame + size_t(c.y0) * size_t(frame_w_) + size_t(c.x0);
  SDL_UpdateTexture(texture_, &area, first, frame_w_ * int(sizeof(uint32_t)));
  ++stats_.rects_uploaded;
}

void Display::finish_batch(uint64_t bytes) {
  ++stats_.frames_with_upload;
  stats_.bytes_uploaded += bytes;
  stats_.full_frame_bytes += uint64_t(frame_w_) * uint64_t(frame_h_) * sizeof(uint32_t);
  stats_.max_bytes_in_frame = std::max(stats_.max_bytes_in_frame, bytes);
  needs_present_ = true;
}

void Display::upload(const uint32_t* frame, DirtyRects& dirty) {
  if (!texture_ || dirty.size() == 0) {
    dirty.clear();
    return;
  }
  const int64_t start = now_us();
  uint64_t bytes = 0;
  if (full_frame_upload_) {
    upload_rect(frame, Rect{0, 0, frame_w_, frame_h_});
    bytes = uint64_t(frame_w_) * uint64_t(frame_h_) * sizeof(uint32_t);
  } else {
    for (const Rect& r : dirty) {
      upload_rect(frame, r);
      bytes += uint64_t(rect_intersection(r, Rect{0, 0, frame_w_, frame_h_}).area()) * sizeof(uint32_t);
    }
  }
  dirty.clear();
  stats_.upload_us += uint64_t(now_us() - start);
  finish_batch(bytes);
}

void Display::upload_rows(const uint32_t* frame, int row_begin, int row_end) {
  if (!texture_) return;
  const Rect r{0, std::max(0, row_begin), frame_w_, std::min(frame_h_, row_end)};
  if (r.empty()) return;
  const int64_t start = now_us();
  upload_rect(frame, r);
  stats_.upload_us += uint64_t(now_us() - start);
  finish_batch(uint64_t(r.area()) * sizeof(uint32_t));
}

void Display::upload_all(const uint32_t* frame) { upload_rows(frame, 0, frame_h_); }

void Display::draw() {
  SDL_SetRenderDrawColor(renderer_, 0, 0, 0, 255);
  SDL_RenderClear(renderer_);
  if (texture_) SDL_RenderCopy(renderer_, texture_, nullptr, nullptr);
}

void Display::present() {
  // Where vsync works the present call blocks until the blank; where it does not (software
  // renderers, some virtual displays) this keeps presents to one per refresh anyway.
  const int64_t period = 1000000 / refresh_hz_;
  const int64_t earliest = last_present_us_ + (vsync_ ? period - 2000 : period);
  const int64_t now = now_us();
  if (!headless_ && now < earliest) std::this_thread::sleep_for(std::chrono::microseconds(earliest - now));
  draw();
  SDL_RenderPresent(renderer_);
  last_present_us_ = now_us();
  needs_present_ = false;
  ++stats_.frames_presented;
}

DisplayEvent Display::poll_events(bool user_may_quit) {
  DisplayEvent result = DisplayEvent::none;
  SDL_Event ev;
  while (SDL_PollEvent(&ev)) {
    switch (ev.type) {
      case SDL_QUIT:
        if (user_may_quit) result = DisplayEvent::quit;
        break;
      case SDL_KEYDOWN:
        if (user_may_quit && ev.key.keysym.sym == SDLK_ESCAPE) result = DisplayEvent::quit;
        break;
      case SDL_WINDOWEVENT:
        switch (ev.window.event) {
          case SDL_WINDOWEVENT_EXPOSED:
          case SDL_WINDOWEVENT_SHOWN:
          case SDL_WINDOWEVENT_RESTORED:
          case SDL_WINDOWEVENT_SIZE_CHANGED:
            needs_present_ = true;
            break;
          default:
            break;
        }
        break;
      case SDL_RENDER_TARGETS_RESET:
        needs_present_ = true;
        break;
      case SDL_RENDER_DEVICE_RESET:
        // Every texture is gone: make a new one; the caller uploads the whole frame again.
        if (texture_) {
          std::string ignored;
          create_frame(frame_w_, frame_h_, ignored);
        }
        reset_ = true;
        needs_present_ = true;
        break;
      default:
        break;
    }
  }
  return result;
}

void Display::wait(int timeout_ms, int fd) {
  if (headless_ || timeout_ms <= 0) return;
  if (fd >= 0) {
    pollfd p{fd, POLLIN, 0};
    ::poll(&p, 1, timeout_ms);
    return;
  }
  SDL_WaitEventTimeout(nullptr, timeout_ms);
}

bool Display::read_back(std::vector<uint32_t>& out, std::string& error) {
  if (!texture_) {
    error = "no frame to read back";
    return false;
  }
  if (output_width() != frame_w_ || output_height() != frame_h_) {
    error = "the output is not the frame's size";
    return false;
  }
  out.assign(size_t(frame_w_) * size_t(frame_h_), 0);
  draw();
  if (SDL_RenderReadPixels(renderer_, nullptr, SDL_PIXELFORMAT_ARGB8888, out.data(),
                           frame_w_ * int(sizeof(uint32_t))) != 0) {
    error = std::string("cannot read the frame back: ") + SDL_GetError();
    return false;
  }
  return true;
}

}  // namespace furrow::host
