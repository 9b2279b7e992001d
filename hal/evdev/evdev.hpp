// evdev pen tablets: the tablet state machine that turns kernel input_event frames into pen
// samples (pure code, driven by tests with recorded event streams), and the libevdev backend
// that feeds it from /dev/input/event* (thin: discovery, grab, resync, unplug and reconnect).
//
// The state machine follows the kernel's tablet protocol (Documentation/input/event-codes.rst):
// BTN_TOOL_* tells proximity and tool, BTN_TOUCH contact, ABS_* the axes, SYN_REPORT closes a
// frame. One frame that carries pen state gives one sample. After SYN_DROPPED everything up to
// the next SYN_REPORT is discarded; the backend then feeds libevdev's resync frame.
#pragma once

#include <array>
#include <bitset>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include <linux/input-event-codes.h>

#include "hal/hal.hpp"

namespace furrow::hal::evdev {

struct InputEvent {
  int64_t t_us = 0;  // the event's timestamp
  uint16_t type = 0, code = 0;
  int32_t value = 0;
};

struct AbsInfo {
  int32_t value = 0, minimum = 0, maximum = 0, fuzz = 0, flat = 0, resolution = 0;
  friend bool operator==(const AbsInfo&, const AbsInfo&) = default;
};

// What a device declares: the evemu description, libevdev's view of a node, or `libinput record`'s.
struct DeviceDescription {
  std::string name;
  uint16_t bustype = 0, vendor = 0, product = 0, version = 0;
  std::bitset<EV_CNT> types;
  std::bitset<KEY_CNT> keys;
  std::bitset<ABS_CNT> abs;
  std::array<AbsInfo, ABS_CNT> absinfo{};
  std::bitset<INPUT_PROP_CNT> props;
  bool has_key(unsigned code) const { return code < KEY_CNT && keys.test(code); }
  bool has_abs(unsigned code) const { return code < ABS_CNT && abs.test(code); }
};

// A pen tablet: ABS_X and ABS_Y with BTN_TOOL_PEN, or (for tablets that never report a tool,
// such as early UC-Logic ones) with BTN_STYLUS and ABS_PRESSURE. Touchpads, touchscreens and
// mice are not.
bool is_pen_tablet(const DeviceDescription& d);

// Axis ranges (and resolutions: units per mm, tilt units per degree) from the absinfo.
PenDeviceInfo pen_device_info(const DeviceDescription& d);

// What a tablets file says about a device (see hal/tablets).
struct TabletQuirks {
  // The tilt range the device really reports, mapped onto the declared absinfo range.
  std::optional<std::pair<int32_t, int32_t>> tilt_reported_range;
};

class TabletState {
 public:
  explicit TabletState(const DeviceDescription& d, const TabletQuirks& quirks = {});
  // Feeds one event. True when it closed a frame that carried pen state; `out` is that sample.
  // Axis values are clamped into the declared absinfo range; timestamps never go backwards.
  bool feed(const InputEvent& ev, PenSample& out);
  // libevdev reported SYN_DROPPED and is about to hand over its resync frame: forget the frame
  // read so far (it is incomplete) and take the resync events as a new frame. (A SYN_DROPPED fed
  // through feed() is the kernel's raw protocol instead: everything up to the next SYN_REPORT is
  // dropped.)
  void discard_frame();
  // The device went away (ENODEV) at t_us: when the pen was in proximity, the sample that ends
  // the stroke cleanly (tip up, out of proximity) and true.
  bool lost(int64_t t_us, PenSample& out);
  // False for tablets without BTN_TOOL_* keys: they never tell proximity-out, so the caller must
  // end proximity on silence.
  bool reports_proximity() const { return has_tool_keys_; }
  const PenSample& last() const { return last_; }
  int64_t dropped_frames() const { return dropped_frames_; }

 private:
  int32_t clamp_axis(unsigned code, int32_t v) const;

  DeviceDescription desc_;
  TabletQuirks quirks_;
  bool has_tool_keys_ = false;
  bool seen_tool_event_ = false;
  // What the device state is (the values last reported) and what the frame being read changes.
  PenSample last_;
  PenSample pending_;
  uint32_t tools_down_ = 0;       // bit i: tool key BTN_TOOL_PEN + i is down
  uint32_t pending_tools_ = 0;
  bool touch_ = false, pending_touch_ = false;
  uint32_t buttons_ = 0, pending_buttons_ = 0;
  bool frame_has_pen_ = false;
  bool dropping_ = false;
  int64_t dropped_frames_ = 0;
  int64_t last_t_us_ = INT64_MIN;
};

// --- the libevdev backend -------------------------------------------------------------------

struct EvdevOptions {
  bool grab = false;  // EVIOCGRAB: the kiosk gets the pen alone (no desktop cursor)
  std::string input_dir = "/dev/input";
  // The quirks of the device opened (from the tablets files); none when empty.
  std::function<TabletQuirks(const DeviceDescription&)> quirks_for;
};

// A pen tablet found among the event nodes.
struct EvdevCandidate {
  std::string path;
  DeviceDescription description;
};

// Whether the backend was built (libevdev found at configure time).
bool evdev_available();
// The pen tablets among INPUT_DIR/event* that can be opened. `error` explains an empty result
// (no permission, no such directory). Never blocks.
std::vector<EvdevCandidate> find_evdev_tablets(const EvdevOptions& options, std::string& error);
// `path` empty: the first pen tablet found (and, after an unplug, the first that comes back).
// A source that never blocks: reads are non-blocking, SYN_DROPPED is resynced through libevdev,
// ENODEV ends the current stroke with a synthesized pen-up and the source waits for the tablet
// (inotify on the input directory) in the `disconnected` state.
std::unique_ptr<PenSource> open_evdev_source(const std::string& path, const EvdevOptions& options,
                                             std::string& error);

}  // namespace furrow::hal::evdev
