#include "host/session.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <system_error>

#include "calib/calib.hpp"
#include "scan/scan.hpp"

namespace furrow::host {

// ---------------------------------------------------------------------------------------------
// Parsing

namespace {

bool parse_int(std::string_view text, int& out) {
  if (text.empty() || text.size() > 6) return false;
  int v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  out = v;
  return true;
}

std::string quoted(std::string_view text) {
  std::string q(1, '\'');
  q.append(text);
  q.push_back('\'');
  return q;
}

// A malformed option value is a usage error, like a wrong flag (exit status 2).
[[noreturn]] void usage_error(const std::string& message) { throw CommandError(message, 2); }

}  // namespace

bool parse_decimal(std::string_view text, fx& out) {
  size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) negative = text[i++] == '-';
  int64_t mantissa = 0, scale = 1;
  int int_digits = 0, frac_digits = 0;
  while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
    if (++int_digits > 4) return false;
    mantissa = mantissa * 10 + (text[i++] - '0');
  }
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
      if (++frac_digits > 6) return false;
      mantissa = mantissa * 10 + (text[i++] - '0');
      scale *= 10;
    }
  }
  if (i != text.size() || int_digits + frac_digits == 0) return false;
  out = fx::ratio(negative ? -mantissa : mantissa, scale);
  return true;
}

Size parse_size(std::string_view text, std::string_view what) {
  const size_t x = text.find_first_of("xX");
  Size s;
  if (x == std::string_view::npos || !parse_int(text.substr(0, x), s.width) ||
      !parse_int(text.substr(x + 1), s.height)) {
    usage_error(std::string(what) + " " + quoted(text) + ": expected WIDTHxHEIGHT in pixels, e.g. 1280x800");
  }
  if (s.width < min_side || s.height < min_side || s.width > max_side || s.height > max_side) {
    usage_error(std::string(what) + " " + quoted(text) + ": each side must be " + std::to_string(min_side) +
                       " to " + std::to_string(max_side) + " pixels");
  }
  if (int64_t(s.width) * s.height > max_pixels) {
    usage_error(std::string(what) + " " + quoted(text) + ": more than " + std::to_string(max_pixels) +
                       " pixels");
  }
  return s;
}

ViewAngles parse_view(std::string_view text, std::string_view what) {
  const size_t comma = text.find(',');
  ViewAngles v;
  if (comma == std::string_view::npos || !parse_decimal(text.substr(0, comma), v.yaw) ||
      !parse_decimal(text.substr(comma + 1), v.pitch)) {
    usage_error(std::string(what) + " " + quoted(text) + ": expected YAW,PITCH in degrees, e.g. 30,20");
  }
  if (fabs(v.yaw) > fx::from_int(max_abs_yaw)) {
    usage_error(std::string(what) + " " + quoted(text) + ": yaw must be within +-" +
                       std::to_string(max_abs_yaw) + " degrees");
  }
  if (fabs(v.pitch) > fx::from_int(max_abs_pitch)) {
    usage_error(std::string(what) + " " + quoted(text) + ": pitch must be within +-" +
                       std::to_string(max_abs_pitch) + " degrees");
  }
  return v;
}

std::string format_size(Size size) { return std::to_string(size.width) + "x" + std::to_string(size.height); }

namespace {
std::string format_decimal(fx v) {
  if (v.raw % fx::one_raw == 0) return std::to_string(v.raw / fx::one_raw);
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", double(v.raw) / fx::one_raw);
  std::string s = text;
  while (s.back() == '0') s.pop_back();
  return s;
}
}  // namespace

std::string format_view(ViewAngles view) { return format_decimal(view.yaw) + "," + format_decimal(view.pitch); }

// ---------------------------------------------------------------------------------------------
// Files and models

std::vector<uint8_t> read_file(const std::string& path, uint64_t max_bytes) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw CommandError(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
    std::fclose(f);
    throw CommandError(path + ": not a regular file");
  }
  if (uint64_t(st.st_size) > max_bytes) {
    std::fclose(f);
    throw CommandError(path + ": too large (" + std::to_string(st.st_size) + " bytes, at most " +
                       std::to_string(max_bytes) + ")");
  }
  std::vector<uint8_t> data(size_t(st.st_size));
  const size_t got = data.empty() ? 0 : std::fread(data.data(), 1, data.size(), f);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed || got != data.size()) throw CommandError(path + ": read error");
  return data;
}

// Defined in the generated embedded_head.cpp.
extern const unsigned char embedded_head_bytes[];
extern const size_t embedded_head_size;

namespace {
constexpr std::string_view builtin_prefix = "builtin:";
constexpr std::string_view head_name = "head";

std::unique_ptr<VoxelGrid> build_points(const std::string& name, const std::vector<uint8_t>& bytes,
                                        scan::PointFormat format) {
  auto grid = std::make_unique<VoxelGrid>();
  std::string error;
  if (!scan::load_or_build_cached(name, bytes, format, scan::BuildOptions{}, *grid, error)) throw CommandError(error);
  return grid;
}
}  // namespace

std::vector<std::string> Model::builtin_names() {
  std::vector<std::string> names;
  for (const char* const* n = builtin_model_names(); n && *n; ++n) names.emplace_back(*n);
  if (embedded_head_size > 0) names.emplace_back(head_name);
  return names;
}

Model Model::load(const std::string& spec) {
  Model m;
  m.spec_ = spec;
  if (spec.empty()) throw CommandError("--model: empty model spec");
  if (spec.compare(0, builtin_prefix.size(), builtin_prefix) == 0) {
    const std::string name = spec.substr(builtin_prefix.size());
    if (name == head_name && embedded_head_size > 0) {
      m.grid_ = build_points(spec, std::vector<uint8_t>(embedded_head_bytes, embedded_head_bytes + embedded_head_size),
                             scan::PointFormat::off);
      m.field_ = m.grid_.get();
      m.view_ = head_view;
      return m;
    }
    m.field_ = name.empty() ? nullptr : builtin_model(name.c_str());
    if (!m.field_) {
      std::string known;
      for (const std::string& n : builtin_names()) known += (known.empty() ? "" : ", ") + n;
      throw CommandError(spec + ": unknown builtin model (known: " + known + ")");
    }
    return m;
  }
  const scan::PointFormat points = scan::point_format_of(spec);
  if (points != scan::PointFormat::unknown) {
    std::vector<uint8_t> bytes;
    std::string error;
    if (!scan::read_file(spec, bytes, error)) throw CommandError(error);
    m.grid_ = build_points(spec, bytes, points);
    m.field_ = m.grid_.get();
    return m;
  }
  const std::vector<uint8_t> bytes = read_file(spec, fvol_header_size + fvol_max_samples * sizeof(int32_t));
  auto grid = std::make_unique<VoxelGrid>();
  const FvolError e = VoxelGrid::parse(bytes.data(), bytes.size(), *grid);
  if (e != FvolError::ok) throw CommandError(spec + ": not a usable .fvol volume: " + fvol_error_text(e));
  m.grid_ = std::move(grid);
  m.field_ = m.grid_.get();
  return m;
}

// ---------------------------------------------------------------------------------------------
// Background rendering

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

// ---------------------------------------------------------------------------------------------
// Session

Session::Session(Model model, Size size, ViewAngles view) : model_(std::move(model)) {
  const Camera camera =
      Camera::framing(model_.field(), view.yaw, view.pitch, size.width, size.height, Projection::perspective);
  canvas_ = std::make_unique<Canvas>(model_.field(), camera);
}

RenderStats Session::render_background(int threads) {
  BackgroundJob job(*canvas_, threads);
  job.wait();
  return job.stats();
}

// ---------------------------------------------------------------------------------------------
// Pen input

calib::PenToScreen screen_mapping(const hal::PenDeviceInfo& info, Size screen) {
  return calib::PenToScreen(gesture::full_area(info), screen.width, screen.height);
}

StrokeFeeder::StrokeFeeder(std::unique_ptr<hal::PenSource> source, Size screen, PenStyle style)
    : source_(std::move(source)),
      segmenter_(source_->info(), screen_mapping(source_->info(), screen)),
      style_(style) {
  buffer_.reserve(1024);
}

void StrokeFeeder::on_event(Canvas& canvas, const gesture::StrokeEvent& ev) {
  if (gesture::draw_event(canvas, ev, style_)) ++strokes_;
}

hal::SourceState StrokeFeeder::pump(Canvas& canvas, int64_t now_us) {
  buffer_.clear();
  const hal::SourceState state = source_->read(buffer_, now_us);
  samples_ += buffer_.size();
  for (const hal::PenSample& s : buffer_) segmenter_.feed(s, [&](const gesture::StrokeEvent& ev) { on_event(canvas, ev); });
  return state;
}

void StrokeFeeder::finish(Canvas& canvas) {
  segmenter_.finish([&](const gesture::StrokeEvent& ev) { on_event(canvas, ev); });
  if (canvas.in_stroke()) canvas.stroke_end();
}

void StrokeFeeder::play_to_end(Canvas& canvas) {
  // A replay in fast pace hands everything over at once; a source that stays active yet gives
  // nothing twice in a row has nothing more to give.
  int idle_reads = 0;
  for (;;) {
    const uint64_t before = samples_;
    const hal::SourceState state = pump(canvas, INT64_MAX / 2);
    if (state == hal::SourceState::failed) {
      finish(canvas);
      throw CommandError(source_->error().empty() ? std::string("pen source failed") : source_->error());
    }
    if (state != hal::SourceState::active) break;
    idle_reads = samples_ == before ? idle_reads + 1 : 0;
    if (idle_reads >= 2) break;
  }
  finish(canvas);
}

// Defined in the generated embedded_demo.cpp.
extern const unsigned char embedded_demo_bytes[];
extern const size_t embedded_demo_size;

std::string_view embedded_demo_text() {
  return {reinterpret_cast<const char*>(embedded_demo_bytes), embedded_demo_size};
}

hal::Recording embedded_demo() {
  const std::string_view text = embedded_demo_text();
  if (text.empty()) throw CommandError("this build has no embedded demo recording (data/demo.fpen was missing)");
  hal::Recording rec;
  std::string error;
  if (!hal::parse_recording(text, rec, error)) throw CommandError("embedded demo recording:" + error);
  return rec;
}

hal::Recording load_recording_file(const std::string& path) {
  hal::Recording rec;
  std::string error;
  if (!hal::load_recording(path, rec, error)) throw CommandError(error.empty() ? path + ": unreadable recording" : error);
  return rec;
}

std::unique_ptr<hal::PenSource> open_embedded_demo(hal::ReplayPace pace) {
  return hal::make_replay_source(embedded_demo(), pace);
}

std::unique_ptr<hal::PenSource> open_recording(const std::string& path, hal::ReplayPace pace) {
  return hal::make_replay_source(load_recording_file(path), pace);
}

// ---------------------------------------------------------------------------------------------
// Hash, signals, clock

uint64_t frame_hash(const uint32_t* pixels, int width, int height) {
  FrameHash h;
  h.add(pixels, size_t(width) * size_t(height));
  return h.value();
}

std::string hash_hex(uint64_t hash) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

namespace {
volatile std::sig_atomic_t quit_flag = 0;
void on_quit_signal(int) { quit_flag = 1; }
}  // namespace

void install_quit_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_quit_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool quit_requested() { return quit_flag != 0; }

int64_t monotonic_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace furrow::host
