// Recordings in the Linux input community's formats, read as pen recordings:
//   evemu-record (EVEMU 1.1 to 1.3: the "# EVEMU" comment header or the N:/I:/P:/B:/A: lines
//     describe the device, E: lines are input events; the description may be a separate file),
//   hid-recorder (hid-tools: R: report descriptor, N:, P:, I:, E: reports, decoded through the
//     HID parser), and
//   `libinput record` YAML, version 1 (the evdev description and the evdev event frames).
// The format is told from the content, whatever the file is called. Every importer produces one
// sample per input frame that carries pen state, with timestamps from the first event on.
// Pure code apart from import_file(), which reads the file (and a .desc beside it).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hal/evdev/evdev.hpp"
#include "hal/hal.hpp"
#include "hal/replay/replay.hpp"
#include "hal/tablets/tablets.hpp"

namespace furrow::hal::import {

enum class Format : uint8_t { unknown, evemu, evemu_description, hid_recorder, libinput_record };

// The format of a file's content; unknown for anything else (the project's own .fpen included).
Format detect_format(std::string_view text);
const char* format_name(Format f);

// Refuses larger inputs before reading them (a day of 200 Hz events is well under this). An
// evemu or hid-recorder import holds about 2.5 bytes of memory per byte of the file (1.3 GB at
// the limit); a libinput record's YAML tree about 30, so its limit is lower (about 2 GB there).
inline constexpr size_t max_import_bytes = size_t(512) << 20;
inline constexpr size_t max_libinput_record_bytes = size_t(64) << 20;
// A tablet's string descriptors and facts (probe.txt, tablet.yml) are a few kilobytes.
inline constexpr size_t max_tablet_facts_bytes = size_t(1) << 20;
// Longer lines are refused (the longest real line, a hid-recorder R: line, is under 50 KB).
inline constexpr size_t max_import_line = 1 << 20;

struct Imported {
  Recording recording;
  Format format = Format::unknown;
  int64_t frames = 0;          // input frames (evdev SYN_REPORT frames, HID reports) read
  int64_t dropped_frames = 0;  // evdev frames cut by SYN_DROPPED
  // What the importer had to assume ("device description read from X.desc"); for '#' comments.
  std::vector<std::string> notes;
};

// Errors are "LINE: problem" (the caller prefixes the file name).

struct ImportOptions {
  // An evemu device description for an event file that has none; when empty, a single .desc
  // file beside the input whose name shares the input's stem (before the first '.') is used.
  std::string description_path;
  // Known tablets: their quirks apply to the recorded device (matched by USB VID:PID), and a
  // hid-recorder file of a tablet in a vendor mode is read through that mode's template.
  const tablets::Database* tablets = nullptr;
  // What gives a vendor mode its parameters: the tablet's string descriptors (DIGImend's
  // probe.txt, "S INDEX BYTES" lines) or, without them, its facts (DIGImend's tablet.yml).
  // import_file reads the files named here, or the probe.txt and tablet.yml beside the recording.
  std::string strings_path, facts_path;
  std::optional<std::map<int, std::vector<uint8_t>>> string_descriptors;
  std::optional<std::map<std::string, int64_t>> facts;
};

// DIGImend tablet facts (tablet.yml): x_max and y_max (working area times resolution),
// pressure_max (pressure levels - 1) and resolution (lines per inch), those the file gives.
bool parse_tablet_facts(std::string_view text, std::map<std::string, int64_t>& out, std::string& error);

// `description` may be empty when `text` carries the description itself.
bool import_evemu(std::string_view text, std::string_view description, Imported& out, std::string& error,
                  const ImportOptions& options = {});
bool parse_evemu_description(std::string_view text, evdev::DeviceDescription& out, std::string& error);
// The events of an evemu file's E: lines in file order, times as recorded (not from zero); every
// other line is checked as import_evemu checks it.
bool parse_evemu_events(std::string_view text, std::vector<evdev::InputEvent>& out, std::string& error);
// A descriptor with no pen field and no tablet controls is an error; a pen descriptor without
// reports is zero samples. The frame's controls go to recording.pad_events.
bool import_hid_recorder(std::string_view text, Imported& out, std::string& error, const ImportOptions& options = {});
bool import_libinput_record(std::string_view text, Imported& out, std::string& error,
                            const ImportOptions& options = {});
// By detected format.
bool import_text(std::string_view text, std::string_view description, Imported& out, std::string& error,
                 const ImportOptions& options = {});

// Reads and imports a file; errors are "PATH:LINE: problem" or "PATH: problem".
bool import_file(const std::string& path, const ImportOptions& options, Imported& out, std::string& error);

// Writes an evemu-record file (EVEMU 1.3) that plays the samples back as a pen tablet: the
// device description and one frame per sample.
std::string format_evemu(const Recording& r);

}  // namespace furrow::hal::import
