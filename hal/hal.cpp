// Picks a pen source from a spec string.
//
// Each backend has one entry in `backends` below. The device backends (evdev/, hidapi/,
// libusb/) check the spec's syntax here and are opened through hal/input, which adds the
// common pen processing; a backend left out of the build says so in its error.
#include "hal/hal.hpp"

#include <unistd.h>

#include <string_view>

#include "hal/input/input.hpp"
#include "hal/replay/replay.hpp"

namespace furrow::hal {
namespace {

// The spec as given, made safe for a one-line message.
std::string printable(std::string_view s) {
  std::string out;
  for (unsigned char c : s.substr(0, 200)) out += (c < 0x20 || c == 0x7f) ? '?' : char(c);
  if (s.size() > 200) out += "...";
  return out;
}

struct Spec {
  std::string text;      // the whole spec
  std::string argument;  // after "name:"
  bool has_argument = false;
};

using Opener = std::unique_ptr<PenSource> (*)(const Spec&, const SourceOptions&, std::string& error);

std::unique_ptr<PenSource> open_replay_file(const std::string& path, const SourceOptions& options, std::string& error) {
  Recording recording;
  // evemu, hid-recorder and libinput record files replay too (hal/import), told by content.
  if (input::is_foreign_recording(path)) {
    if (!input::load_foreign_recording(path, recording, error)) return nullptr;
    return make_replay_source(std::move(recording), options.pace, options.max_samples_per_read);
  }
  if (!load_recording(path, recording, error)) return nullptr;
  return make_replay_source(std::move(recording), options.pace, options.max_samples_per_read);
}

std::unique_ptr<PenSource> open_replay(const Spec& spec, const SourceOptions& options, std::string& error) {
  if (spec.argument.empty()) {
    error = printable(spec.text) + ": expected replay:FILE";
    return nullptr;
  }
  return open_replay_file(spec.argument, options, error);
}

bool is_hex_id(std::string_view s) {
  if (s.empty() || s.size() > 4) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F'))) return false;
  return true;
}

// "VID:PID", both hexadecimal USB ids.
bool is_usb_id_pair(std::string_view s) {
  const size_t colon = s.find(':');
  return colon != std::string_view::npos && is_hex_id(s.substr(0, colon)) && is_hex_id(s.substr(colon + 1));
}

std::unique_ptr<PenSource> open_evdev(const Spec& spec, const SourceOptions&, std::string& error) {
  if (spec.has_argument && spec.argument.empty()) {
    error = printable(spec.text) + ": expected evdev or evdev:PATH (e.g. evdev:/dev/input/event5)";
    return nullptr;
  }
  return input::open_device(spec.text, input::DeviceOptions{}, error);
}

std::unique_ptr<PenSource> open_usb_backend(const Spec& spec, const char* backend, std::string& error) {
  if (spec.has_argument && !is_usb_id_pair(spec.argument)) {
    error = printable(spec.text) + ": expected " + backend + " or " + backend +
            ":VID:PID with hexadecimal USB ids (e.g. " + backend + ":056a:0374)";
    return nullptr;
  }
  return input::open_device(spec.text, input::DeviceOptions{}, error);
}

std::unique_ptr<PenSource> open_hidapi(const Spec& spec, const SourceOptions&, std::string& error) {
  return open_usb_backend(spec, "hidapi", error);
}

std::unique_ptr<PenSource> open_libusb(const Spec& spec, const SourceOptions&, std::string& error) {
  return open_usb_backend(spec, "libusb", error);
}

// The first device backend that finds a tablet (evdev, then hidapi, then libusb).
std::unique_ptr<PenSource> open_auto(const Spec& spec, const SourceOptions&, std::string& error) {
  if (spec.has_argument) {
    error = printable(spec.text) + ": 'auto' takes no argument";
    return nullptr;
  }
  return input::open_device(spec.text, input::DeviceOptions{}, error);
}

struct Backend {
  std::string_view name;
  Opener open;
};

constexpr Backend backends[] = {
    {"replay", open_replay}, {"evdev", open_evdev}, {"hidapi", open_hidapi},
    {"libusb", open_libusb}, {"auto", open_auto},
};

// "name:..." where name could be a backend's (lower-case letters, digits, '_', '-').
bool looks_like_scheme(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) return false;
  return true;
}

}  // namespace

std::unique_ptr<PenSource> open_pen_source(const std::string& spec, const SourceOptions& options, std::string& error) {
  if (spec.empty()) {
    error = std::string("empty pen source (expected ") + pen_source_spec_help + ")";
    return nullptr;
  }
  const size_t colon = spec.find(':');
  const std::string_view name = std::string_view(spec).substr(0, colon);
  for (const Backend& b : backends) {
    if (name != b.name) continue;
    Spec s{spec, colon == std::string::npos ? std::string() : spec.substr(colon + 1), colon != std::string::npos};
    // A bare "replay" with no colon is more likely a file of that name than a spec.
    if (b.name == "replay" && !s.has_argument) break;
    return b.open(s, options, error);
  }
  // "bluetooth:..." is an unknown source, unless a file of exactly that name exists.
  if (colon != std::string::npos && looks_like_scheme(name) && access(spec.c_str(), F_OK) != 0) {
    error = printable(spec) + ": unknown pen source '" + printable(name) + "' (expected " + pen_source_spec_help + ")";
    return nullptr;
  }
  return open_replay_file(spec, options, error);
}

}  // namespace furrow::hal
