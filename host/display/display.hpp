// The SDL2 display: one window (full screen on a kiosk), one streaming texture the size of the
// canvas, and uploads limited to the rectangles the canvas marks dirty.
//
// The video driver is chosen the SDL way (SDL_VIDEODRIVER). With no DISPLAY or WAYLAND_DISPLAY
// and no SDL_VIDEODRIVER, the offscreen driver is chosen. On the offscreen and dummy drivers the
// display is headless: nothing is shown, but uploads still go through the texture so the same
// code path (and its counters) runs in tests and on build machines.
//
// Presenting: the frame is presented when something changed (an upload, the pen cursor, or the
// window system asking for a repaint), at most once per refresh: present_due() says when, and
// the caller waits for it (in wait(), on the pen's descriptor) rather than the present call
// sleeping, so samples that come meanwhile are in the frame. With vsync the present call itself
// waits for the vertical blank. An idle kiosk presents nothing and sleeps in wait().
//
// Two ways to the screen, chosen when the display opens by what the renderer is: a renderer
// that draws with a GPU gets the streaming texture (dirty rectangles uploaded, the texture drawn
// scaled to the window each present); a software renderer (SDL's own, or OpenGL on a software
// rasteriser such as llvmpipe) would copy and scale the whole frame every present, so instead
// the dirty rectangles are copied into the window's surface and only they are sent to the
// window system (SDL_UpdateWindowSurfaceRects). The frame is then shown unscaled, centred.
//
// The pen cursor is an overlay: drawn over the frame on the way to the screen, never into the
// frame (the canvas's pixels and their hash do not know it), and on the surface path repaired
// from the frame where it was, through rectangles. The tool strip is an overlay too, opaque:
// laid again wherever the frame is copied under it.
//
// Losing the screen (the pen display's video unplugged, a GPU reset): SDL_RENDER_DEVICE_RESET
// makes the renderer, its textures (or the window's surface) again; SDL_RENDER_TARGETS_RESET
// and a new window size keep them; either way take_reset() then asks for the whole frame. A
// display removed under the window makes the display headless (nothing uploaded or presented,
// the loop goes on drawing) until a display is connected again: then it is made again as after
// a device reset.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "device/fixed/fixed.hpp"
#include "device/ink/ink.hpp"

struct SDL_Window;
struct SDL_Renderer;
struct SDL_Texture;

namespace furrow::host {

enum class PresentPath : uint8_t {
  automatic,  // by what the renderer is (above)
  texture,    // a streaming texture drawn by the renderer
  surface,    // dirty rectangles straight into the window's surface
};

struct DisplayOptions {
  bool fullscreen = true;            // SDL_WINDOW_FULLSCREEN_DESKTOP
  int window_width = 1280, window_height = 800;  // when not full screen
  std::string title = "Furrow";
  bool full_frame_upload = false;    // upload the whole frame whenever anything changed
  PresentPath present = PresentPath::automatic;
  // The headless drivers present too (a benchmark of the whole way to the screen); otherwise
  // nothing is presented there, since nothing is looked at.
  bool present_headless = false;
};

// Where the pen hovers, in frame pixels: a ring (a wider one for the eraser end).
struct PenCursor {
  bool visible = false;
  fx x, y;
  bool eraser = false;
  friend bool operator==(const PenCursor&, const PenCursor&) = default;
};

// Counters for comparing dirty-rectangle uploads with full-frame uploads.
struct DisplayStats {
  uint64_t frames_presented = 0;
  uint64_t frames_with_upload = 0;    // upload batches that sent at least one rectangle
  uint64_t rects_uploaded = 0;
  uint64_t bytes_uploaded = 0;
  uint64_t full_frame_bytes = 0;      // what uploading the whole frame each time would have sent
  uint64_t max_bytes_in_frame = 0;
  uint64_t upload_us = 0;             // time spent uploading (texture, or copying into the window surface)
  uint64_t present_us = 0;            // time spent presenting (drawing the texture or sending the rectangles)
  uint64_t pixels_sent = 0;           // pixels presents sent to the window system (the texture path: whole windows)
  uint64_t rebuilds = 0;              // renderer and textures (or the window's surface) made again
  uint64_t screen_losses = 0;         // displays removed under the window
};

// The images laid over the frame, bottom first.
enum class OverlayLayer : uint8_t { tools, hint };
inline constexpr int overlay_layers = 2;

enum class DisplayEvent : uint8_t {
  none,
  quit,       // the user may quit (windowed: Esc or the window's close button)
};

class Display {
 public:
  // Initialises SDL video and opens the window and renderer. On failure returns nullptr and
  // sets `error` to one line.
  static std::unique_ptr<Display> open(const DisplayOptions& options, std::string& error);
  ~Display();
  Display(const Display&) = delete;
  Display& operator=(const Display&) = delete;

  bool headless() const { return headless_; }
  // Frames reach a screen (or, headless with present_headless, the driver's framebuffer).
  bool presenting() const { return !screen_lost_ && (!headless_ || present_headless_); }
  // The window's display was removed and none has come back yet.
  bool screen_lost() const { return screen_lost_; }
  PresentPath path() const { return path_; }
  const std::string& driver() const { return driver_; }
  const std::string& renderer_name() const { return renderer_name_; }
  // Drawable size in pixels (full screen: the screen's).
  int output_width() const;
  int output_height() const;
  int refresh_hz() const { return refresh_hz_; }

  // The streaming texture for a frame of this size, shown scaled to fit with its aspect kept.
  bool create_frame(int width, int height, std::string& error);
  int frame_width() const { return frame_w_; }
  int frame_height() const { return frame_h_; }

  // Uploads the pixels of every rectangle in `dirty` (rows of frame_width() pixels) to the
  // texture, then clears `dirty`.
  void upload(const uint32_t* frame, DirtyRects& dirty);
  // Uploads whole rows (a background in progress).
  void upload_rows(const uint32_t* frame, int row_begin, int row_end);
  // Uploads the whole frame (after a device reset, when textures are lost).
  void upload_all(const uint32_t* frame);
  // Rows [begin, end) of a picture shown in the frame's place but not kept (the coarse view
  // while the object turns, a band at a time: `rows` is row begin's first pixel, read during the
  // call only). Nothing is repaired from it: the pen cursor is to be hidden meanwhile.
  void upload_shown_only(const uint32_t* rows, int begin, int end);

  // The pen cursor drawn over the frame from the next present on.
  void set_cursor(const PenCursor& cursor);
  // An opaque image (`where`'s width x height, 0xAARRGGBB) laid over the frame at `where` from
  // the next present on, like the cursor never part of the frame (the tool strip, the idle
  // kiosk's hint); called again when it changes. An empty `where` removes it. Each layer holds
  // one image; a later layer lies over an earlier one.
  void set_overlay(const uint32_t* pixels, const Rect& where, OverlayLayer layer = OverlayLayer::tools);
  // The screen's density in dots per inch (SDL_GetDisplayDPI), or `fallback` where unknown.
  double dpi(double fallback) const;
  // True when something changed: an upload, the cursor, or the window needs a repaint.
  bool needs_present() const { return needs_present_; }
  // Microseconds until the next present may go (0: now); presents keep to the refresh rate.
  int64_t until_present_us(int64_t now_us) const;
  bool present_due(int64_t now_us) const { return needs_present_ && until_present_us(now_us) == 0; }
  // When the next present is allowed: the start of its refresh slot.
  int64_t slot_us() const { return last_present_us_ + (vsync_ ? period_us_ - 2000 : period_us_); }
  // Shows the frame and the cursor; with vsync the call waits for the vertical blank.
  void present();

  // Handles pending window-system events. `user_may_quit`: Esc and the close button quit
  // (windowed); on a full-screen kiosk they are ignored so a visitor cannot quit.
  DisplayEvent poll_events(bool user_may_quit);
  // Sleeps until an event arrives or timeout_ms passes (or `fd` is readable, if >= 0).
  void wait(int timeout_ms, int fd = -1);
  // True after the renderer lost its textures, or the surface or screen changed; the caller
  // must upload_all() again.
  bool take_reset() {
    const bool r = reset_;
    reset_ = false;
    return r;
  }

  // Reads the presented picture back (0xAARRGGBB, frame_width x frame_height); draws the
  // texture first. For tests and for checking the upload path headless.
  bool read_back(std::vector<uint32_t>& out, std::string& error);
  // Where the overlays and the pen cursor lie over the frame now (read_back on the surface path
  // shows them there, the canvas never does).
  std::vector<Rect> overlay_rects() const;

  const DisplayStats& stats() const { return stats_; }

 private:
  Display() = default;
  bool create_renderer(std::string& error);
  bool choose_path(PresentPath asked, std::string& error);
  // The renderer and its textures (or the window's surface) made again, the frame to follow.
  void rebuild();
  void on_display_event(int display, int event);
  bool has_frame() const { return frame_w_ > 0 && (path_ == PresentPath::surface || texture_ != nullptr); }
  void upload_rect(const uint32_t* frame, const Rect& r);
  void finish_batch(uint64_t bytes);
  void draw();
  Rect cursor_rect(const PenCursor& c) const;
  void copy_to_surface(const uint32_t* first, int pitch, const Rect& r);
  void blit_to_surface(const Rect& r);
  void draw_cursor_on_surface();
  void overlay_on_surface(const Rect& r);
  void set_overlay_texture(int layer, const uint32_t* pixels, bool moved);
  uint32_t under_cursor(int x, int y) const;
  bool surface_ready();

  SDL_Window* window_ = nullptr;
  SDL_Renderer* renderer_ = nullptr;
  SDL_Texture* texture_ = nullptr;
  SDL_Texture* cursor_texture_[2] = {nullptr, nullptr};  // pen, eraser
  struct Overlay {
    Rect rect{};
    std::vector<uint32_t> pixels;     // what lies over the frame at rect (a reset makes the texture again)
    SDL_Texture* texture = nullptr;   // texture path
  };
  Overlay overlays_[overlay_layers];
  PresentPath path_ = PresentPath::texture;
  const uint32_t* frame_ = nullptr;  // the last frame uploaded (the surface path repairs from it)
  std::vector<Rect> pending_;        // surface path: rectangles to send at the next present
  PenCursor cursor_{}, shown_cursor_{};
  int offset_x_ = 0, offset_y_ = 0;  // surface path: where the frame sits in the window
  bool present_headless_ = false;
  int64_t period_us_ = 16667;
  bool headless_ = false;
  bool fullscreen_ = false;
  bool full_frame_upload_ = false;
  bool needs_present_ = false;
  bool reset_ = false;
  bool screen_lost_ = false;
  int shown_on_ = 0;  // the display the window is on
  int frame_w_ = 0, frame_h_ = 0;
  int refresh_hz_ = 60;
  bool vsync_ = false;
  int64_t last_present_us_ = 0;
  std::string driver_, renderer_name_;
  DisplayStats stats_;
};

}  // namespace furrow::host
