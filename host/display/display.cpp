#include "host/display/display.hpp"

#include <SDL.h>
#include <poll.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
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

// OpenGL drawn by the CPU (Mesa's llvmpipe and softpipe, the X server's swrast): as slow to
// present a whole frame as SDL's software renderer. The renderer's context is current here.
bool gl_renders_in_software(const std::string& renderer) {
  if (renderer.rfind("opengl", 0) != 0) return false;
  using GetString = const unsigned char* (*)(unsigned);
  const auto get = reinterpret_cast<GetString>(SDL_GL_GetProcAddress("glGetString"));
  const unsigned char* name = get ? get(0x1F01 /* GL_RENDERER */) : nullptr;
  if (!name) return false;
  const std::string n(reinterpret_cast<const char*>(name));
  for (const char* soft : {"llvmpipe", "softpipe", "Software Rasterizer", "swrast"})
    if (n.find(soft) != std::string::npos) return true;
  return false;
}

// The pen cursor: a dark ring in a light halo (visible on the object and on ink), a dot at the
// pen's point; the eraser's ring is wider and has no dot. Straight-alpha 0xAARRGGBB.
constexpr int cursor_side(bool eraser) { return eraser ? 31 : 23; }

std::vector<uint32_t> cursor_sprite(bool eraser) {
  const int side = cursor_side(eraser);
  const double c = side / 2.0, ring = eraser ? 12.5 : 8.5;
  const auto cover = [](double dist, double radius, double width) {
    return std::clamp(width / 2 + 0.5 - std::fabs(dist - radius), 0.0, 1.0);
  };
  std::vector<uint32_t> px(size_t(side) * side);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const double d = std::hypot(x + 0.5 - c, y + 0.5 - c);
      double dark = cover(d, ring, 1.6);
      if (!eraser) dark = std::max(dark, std::clamp(1.7 - d, 0.0, 1.0));
      const double halo = std::max(cover(d, ring, 4.2), eraser ? 0.0 : std::clamp(2.9 - d, 0.0, 1.0)) * 0.85;
      const double a = dark + halo * (1 - dark);
      const double lum = a > 0 ? (0x28 * dark + 0xff * halo * (1 - dark)) / a : 0;
      const uint32_t g = uint32_t(std::lround(lum)), al = uint32_t(std::lround(a * 255));
      px[size_t(y) * side + x] = al << 24 | g << 16 | g << 8 | std::min(255u, g + 8);
    }
  return px;
}

uint32_t blend(uint32_t under, uint32_t over) {
  const uint32_t a = over >> 24;
  const auto ch = [&](int shift) {
    const uint32_t u = (under >> shift) & 0xff, o = (over >> shift) & 0xff;
    return ((o * a + u * (255 - a) + 127) / 255) << shift;
  };
  return 0xff000000u | ch(16) | ch(8) | ch(0);
}

// More than the dirty list, the cursor and the tool strip give a present.
constexpr size_t max_pending_rects = 4 * DirtyRects::capacity;

SDL_Rect sdl_rect(const Rect& r) { return SDL_Rect{r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0}; }

}  // namespace

std::unique_ptr<Display> Display::open(const DisplayOptions& options, std::string& error) {
  choose_default_video_driver();
  // The program handles SIGINT/SIGTERM itself; SDL would turn them into SDL_QUIT, which a
  // full-screen kiosk ignores on purpose.
  SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  SDL_SetHint(SDL_HINT_VIDEO_MINIMIZE_ON_FOCUS_LOSS, "0");
  // A window's surface is the window system's own memory (X11's shared memory, the offscreen
  // driver's buffer), not a GPU texture SDL would stream it through: without a GPU that
  // texture is drawn by a software rasteriser on every present, whole.
  SDL_SetHint(SDL_HINT_FRAMEBUFFER_ACCELERATION, "0");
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
  d->present_headless_ = options.present_headless;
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
  if (!d->create_renderer(error)) return nullptr;
  SDL_DisplayMode mode;
  const int index = SDL_GetWindowDisplayIndex(d->window_);
  d->shown_on_ = index < 0 ? 0 : index;
  if (SDL_GetCurrentDisplayMode(index < 0 ? 0 : index, &mode) == 0 && mode.refresh_rate > 0) {
    d->refresh_hz_ = std::clamp(mode.refresh_rate, 24, 360);
  }
  d->period_us_ = 1000000 / d->refresh_hz_;
  if (d->fullscreen_) SDL_ShowCursor(SDL_DISABLE);
  if (!d->choose_path(options.present, error)) return nullptr;
  d->last_present_us_ = now_us();
  return d;
}

bool Display::create_renderer(std::string& error) {
  renderer_ = SDL_CreateRenderer(window_, -1, headless_ ? 0 : SDL_RENDERER_PRESENTVSYNC);
  if (!renderer_) renderer_ = SDL_CreateRenderer(window_, -1, SDL_RENDERER_SOFTWARE);
  if (!renderer_) {
    error = "cannot create a renderer on video driver '" + driver_ + "': " + SDL_GetError();
    return false;
  }
  SDL_RendererInfo info;
  if (SDL_GetRendererInfo(renderer_, &info) == 0) {
    renderer_name_ = info.name ? info.name : "";
    vsync_ = (info.flags & SDL_RENDERER_PRESENTVSYNC) != 0;
  }
  return true;
}

void Display::rebuild() {
  ++stats_.rebuilds;
  reset_ = true;
  needs_present_ = true;
  for (SDL_Texture*& t : cursor_texture_) {
    if (t) SDL_DestroyTexture(t);
    t = nullptr;
  }
  for (Overlay& o : overlays_) {
    if (o.texture) SDL_DestroyTexture(o.texture);
    o.texture = nullptr;
  }
  if (texture_) SDL_DestroyTexture(texture_);
  texture_ = nullptr;
  if (renderer_) SDL_DestroyRenderer(renderer_);
  renderer_ = nullptr;
  pending_.clear();
  // The path stays the one chosen at open; a failure leaves the display without a frame (uploads
  // and presents do nothing) and logs once, and the next reset or reconnection tries again.
  std::string error;
  const bool ok = (path_ == PresentPath::surface || create_renderer(error)) && choose_path(path_, error) &&
                  create_frame(frame_w_, frame_h_, error);
  if (!ok) std::fprintf(stderr, "furrow: display: %s\n", error.c_str());
  // The overlays keep their pixels: their textures are made again from them.
  for (int i = 0; ok && i < overlay_layers; ++i)
    if (!overlays_[i].rect.empty()) set_overlay_texture(i, overlays_[i].pixels.data(), true);
  const int index = SDL_GetWindowDisplayIndex(window_);
  shown_on_ = index < 0 ? 0 : index;
}

// A display removed under the window leaves it nowhere to show; a display connected while it is
// so brings it back (SDL moves the window there).
void Display::on_display_event(int display, int event) {
  if (event == SDL_DISPLAYEVENT_DISCONNECTED && !screen_lost_ &&
      (display == shown_on_ || SDL_GetNumVideoDisplays() <= 0)) {
    screen_lost_ = true;
    ++stats_.screen_losses;
  } else if (event == SDL_DISPLAYEVENT_CONNECTED && screen_lost_) {
    screen_lost_ = false;
    rebuild();
  }
}

bool Display::choose_path(PresentPath asked, std::string& error) {
  const bool software = renderer_name_ == "software" || gl_renders_in_software(renderer_name_);
  path_ = asked != PresentPath::automatic ? asked : software ? PresentPath::surface : PresentPath::texture;
  if (path_ == PresentPath::texture) {
    // Black until the first frame arrives, rather than whatever the screen held.
    SDL_SetRenderDrawColor(renderer_, 0, 0, 0, 255);
    SDL_RenderClear(renderer_);
    SDL_RenderPresent(renderer_);
    for (bool eraser : {false, true}) {
      const int side = cursor_side(eraser);
      const std::vector<uint32_t> sprite = cursor_sprite(eraser);
      SDL_Texture*& t = cursor_texture_[eraser];
      t = SDL_CreateTexture(renderer_, SDL_PIXELFORMAT_ARGB8888, SDL_TEXTUREACCESS_STATIC, side, side);
      if (t) SDL_UpdateTexture(t, nullptr, sprite.data(), side * int(sizeof(uint32_t)));
      if (t) SDL_SetTextureBlendMode(t, SDL_BLENDMODE_BLEND);
    }
    return true;
  }
  // A window's surface and a renderer cannot share the window.
  SDL_DestroyRenderer(renderer_);
  renderer_ = nullptr;
  vsync_ = false;
  if (!surface_ready()) {
    error = "cannot get the window's surface on video driver '" + driver_ + "': " + SDL_GetError();
    return false;
  }
  SDL_Surface* surface = SDL_GetWindowSurface(window_);
  SDL_FillRect(surface, nullptr, SDL_MapRGB(surface->format, 0, 0, 0));
  SDL_UpdateWindowSurface(window_);
  return true;
}

// The window's surface, got again after a resize; the frame is centred on it.
bool Display::surface_ready() {
  SDL_Surface* surface = SDL_GetWindowSurface(window_);
  if (!surface) return false;
  offset_x_ = (surface->w - frame_w_) / 2;
  offset_y_ = (surface->h - frame_h_) / 2;
  return true;
}

Display::~Display() {
  for (Overlay& o : overlays_)
    if (o.texture) SDL_DestroyTexture(o.texture);
  for (SDL_Texture* t : cursor_texture_)
    if (t) SDL_DestroyTexture(t);
  if (texture_) SDL_DestroyTexture(texture_);
  if (renderer_) SDL_DestroyRenderer(renderer_);
  if (window_) SDL_DestroyWindow(window_);
  SDL_QuitSubSystem(SDL_INIT_VIDEO);
  SDL_Quit();
}

int Display::output_width() const {
  int w = 0, h = 0;
  if (!renderer_ || SDL_GetRendererOutputSize(renderer_, &w, &h) != 0) SDL_GetWindowSize(window_, &w, &h);
  return w;
}

int Display::output_height() const {
  int w = 0, h = 0;
  if (!renderer_ || SDL_GetRendererOutputSize(renderer_, &w, &h) != 0) SDL_GetWindowSize(window_, &w, &h);
  return h;
}

bool Display::create_frame(int width, int height, std::string& error) {
  if (path_ == PresentPath::surface) {
    frame_w_ = width;
    frame_h_ = height;
    if (!surface_ready()) {
      error = std::string("cannot get the window's surface: ") + SDL_GetError();
      return false;
    }
    return true;
  }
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
  frame_ = frame;
  ++stats_.rects_uploaded;
  if (path_ == PresentPath::surface) {
    blit_to_surface(c);
    return;
  }
  const SDL_Rect area = sdl_rect(c);
  const uint32_t* first = frame + size_t(c.y0) * size_t(frame_w_) + size_t(c.x0);
  SDL_UpdateTexture(texture_, &area, first, frame_w_ * int(sizeof(uint32_t)));
}

// Pixels of the frame rectangle `r` into the window's surface (the window system's format) and
// the rectangle onto the list the next present sends. `first` is the pixel at r's corner, rows
// `pitch` pixels apart.
void Display::copy_to_surface(const uint32_t* first, int pitch, const Rect& r) {
  SDL_Surface* surface = SDL_GetWindowSurface(window_);
  if (!surface || !first) return;
  const Rect in_window = rect_intersection(Rect{r.x0 + offset_x_, r.y0 + offset_y_, r.x1 + offset_x_, r.y1 + offset_y_},
                                           Rect{0, 0, surface->w, surface->h});
  if (in_window.empty()) return;
  const int w = in_window.x1 - in_window.x0, h = in_window.y1 - in_window.y0;
  const uint32_t* src = first + size_t(in_window.y0 - offset_y_ - r.y0) * size_t(pitch) + size_t(in_window.x0 - offset_x_ - r.x0);
  if (SDL_MUSTLOCK(surface)) SDL_LockSurface(surface);
  uint8_t* dst = static_cast<uint8_t*>(surface->pixels) + size_t(in_window.y0) * size_t(surface->pitch) +
                 size_t(in_window.x0) * surface->format->BytesPerPixel;
  const uint32_t f = surface->format->format;
  if (f == SDL_PIXELFORMAT_RGB888 || f == SDL_PIXELFORMAT_ARGB8888) {
    for (int y = 0; y < h; ++y) std::memcpy(dst + size_t(y) * size_t(surface->pitch), src + size_t(y) * size_t(pitch), size_t(w) * 4);
  } else {
    SDL_ConvertPixels(w, h, SDL_PIXELFORMAT_ARGB8888, src, pitch * int(sizeof(uint32_t)), f, dst, surface->pitch);
  }
  if (SDL_MUSTLOCK(surface)) SDL_UnlockSurface(surface);
  // Only a present drains the list, and a headless display may never present: past a frame's
  // worth of rectangles they become their union, so the list stays bounded.
  if (pending_.size() >= max_pending_rects) {
    Rect all = in_window;
    for (const Rect& p : pending_) all = rect_union(all, p);
    pending_.assign(1, all);
    return;
  }
  pending_.push_back(in_window);
}

void Display::blit_to_surface(const Rect& r) {
  if (!frame_ || r.empty()) return;
  copy_to_surface(frame_ + size_t(r.y0) * size_t(frame_w_) + size_t(r.x0), frame_w_, r);
  overlay_on_surface(r);
}

void Display::overlay_on_surface(const Rect& r) {
  for (const Overlay& layer : overlays_) {
    const Rect o = rect_intersection(r, layer.rect);
    if (o.empty() || layer.pixels.empty()) continue;
    const int w = layer.rect.x1 - layer.rect.x0;
    copy_to_surface(layer.pixels.data() + size_t(o.y0 - layer.rect.y0) * size_t(w) + size_t(o.x0 - layer.rect.x0), w, o);
  }
}

void Display::set_overlay(const uint32_t* pixels, const Rect& where, OverlayLayer which) {
  Overlay& layer = overlays_[int(which)];
  const Rect r = rect_intersection(where, Rect{0, 0, frame_w_, frame_h_});
  const Rect before = layer.rect;
  layer.rect = r.empty() || !pixels ? Rect{} : where;
  needs_present_ = true;
  const bool moved = !(before == layer.rect);
  if (layer.rect.empty()) {
    layer.pixels.clear();
    set_overlay_texture(int(which), nullptr, moved);
    if (path_ == PresentPath::surface) blit_to_surface(before);
    return;
  }
  const int w = where.x1 - where.x0, h = where.y1 - where.y0;
  layer.pixels.assign(pixels, pixels + size_t(w) * size_t(h));  // kept on both paths: a reset makes textures again
  if (path_ == PresentPath::surface) {
    if (moved) blit_to_surface(before);
    overlay_on_surface(r);
    return;
  }
  set_overlay_texture(int(which), pixels, moved);
}

// The texture path's copy of a layer, made again when its place changed; none without pixels.
void Display::set_overlay_texture(int which, const uint32_t* pixels, bool moved) {
  Overlay& layer = overlays_[which];
  if ((moved || !pixels) && layer.texture) {
    SDL_DestroyTexture(layer.texture);
    layer.texture = nullptr;
  }
  if (!pixels || !renderer_ || path_ != PresentPath::texture) return;
  const int w = layer.rect.x1 - layer.rect.x0, h = layer.rect.y1 - layer.rect.y0;
  if (!layer.texture) layer.texture = SDL_CreateTexture(renderer_, SDL_PIXELFORMAT_ARGB8888, SDL_TEXTUREACCESS_STATIC, w, h);
  if (layer.texture) SDL_UpdateTexture(layer.texture, nullptr, pixels, w * int(sizeof(uint32_t)));
}

double Display::dpi(double fallback) const {
  float ddpi = 0, hdpi = 0, vdpi = 0;
  const int index = window_ ? SDL_GetWindowDisplayIndex(window_) : -1;
  if (headless_ || index < 0 || SDL_GetDisplayDPI(index, &ddpi, &hdpi, &vdpi) != 0) return fallback;
  // Some drivers report nonsense (0, or 96 from a default): keep to what screens are.
  return hdpi >= 50 && hdpi <= 600 ? double(hdpi) : fallback;
}

// What the cursor is blended over: the overlay where it lies, else the frame.
uint32_t Display::under_cursor(int x, int y) const {
  for (int i = overlay_layers - 1; i >= 0; --i) {
    const Overlay& o = overlays_[i];
    if (!o.pixels.empty() && x >= o.rect.x0 && x < o.rect.x1 && y >= o.rect.y0 && y < o.rect.y1)
      return o.pixels[size_t(y - o.rect.y0) * size_t(o.rect.x1 - o.rect.x0) + size_t(x - o.rect.x0)];
  }
  return frame_[size_t(y) * size_t(frame_w_) + size_t(x)];
}

Rect Display::cursor_rect(const PenCursor& c) const {
  const int side = cursor_side(c.eraser);
  const int x0 = c.x.to_int_floor() - side / 2, y0 = c.y.to_int_floor() - side / 2;
  return Rect{x0, y0, x0 + side, y0 + side};
}

void Display::set_cursor(const PenCursor& cursor) {
  if (cursor == cursor_ || (!cursor.visible && !cursor_.visible)) return;
  cursor_ = cursor;
  needs_present_ = true;
}

// The cursor blended over the frame's pixels (not the surface's, so it never builds up) into
// the window's surface.
void Display::draw_cursor_on_surface() {
  const Rect full = cursor_rect(cursor_);
  const Rect r = rect_intersection(full, Rect{0, 0, frame_w_, frame_h_});
  if (!frame_ || r.empty()) return;
  const int side = cursor_side(cursor_.eraser);
  static const std::vector<uint32_t> sprites[2] = {cursor_sprite(false), cursor_sprite(true)};
  const std::vector<uint32_t>& sprite = sprites[cursor_.eraser];
  const int w = r.x1 - r.x0;
  std::vector<uint32_t> mixed(size_t(w) * size_t(r.y1 - r.y0));
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x)
      mixed[size_t(y - r.y0) * size_t(w) + size_t(x - r.x0)] =
          blend(under_cursor(x, y), sprite[size_t(y - full.y0) * side + size_t(x - full.x0)]);
  copy_to_surface(mixed.data(), w, r);
}

void Display::finish_batch(uint64_t bytes) {
  ++stats_.frames_with_upload;
  stats_.bytes_uploaded += bytes;
  stats_.full_frame_bytes += uint64_t(frame_w_) * uint64_t(frame_h_) * sizeof(uint32_t);
  stats_.max_bytes_in_frame = std::max(stats_.max_bytes_in_frame, bytes);
  needs_present_ = true;
}

void Display::upload(const uint32_t* frame, DirtyRects& dirty) {
  if (!has_frame() || screen_lost_ || dirty.size() == 0) {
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
  if (!has_frame() || screen_lost_) return;
  const Rect r{0, std::max(0, row_begin), frame_w_, std::min(frame_h_, row_end)};
  if (r.empty()) return;
  const int64_t start = now_us();
  upload_rect(frame, r);
  stats_.upload_us += uint64_t(now_us() - start);
  finish_batch(uint64_t(r.area()) * sizeof(uint32_t));
}

void Display::upload_all(const uint32_t* frame) { upload_rows(frame, 0, frame_h_); }

void Display::upload_shown_only(const uint32_t* rows, int begin, int end) {
  if (!has_frame() || screen_lost_) return;
  const Rect r{0, std::max(0, begin), frame_w_, std::min(frame_h_, end)};
  if (r.empty()) return;
  const int64_t start = now_us();
  const uint32_t* first = rows + size_t(r.y0 - begin) * size_t(frame_w_);
  ++stats_.rects_uploaded;
  if (path_ == PresentPath::surface) {
    copy_to_surface(first, frame_w_, r);
    overlay_on_surface(r);
  } else {
    const SDL_Rect area = sdl_rect(r);
    SDL_UpdateTexture(texture_, &area, first, frame_w_ * int(sizeof(uint32_t)));
  }
  stats_.upload_us += uint64_t(now_us() - start);
  stats_.bytes_uploaded += uint64_t(r.area()) * sizeof(uint32_t);
  // One picture is one batch: counted with its last band.
  if (r.y1 == frame_h_) finish_batch(0);
  needs_present_ = true;
}

void Display::draw() {
  SDL_SetRenderDrawColor(renderer_, 0, 0, 0, 255);
  SDL_RenderClear(renderer_);
  if (texture_) SDL_RenderCopy(renderer_, texture_, nullptr, nullptr);
}

// Where vsync works the present call blocks until the blank (a present may go a little early);
// where it does not (software paths, some virtual displays) presents keep to one per refresh.
int64_t Display::until_present_us(int64_t now_us) const {
  if (!presenting()) return 0;
  return now_us < slot_us() ? slot_us() - now_us : 0;
}

void Display::present() {
  const int64_t start = now_us();
  if (path_ == PresentPath::texture) {
    draw();
    for (const Overlay& layer : overlays_) {
      if (!layer.texture) continue;
      const SDL_Rect o = sdl_rect(layer.rect);
      SDL_RenderCopy(renderer_, layer.texture, nullptr, &o);
    }
    if (cursor_.visible && cursor_texture_[cursor_.eraser]) {
      const SDL_Rect r = sdl_rect(cursor_rect(cursor_));
      SDL_RenderCopy(renderer_, cursor_texture_[cursor_.eraser], nullptr, &r);
    }
    SDL_RenderPresent(renderer_);
    stats_.pixels_sent += uint64_t(output_width()) * uint64_t(output_height());
  } else {
    if (shown_cursor_.visible && !(shown_cursor_ == cursor_)) blit_to_surface(rect_intersection(cursor_rect(shown_cursor_), Rect{0, 0, frame_w_, frame_h_}));
    if (cursor_.visible) draw_cursor_on_surface();
    shown_cursor_ = cursor_;
    std::vector<SDL_Rect> rects;
    rects.reserve(pending_.size());
    for (const Rect& r : pending_) {
      rects.push_back(sdl_rect(r));
      stats_.pixels_sent += uint64_t(r.area());
    }
    if (!rects.empty()) SDL_UpdateWindowSurfaceRects(window_, rects.data(), int(rects.size()));
    pending_.clear();
  }
  last_present_us_ = now_us();
  stats_.present_us += uint64_t(last_present_us_ - start);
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
            // A new size is a new surface: the frame goes onto it again, centred.
            if (path_ == PresentPath::surface) reset_ = surface_ready();
            break;
          default:
            break;
        }
        break;
      case SDL_RENDER_TARGETS_RESET:
        // Render targets lost their contents; the frame goes up again whole all the same.
        reset_ = true;
        needs_present_ = true;
        break;
      case SDL_RENDER_DEVICE_RESET:
        // Every texture is gone, and the renderer may be unusable: all of it is made again.
        rebuild();
        break;
      case SDL_DISPLAYEVENT:
        on_display_event(int(ev.display.display), ev.display.event);
        break;
      default:
        break;
    }
  }
  return result;
}

void Display::wait(int timeout_ms, int fd) {
  if (!presenting() || timeout_ms <= 0) return;
  if (fd >= 0) {
    pollfd p{fd, POLLIN, 0};
    ::poll(&p, 1, timeout_ms);
    return;
  }
  SDL_WaitEventTimeout(nullptr, timeout_ms);
}

std::vector<Rect> Display::overlay_rects() const {
  std::vector<Rect> out;
  for (const Overlay& o : overlays_)
    if (!o.rect.empty()) out.push_back(o.rect);
  if (shown_cursor_.visible) out.push_back(cursor_rect(shown_cursor_));
  return out;
}

bool Display::read_back(std::vector<uint32_t>& out, std::string& error) {
  if (path_ == PresentPath::surface) {
    SDL_Surface* surface = SDL_GetWindowSurface(window_);
    if (!surface || offset_x_ != 0 || offset_y_ != 0 || surface->w != frame_w_ || surface->h != frame_h_) {
      error = "the window is not the frame's size";
      return false;
    }
    out.assign(size_t(frame_w_) * size_t(frame_h_), 0);
    if (SDL_MUSTLOCK(surface)) SDL_LockSurface(surface);
    const int failed = SDL_ConvertPixels(frame_w_, frame_h_, surface->format->format, surface->pixels, surface->pitch,
                                         SDL_PIXELFORMAT_ARGB8888, out.data(), frame_w_ * int(sizeof(uint32_t)));
    if (SDL_MUSTLOCK(surface)) SDL_UnlockSurface(surface);
    if (failed) {
      error = std::string("cannot read the window's surface: ") + SDL_GetError();
      return false;
    }
    // The window system keeps no alpha: the frame is opaque.
    for (uint32_t& p : out) p |= 0xff000000u;
    return true;
  }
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
