// Known tablets, as data files (data/tablets/*.tablet) read at start-up: a name for a USB
// VID:PID, a vendor mode switch, and quirks. Nothing about a particular tablet is code.
//
//   # Huion H1161: UC-Logic firmware, full resolution after reading string descriptor 200
//   [Huion H1161]
//   MatchUSB=256c:006d
//   ModeSwitch=string-descriptor:200
//   ModeSwitchParams=x_max:le24@2 y_max:le24@5 pressure_max:le16@8 resolution:le16@10
//   ModeSwitchReportDescriptor=uclogic-v2-pen.rdesc
//   TiltReportedRange=0:127        (the device reports this range where it declares another)
//   StuckTipTimeoutMs=250          (no tip-up after a fast lift)
//   ProximityTimeoutMs=500         (no proximity reporting)
//   PenFilter=1.5,0.02             (1€ smoothing of the position: MIN_CUTOFF,BETA[,D_CUTOFF], or off)
//   PressureFilter=off             (the same for the pressure)
//
// A report-descriptor template is hex bytes with {EXPR:N} placeholders: EXPR is a parameter
// name, an integer, or NAME*K/NAME..., evaluated left to right; N is the little-endian width.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hal/hal.hpp"

namespace furrow::hal::tablets {

struct ModeSwitchParam {
  std::string name;
  uint32_t offset = 0;  // byte offset in the raw string descriptor (bLength first)
  uint32_t bytes = 0;   // little-endian width, 1..4
};

struct ModeSwitch {
  int string_descriptor = 0;  // 0: none
  std::vector<ModeSwitchParam> params;
  std::string report_descriptor_template;  // the template's text, empty when none
};

struct Quirks {
  std::optional<std::pair<int32_t, int32_t>> tilt_reported_range;
  int64_t stuck_tip_timeout_us = 0;
  int64_t proximity_timeout_us = 0;
  PenFilters filters;  // the tablet's jitter calls for this smoothing (gesture/ runs it)
};

struct Tablet {
  std::string file;  // where it was read from, for messages
  std::string name;
  uint16_t vendor = 0, product = 0;
  ModeSwitch mode_switch;
  Quirks quirks;
};

class Database {
 public:
  // Reads every *.tablet in `dir`; errors are "FILE:LINE: problem". A broken file is skipped
  // (false and the first error are returned) and the others are still loaded.
  bool load_directory(const std::string& dir, std::string& error);
  // `read_template` loads a ModeSwitchReportDescriptor file named relative to the tablet file.
  bool parse(std::string_view text, const std::string& file, std::string& error,
             const std::string& template_dir = {});
  const Tablet* find(uint16_t vendor, uint16_t product) const;
  const std::vector<Tablet>& tablets() const { return tablets_; }

 private:
  std::vector<Tablet> tablets_;
};

// FURROW_TABLETS_DIR when set, else the data/tablets folder the program was built with.
std::string default_directory();

// The parameters a mode switch reads from the string descriptor's raw bytes.
bool read_mode_switch_params(const ModeSwitch& m, std::span<const uint8_t> string_descriptor,
                             std::map<std::string, int64_t>& out, std::string& error);
// A report descriptor from a template and parameter values.
bool fill_report_descriptor(std::string_view tmpl, const std::map<std::string, int64_t>& values,
                            std::vector<uint8_t>& out, std::string& error);

// Maps a tilt value from the range the device really reports into the one it declares.
int32_t remap_tilt(int32_t v, std::pair<int32_t, int32_t> reported, int32_t declared_min, int32_t declared_max);

}  // namespace furrow::hal::tablets
