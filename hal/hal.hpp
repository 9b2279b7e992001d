// Pen input: the sample every backend fills and the source interface they implement.
//
// A source is polled from the display loop and never blocks it: read() hands over the samples
// that are due by `now_us` and returns at once. Backends live in their own folders (replay/,
// evdev/, hidapi/, libusb/); hal/input parses a source spec and opens the backend it names.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace furrow::hal {

enum class PenTool : uint8_t { none, pen, eraser };

// Bits of PenSample::buttons.
inline constexpr uint32_t button_stylus = 1u << 0;   // lower barrel button
inline constexpr uint32_t button_stylus2 = 1u << 1;  // upper barrel button
inline constexpr uint32_t button_stylus3 = 1u << 2;

struct PenSample {
  int64_t t_us = 0;  // microseconds, monotonic, from the source's own clock origin
  int32_t x = 0, y = 0;  // device units within PenDeviceInfo::x / y
  int32_t pressure = 0;
  int32_t tilt_x = 0, tilt_y = 0;
  PenTool tool = PenTool::none;
  uint32_t buttons = 0;
  bool in_proximity = false;
  bool tip_down = false;
  friend bool operator==(const PenSample&, const PenSample&) = default;
};

struct AxisRange {
  int32_t min = 0, max = 0;
  int32_t resolution = 0;  // units per millimetre (x, y) or per degree (tilt); 0 if unknown
  friend bool operator==(const AxisRange&, const AxisRange&) = default;
};

struct PenDeviceInfo {
  std::string name;
  AxisRange x, y, pressure, tilt_x, tilt_y;
  friend bool operator==(const PenDeviceInfo&, const PenDeviceInfo&) = default;
};

// Smoothing of a pen's position and of its pressure: the speed-adaptive low-pass of Casiez,
// Roussel and Vogel ("1€ filter", CHI 2012) that gesture/ runs in fixed point. A still pen is
// filtered at min_cutoff; the cutoff rises by beta for each unit of speed, so a moving pen lags
// little. Values are exact decimals in millionths, so a setting read from text reaches the
// fixed-point filter without floating point.
struct OneEuroSetting {
  bool on = false;            // off is a valid setting: the samples pass unfiltered
  int64_t min_cutoff_e6 = 0;  // Hz
  int64_t beta_e6 = 0;        // Hz per mm/s (position), Hz per pressure range/s (pressure)
  int64_t d_cutoff_e6 = 0;    // Hz: the cutoff of the speed estimate
  friend bool operator==(const OneEuroSetting&, const OneEuroSetting&) = default;
};

// What a source's tablet asks for (data/tablets); unset: gesture/'s defaults.
struct PenFilters {
  std::optional<OneEuroSetting> position, pressure;
  // The filters given in `over` replace these.
  void merge(const PenFilters& over) {
    if (over.position) position = over.position;
    if (over.pressure) pressure = over.pressure;
  }
  friend bool operator==(const PenFilters&, const PenFilters&) = default;
};

enum class SourceState : uint8_t {
  active,        // samples may come
  disconnected,  // the device went away; the source is waiting for it to come back
  finished,      // a recording played to its end
  failed,        // unrecoverable; error() says why
};

class PenSource {
 public:
  virtual ~PenSource() = default;
  virtual const PenDeviceInfo& info() const = 0;
  // Appends every sample due by now_us (the caller's monotonic clock, µs) and returns at once.
  // The samples appended are valid whatever state is returned: the call that hands over the
  // last samples of a recording already returns `finished`, so process `out` before acting on
  // the state.
  virtual SourceState read(std::vector<PenSample>& out, int64_t now_us) = 0;
  // A descriptor to poll() for readability, or -1 when the source has none (replay).
  virtual int poll_fd() const { return -1; }
  // A recording knows when its next sample is due on the caller's clock, so a caller that runs
  // on a simulated clock can skip a pause at once; -1 when that is unknown (a tablet) or when
  // nothing more will come.
  virtual int64_t next_due_us() const { return -1; }
  // The smoothing the tablet behind this source asks for (its tablets file); a recording asks
  // for nothing.
  virtual PenFilters filters() const { return {}; }
  virtual const std::string& error() const = 0;
};

}  // namespace furrow::hal
