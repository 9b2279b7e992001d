// The pen settings an installation chooses without recompiling: the same keys in the kiosk's
// configuration file (section [pen]) and as command-line options, the command line winning.
// Per-tablet quirks stay in data/tablets/*.tablet; a timeout set here beats the tablets file's.
//
// Keys (docs/INPUT.md has the full text):
//   input                 the pen source spec (the kiosk's --input), default auto
//   pressure-curve        linear | gamma:G | bezier:X1,Y1,X2,Y2 | X1 Y1 X2 Y2   (wacom PressureCurve)
//   tip-threshold         ON[,OFF] percent of the pressure range (0: the device's own tip)
//   area                  LEFT,TOP,RIGHT,BOTTOM fractions of the tablet
//   rotate                0 | 90 | 180 | 270, degrees the tablet is turned clockwise
//   left-handed           true | false
//   stuck-tip-timeout-ms  lift a tip silent this long (0: off)
//   proximity-timeout-ms  end proximity after this long without a sample (0: off)
//   pen-filter            off | MIN_CUTOFF,BETA[,D_CUTOFF]: the 1€ smoothing of the position
//   pressure-filter       off | MIN_CUTOFF,BETA[,D_CUTOFF]: the same for the pressure
//   calibration-matrix    A B C D E F: a pen display's, as libinput's LIBINPUT_CALIBRATION_MATRIX
//                         (furrow calibrate writes it; calib::Matrix)
//
// Section [kiosk], what a visitor sees and touches (README's "The visitor's tools"):
//   palette               the tool strip's ink colours, RRGGBB,RRGGBB,... (1 to 8; default
//                         2b2f3a,9a4a2c,2c4f7c,4f6b3a,b8892e)
//   tool-strip-side       auto | left | right | top | bottom (auto: the pen hand's side in
//                         landscape, the bottom in portrait)
//   barrel-button         undo | turn (turn: the object turns while the button is held)
//   idle-timeout          SECONDS without the pen near after which the visitor has left and the
//                         kiosk resets (1..86400; default 90)
//   gallery               FOLDER where each visitor's work is saved at the idle reset, or none
//                         (default: the state folder's gallery/, next to the journal)
//   gallery-keep-sessions N: the newest N sessions are kept (1..1000000; default 1000)
//   gallery-max-mb        M: the newest sessions that fit in M megabytes (1..1000000; default 2048)
//   attract-folder        an absolute path: a folder of .fpen recordings that the idle kiosk
//                         plays in turn, by name (default: the bundled demo)
//   models                MODEL, MODEL, ...: the objects a visitor picks from (1 to 8)
//   pad-actions           CONTROL=ACTION,...: what the tablet's frame controls do, as
//                         --pad-actions takes it (kept as text here and read by the kiosk, which
//                         names this file and line when it is wrong; the command line beats it)
// The two filters are not sample processing: gesture/ runs them on whatever source is drawn
// (a tablet, its recording, the demo), over the tablets file's choice.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "calib/calib.hpp"
#include "hal/hal.hpp"
#include "hal/input/input.hpp"
#include "hal/process/process.hpp"

namespace furrow::hal::settings {

// Every field is optional: only what was given changes the defaults it is applied to.
struct PenSettings {
  std::optional<std::string> input;
  std::optional<process::PressureCurve> pressure_curve;
  std::optional<double> tip_on, tip_off;  // fractions of the pressure range
  std::optional<std::array<double, 4>> area;  // left, top, right, bottom fractions
  std::optional<calib::Rotation> rotation;
  std::optional<bool> left_handed;
  std::optional<int64_t> stuck_tip_timeout_us, proximity_timeout_us;
  std::optional<OneEuroSetting> pen_filter, pressure_filter;
  std::optional<calib::Matrix> calibration;

  // The fields given in `over` replace these.
  void merge(const PenSettings& over);
  // Whether anything that changes samples was given (input aside).
  bool changes_processing() const;
};

// The [kiosk] section; every field is optional.
struct KioskSettings {
  std::optional<std::vector<uint32_t>> palette;  // 0xffRRGGBB
  std::optional<std::string> tool_strip_side;   // one of tool_strip_sides
  std::optional<std::string> barrel_button;     // one of barrel_buttons
  std::optional<int64_t> idle_timeout_us;
  std::optional<std::string> gallery;  // a folder, or "none"
  std::optional<int64_t> gallery_keep_sessions, gallery_max_mb;
  std::optional<std::string> attract_folder;     // checked to hold at least one recording
  std::optional<std::vector<std::string>> models;  // model specs, as --model takes them
  std::optional<std::string> pad_actions;           // gesture::PadActions::parse reads it
  int pad_actions_line = 0;                         // where it was given
};
inline constexpr std::array<std::string_view, 10> kiosk_keys = {"palette", "tool-strip-side", "barrel-button",
                                                                "idle-timeout", "gallery", "gallery-keep-sessions",
                                                                "gallery-max-mb", "attract-folder", "models",
                                                                "pad-actions"};
inline constexpr int64_t max_gallery_count = 1'000'000;  // the largest gallery-keep-sessions and gallery-max-mb
inline constexpr std::array<std::string_view, 5> tool_strip_sides = {"auto", "left", "right", "top", "bottom"};
inline constexpr std::array<std::string_view, 2> barrel_buttons = {"undo", "turn"};
inline constexpr size_t max_palette = 8;
inline constexpr size_t max_models = 8;
// The .fpen files in `folder` (not its subfolders), sorted by name. False with `error` naming
// the folder when it cannot be read or holds none.
bool attract_recordings(const std::string& folder, std::vector<std::string>& out, std::string& error);
// Sets one [kiosk] key from its text; false with `error` naming the problem.
bool set(KioskSettings& settings, std::string_view key, std::string_view value, std::string& error);

inline constexpr std::array<std::string_view, 11> keys = {
    "input", "pressure-curve", "tip-threshold", "area", "rotate", "left-handed", "stuck-tip-timeout-ms",
    "proximity-timeout-ms", "pen-filter", "pressure-filter", "calibration-matrix"};

// Sets one key from its text; false with `error` naming the problem (the caller says where:
// "FILE:LINE: KEY: ..." or "--KEY: ...").
bool set(PenSettings& settings, std::string_view key, std::string_view value, std::string& error);

// The command-line options, one per key but `input` (each command has its own --input) and
// `calibration-matrix` (a display's, measured by furrow calibrate, not typed):
// --pressure-curve CURVE, ..., and --left-handed (with --right-handed to undo the file's),
// flags that give "true" / "false". `drawing` marks the settings of what is drawn (the filters)
// rather than of the samples: a command that only records samples leaves them out.
struct OptionText {
  std::string_view key, value_name, help;
  bool drawing = false;
};
inline constexpr std::array<OptionText, 9> options = {{
    {"pressure-curve", "CURVE", "Pressure curve: linear, gamma:G (0.1..10), bezier:X1,Y1,X2,Y2 or \"X1 Y1 X2 Y2\" (0..100, as xf86-input-wacom's PressureCurve)"},
    {"tip-threshold", "ON[,OFF]", "Tip down at ON, up below OFF, percent of the pressure range (kiosk default 2,1; 0: the tablet's own tip, as furrow record keeps it)"},
    {"area", "L,T,R,B", "Active area: the part of the tablet used, as fractions (default 0,0,1,1)"},
    {"rotate", "DEGREES", "The tablet is turned clockwise by 0, 90, 180 or 270 degrees"},
    {"left-handed", "", "Left-handed: the tablet turned by 180 degrees"},
    {"stuck-tip-timeout-ms", "MS", "Lift a tip that stays down this long without a sample (0: off; default: the tablets file's)"},
    {"proximity-timeout-ms", "MS", "End proximity after this long without a sample (0: off; default: the tablets file's, or 500 for tablets that do not report it)"},
    {"pen-filter", "MIN,BETA[,DCUT]", "Smoothing of the pen position (1€ filter): min cutoff Hz, beta Hz per mm/s, derivative cutoff Hz (default 1); or off (default: the tablets file's, else the defaults of docs/INPUT.md)", true},
    {"pressure-filter", "MIN,BETA[,DCUT]", "Smoothing of the pressure (1€ filter), beta Hz per pressure range/s; or off (default: the tablets file's, else the defaults of docs/INPUT.md)", true},
}};
// The values given on the command line, by key (an empty value: not given). False with
// "--KEY: problem".
bool from_options(const std::map<std::string, std::string>& values, PenSettings& out, std::string& error);

// Reads a configuration file: a [pen] section and a [kiosk] section of `key = value` lines,
// comments on lines starting with '#' or ';' (or after " ;"). False with one line
// "FILE:LINE: problem" (or "FILE: problem"). These two read the pen's settings only (a [kiosk]
// section is checked and left aside).
bool load_file(const std::string& path, PenSettings& out, std::string& error);
bool parse_text(std::string_view text, const std::string& name, PenSettings& out, std::string& error);
// Both sections, [pen] and [kiosk].
bool load_file(const std::string& path, PenSettings& pen, KioskSettings& kiosk, std::string& error);
bool parse_text(std::string_view text, const std::string& name, PenSettings& pen, KioskSettings& kiosk, std::string& error);
// Sets `key` in the [pen] section of the configuration file at `path` (made when missing), the
// rest of the file as it was, written atomically. A file that does not read is left alone.
bool write_key(const std::string& path, std::string_view key, const std::string& value, std::string& error);
// LIBINPUT_CALIBRATION_MATRIX's six numbers in calib's fixed point; false when one is not a
// number or beyond +-100.
bool matrix_from(const std::array<double, 6>& m, calib::Matrix& out);

// The configuration file the kiosk reads: $XDG_CONFIG_HOME/furrow/furrow.conf (XDG_CONFIG_HOME
// defaulting to ~/.config), else /etc/furrow/furrow.conf; "" when neither exists.
std::string default_config_file();

// The filters given (pen-filter, pressure-filter); they go over a source's own.
PenFilters filters(const PenSettings& settings);

// The settings applied on top of `base`.
process::ProcessOptions processing(const PenSettings& settings, process::ProcessOptions base);
input::DeviceOptions device_options(const PenSettings& settings, input::DeviceOptions base);

// Opens a pen source with the settings. Device specs go through hal/input on `device_base`
// (whose processing holds the device defaults, e.g. the 2 %/1 % tip threshold); recordings are
// replayed as they were recorded, with only the settings given applied on top.
std::unique_ptr<PenSource> open_source(const std::string& spec, const PenSettings& settings,
                                       const input::DeviceOptions& device_base, const ReplayOptions& replay_options,
                                       std::string& error);

}  // namespace furrow::hal::settings
