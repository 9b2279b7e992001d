// Known tablets, as data files (data/tablets/*.tablet) read at start-up: a name for a USB
// VID:PID, the vendor modes the tablet can be switched into, and quirks. Nothing about a
// particular tablet is code.
//
//   # Huion New 1060 Plus: UC-Logic firmware, protocol v2 or else v1
//   [Huion New 1060 Plus]
//   MatchUSB=256c:006e                     (256c:* for the vendor's other tablets)
//   Mode=uclogic-v2.mode uclogic-v1.mode   (tried in order; or the ModeSwitch* keys inline;
//                                           Mode=none: no mode, not even the vendor's)
//   TiltReportedRange=0:127        (the device reports this range where it declares another)
//   StuckTipTimeoutMs=250          (no tip-up after a fast lift)
//   ProximityTimeoutMs=500         (no proximity reporting)
//   PenFilter=1.5,0.02             (1€ smoothing of the position: MIN_CUTOFF,BETA[,D_CUTOFF], or off)
//   PressureFilter=off             (the same for the pressure)
//
// A mode (a .mode file, or the same keys inline in a tablet's section):
//   ModeSwitch=string-descriptor:200   reading it switches the tablet and returns its parameters
//                                      (no ModeSwitch: the template applies as it is)
//   ModeSwitchParams=x_max:le24@2 ...  NAME:leBITS@OFFSET values in the answer's raw bytes
//   ModeSwitchMinLength=18             a shorter answer is not this mode's
//   ModeSwitchRejectText=yes           an answer that is only UTF-16 text is not this mode's
//   ModeSwitchAlsoRead=123             string descriptors read after the switch (frame buttons on)
//   ModeSwitchInterface=0              the USB interface the mode's reports come on (default any)
//   ModeSwitchOutput=3 02 b0 04 ...    a report sent to this interrupt OUT endpoint first
//   ModeSwitchReportDescriptor=FILE    the template the switched reports follow
//
// A report-descriptor template is hex bytes with {EXPR:N} placeholders: EXPR is a parameter
// name, an integer, or NAME*K/NAME..., evaluated left to right; N is the little-endian width.
// Lines starting with '@' are report rules (hid::ReportRule), numbers decimal or 0x hex:
//   @subreport ID BYTE VALUE NEWID   @bytes ID B0 B1 ...   @xor ID BYTE MASK
//   @negate ID BYTE                  @map ID BYTE FROM TO
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hal/hal.hpp"
#include "hal/hid/hid.hpp"

namespace furrow::hal::tablets {

struct ModeSwitchParam {
  std::string name;
  uint32_t offset = 0;  // byte offset in the raw string descriptor (bLength first)
  uint32_t bytes = 0;   // little-endian width, 1..4
};

struct ModeSwitch {
  std::string name;           // the .mode file's stem, or the inline mode's template file's
  bool inline_keys = false;   // from ModeSwitch* keys in a tablet's own section
  int string_descriptor = 0;  // 0: none, the template applies as it is
  uint32_t min_length = 0;    // bytes, bLength included
  bool reject_text = false;
  std::vector<int> also_read;
  int interface = -1;         // -1: any
  // A report sent before the string descriptor is read (UGEE v2's magic), to this interrupt OUT
  // endpoint; none when empty.
  int output_endpoint = 0;
  std::vector<uint8_t> output;
  std::vector<ModeSwitchParam> params;
  // The parameters a recording is read with when it holds neither the tablet's answer nor its
  // facts (a live tablet always answers): wide enough that no position is clipped, with the
  // protocol's usual pressure range and resolution. Empty: such a recording is not read in this mode.
  std::map<std::string, int64_t> unanswered;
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
  bool any_product = false;       // MatchUSB=VVVV:*, the vendor's other tablets
  std::vector<ModeSwitch> modes;  // tried in order
  bool own_modes = false;         // a Mode or ModeSwitch key (Mode=none: no modes, none inherited)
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
  // The tablet with this VID:PID, else the vendor's entry for its other tablets (VVVV:*).
  const Tablet* find(uint16_t vendor, uint16_t product) const;
  // A tablet's modes: its own, else those of its vendor's VVVV:* entry (the family's firmware).
  const std::vector<ModeSwitch>& modes(const Tablet& t) const;
  const std::vector<Tablet>& tablets() const { return tablets_; }

 private:
  std::vector<Tablet> tablets_;
};

// FURROW_TABLETS_DIR when set, else the data/tablets folder the program was built with.
std::string default_directory();

// The parameters a mode switch reads from the string descriptor's raw bytes; false with `error`
// when the answer is not this mode's (too short, only text).
bool read_mode_switch_params(const ModeSwitch& m, std::span<const uint8_t> string_descriptor,
                             std::map<std::string, int64_t>& out, std::string& error);
// A report descriptor from a template and parameter values ('@' rule lines are skipped).
bool fill_report_descriptor(std::string_view tmpl, const std::map<std::string, int64_t>& values,
                            std::vector<uint8_t>& out, std::string& error);
// The '@' report rules of a template; errors are "line N: problem".
bool parse_report_rules(std::string_view tmpl, std::vector<hid::ReportRule>& out, std::string& error);

// A mode made ready for a decoder: the filled template, its rules, the parameters used.
struct ReadyMode {
  const ModeSwitch* mode = nullptr;
  std::map<std::string, int64_t> params;
  std::vector<uint8_t> descriptor;
  std::vector<hid::ReportRule> rules;
  bool assumed = false;  // the parameters are the mode's ModeSwitchUnanswered ones
};
// Reads string descriptor INDEX's raw bytes (bLength first); false when there is none.
using StringReader = std::function<bool(int index, std::vector<uint8_t>& out)>;
// Sends a mode's output report to the device's interrupt OUT endpoint; false when it cannot.
using OutputWriter = std::function<bool(int endpoint, std::span<const uint8_t> report)>;
// Switches into `m` through `read_string` (a device, or recorded string descriptors) or, with no
// reader, takes its parameters from `facts` (x_max, y_max, pressure_max, resolution), with
// neither, from the mode's ModeSwitchUnanswered values (a recording of a tablet nobody probed). A live
// device also gets the mode's output report through `write` first (recorded answers need none).
// False with `error` when the tablet does not answer as this mode.
bool prepare_mode(const ModeSwitch& m, const StringReader& read_string, const std::map<std::string, int64_t>* facts,
                  ReadyMode& out, std::string& error, const OutputWriter& write = {});
// How first_ready_mode looks: prepare_mode's reader, facts and writer; only the modes of this USB
// interface (-1: any); and a test a ready mode must pass (none: every ready mode does).
struct ModeSearch {
  StringReader read_string;
  const std::map<std::string, int64_t>* facts = nullptr;
  OutputWriter write;
  int interface = -1;
  std::function<bool(const ReadyMode&)> accept;
};
// The first of a tablet's modes (its own or its family's) that is made ready the way `how` says;
// false when none.
bool first_ready_mode(const Database& db, const Tablet& t, const ModeSearch& how, ReadyMode& out);
// "uclogic-v2 (string descriptor 200), then uclogic-v1 (string descriptor 100)", or "none".
std::string describe_modes(const Database& db, const Tablet& t);

// String descriptors as DIGImend's probe lists them: "S INDEX BYTES..." lines in hex; other lines
// are ignored.
std::map<int, std::vector<uint8_t>> parse_string_descriptors(std::string_view text);

// Maps a tilt value from the range the device really reports into the one it declares.
int32_t remap_tilt(int32_t v, std::pair<int32_t, int32_t> reported, int32_t declared_min, int32_t declared_max);

}  // namespace furrow::hal::tablets
