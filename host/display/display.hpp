// The SDL2 display: one window (full screen on a kiosk), one streaming texture the size of the
// canvas, and uploads limited to the rectangles the canvas marks dirty.
//
// The video driver is chosen the SDL way (SDL_VIDEODRIVER). With no DISPLAY or WAYLAND_DISPLAY
// and no SDL_VIDEODRIVER, the offscreen driver is chosen. On the offscreen and dummy drivers the
// display is headless: nothing is shown, but uploads still go through the texture so the same
// code path (and its counters) runs in tests and on build machines.
//
// Presenting: the frame is presented when something changed (an upload, or the window system
// asking for a repaint), at most once per refresh. With vsync the present call itself waits for
// the vertical blank; where the renderer cannot sync, the display paces presents to the refresh
// rate itself. An idle kiosk therefore presents nothing and sleeps in wait().
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "device/ink/ink.hpp"

struct SDL_Window;
struct SDL_Renderer;
struct SDL_Texture;

namespace furrow::host {

struct DisplayOptions {
  bool fullscreen = true;            // SDL_WINDOW_FULLSCREEN_DESKTOP
  int window_width = 1280, window_height = 800;  // when not full screen
  std::string title = "Furrow";
  bool full_frame_upload = false;    // upload the whole frame whenever anything changed
};

// Counters for comparing dirty-rectangle uploads with full-frame uploads.
struct DisplayStats {
  uint64_t frames_presented = 0;
  uint64_t frames_with_upload = 0;    // upload batches that sent at least one rectangle
  uint64_t rects_uploaded = 0;
  uint64_t bytes_uploaded = 0;
  uint64_t full_frame_bytes = 0;      // what uploading the whole frame each time would have sent
  uint64_t max_bytes_in_frame = 0;
  uint64_t upload_us = 0;             // time spent in SDL_UpdateTexture
};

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

  // True when a present is due: something was uploaded or the window needs a repaint.
  bool needs_present() const { return needs_present_; }
  // Draws the texture and presents; waits for the vertical blank (or paces itself).
  void present();

  // Handles pending window-system events. `user_may_quit`: Esc and the close button quit
  // (windowed); on a full-screen kiosk they are ignored so a visitor cannot quit.
  DisplayEvent poll_events(bool user_may_quit);
  // Sleeps until an event arrives or timeout_ms passes (or `fd` is readable, if >= 0).
  void wait(int timeout_ms, int fd = -1);
  // True after the renderer lost its textures; the caller must upload_all() again.
  bool take_reset() {
    const bool r = reset_;
    reset_ = false;
    return r;
  }

  // Reads the presented picture back (0xAARRGGBB, frame_width x frame_height); draws the
  // texture first. For tests and for checking the upload path headless.
  bool read_back(std::vector<uint32_t>& out, std::string& error);

  const DisplayStats& stats() const { return stats_; }

 private:
  Display() = default;
  void upload_rect(const uint32_t* frame, const Rect& r);
  void finish_batch(uint64_t bytes);
  void draw();

  SDL_Window* window_ = nullptr;
  SDL_Renderer* renderer_ = nullptr;
  SDL_Texture* texture_ = nullptr;
  bool headless_ = false;
  bool fullscreen_ = false;
  bool full_frame_upload_ = false;
  bool needs_present_ = false;
  bool reset_ = false;
  int frame_w_ = 0, frame_h_ = 0;
  int refresh_hz_ = 60;
  bool vsync_ = false;
  int64_t last_present_us_ = 0;
  std::string driver_, renderer_name_;
  DisplayStats stats_;
};

}  // namespace furrow::host
