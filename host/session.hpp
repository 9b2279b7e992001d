// Session glue shared by the subcommands: what a model spec names, the view, the canvas, the
// background rendered over all cores, and pen samples turned into strokes on the canvas.
//
// Everything that decides pixels goes through the fixed-point core, so a session given the same
// model, size, view and recording produces the same framebuffer on every machine and however
// many threads render it. Host-side parsing never uses floating point for values that reach the
// core: decimals on the command line are converted to fx exactly (round to nearest).
//
// Errors are thrown as CommandError with one line naming the input and the problem.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "device/canvas/canvas.hpp"
#include "device/fixed/fixed.hpp"
#include "device/render/render.hpp"
#include "device/volume/volume.hpp"
#include "gesture/gesture.hpp"
#include "hal/hal.hpp"
#include "hal/replay/replay.hpp"
#include "host/commands.hpp"

namespace furrow::host {

struct Size {
  int width = 0, height = 0;
  friend bool operator==(const Size&, const Size&) = default;
};

struct ViewAngles {
  fx yaw, pitch;  // degrees
  friend bool operator==(const ViewAngles&, const ViewAngles&) = default;
};

// The paper's head: the kiosk's default object.
inline constexpr const char* default_model_spec = "builtin:head";
inline constexpr Size default_size{1280, 800};
inline constexpr ViewAngles default_view{fx::from_int(30), fx::from_int(20)};
// The head faces a visitor from here (its scan looks along -x).
inline constexpr ViewAngles head_view{fx::from_int(-60), fx::from_int(10)};

inline constexpr int min_side = 16;
inline constexpr int max_side = 8192;
inline constexpr int64_t max_pixels = int64_t(7680) * 4320;
inline constexpr int max_abs_pitch = 89;  // at +-90 the orbit camera has no up direction
inline constexpr int max_abs_yaw = 360;

// "WxH", both sides in [min_side, max_side], at most max_pixels. `what` names the option in
// errors ("--size").
Size parse_size(std::string_view text, std::string_view what = "--size");
// "YAW,PITCH" in degrees, decimals allowed ("-12.5,30").
ViewAngles parse_view(std::string_view text, std::string_view what = "--view");
std::string format_size(Size size);       // "1280x800"
std::string format_view(ViewAngles view);  // "30,20"
// A decimal number ("-12.25", "+3", "7.") to the nearest fx, at most 4 integer digits and 6
// decimals. Returns false on anything else.
bool parse_decimal(std::string_view text, fx& out);

// What a model spec names: "builtin:NAME" (the analytic objects of device/volume, and
// builtin:head, the paper's scanned head compiled into the program), a .fvol file, or a point
// file (.off .obj .xyz .pwn .ply), built into a volume once and then taken from the user's cache.
class Model {
 public:
  static Model load(const std::string& spec);
  // Names load() accepts after "builtin:".
  static std::vector<std::string> builtin_names();
  const Field& field() const { return *field_; }
  const std::string& spec() const { return spec_; }
  bool is_builtin() const { return grid_ == nullptr; }
  // The view that shows this object best (a face from the front), used when none is given.
  ViewAngles preferred_view() const { return view_; }

 private:
  std::string spec_;
  ViewAngles view_ = default_view;
  const Field* field_ = nullptr;
  std::unique_ptr<VoxelGrid> grid_;  // on the heap so field_ stays valid when a Model moves
};

// Reads a whole file (at most `max_bytes`); throws "PATH: problem".
std::vector<uint8_t> read_file(const std::string& path, uint64_t max_bytes);

// Renders the background of a canvas over worker threads while the caller keeps control, so a
// display can show finished rows and stay responsive. Rows go out in bands of
// render_band_rows to whichever thread is free; the pixels do not depend on the split.
class BackgroundJob {
 public:
  // threads <= 0: one per core.
  BackgroundJob(Canvas& canvas, int threads);
  ~BackgroundJob();  // cancels and joins
  BackgroundJob(const BackgroundJob&) = delete;
  BackgroundJob& operator=(const BackgroundJob&) = delete;

  // Appends the row ranges [begin, end) finished since the last call. Their rows of
  // canvas.surface().background are complete and will not change again.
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

// One model in one view on one canvas.
class Session {
 public:
  Session(Model model, Size size, ViewAngles view);
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const Model& model() const { return model_; }
  const Camera& camera() const { return canvas_->camera(); }
  Canvas& canvas() { return *canvas_; }
  const Canvas& canvas() const { return *canvas_; }
  Size size() const { return {canvas_->width(), canvas_->height()}; }

  // Renders the whole background and composes the frame; threads <= 0: one per core.
  RenderStats render_background(int threads = 0);

 private:
  Model model_;
  std::unique_ptr<Canvas> canvas_;
};

// Pen input for a canvas: samples are mapped to the screen (calib), segmented into strokes
// (gesture) and drawn (canvas).
class StrokeFeeder {
 public:
  StrokeFeeder(std::unique_ptr<hal::PenSource> source, Size screen, PenStyle style = {});

  // Reads every sample due by now_us and draws what it produces.
  hal::SourceState pump(Canvas& canvas, int64_t now_us);
  // Ends a stroke left open (the recording ended or the pen went away).
  void finish(Canvas& canvas);
  // Pumps until the source has nothing more (for fast replays); throws if the source fails.
  void play_to_end(Canvas& canvas);

  hal::PenSource& source() { return *source_; }
  uint64_t samples_read() const { return samples_; }
  uint64_t strokes() const { return strokes_; }

 private:
  void on_event(Canvas& canvas, const gesture::StrokeEvent& ev);
  std::unique_ptr<hal::PenSource> source_;
  gesture::StrokeSegmenter segmenter_;
  PenStyle style_;
  std::vector<hal::PenSample> buffer_;
  uint64_t samples_ = 0, strokes_ = 0;
};

calib::PenToScreen screen_mapping(const hal::PenDeviceInfo& info, Size screen);

// The recording bundled into the program (data/demo.fpen); empty when the build had none.
std::string_view embedded_demo_text();
hal::Recording embedded_demo();
// A .fpen file; throws "PATH:LINE: problem".
hal::Recording load_recording_file(const std::string& path);
std::unique_ptr<hal::PenSource> open_embedded_demo(hal::ReplayPace pace);
std::unique_ptr<hal::PenSource> open_recording(const std::string& path, hal::ReplayPace pace);

// FNV-1a 64 over the pixels as little-endian 32-bit 0xAARRGGBB values, row-major.
uint64_t frame_hash(const uint32_t* pixels, int width, int height);
std::string hash_hex(uint64_t hash);  // 16 lower-case hex digits

// SIGINT / SIGTERM set a flag instead of killing the process, so loops can stop cleanly.
void install_quit_signal_handlers();
bool quit_requested();

// Microseconds on the monotonic clock.
int64_t monotonic_us();

}  // namespace furrow::host
