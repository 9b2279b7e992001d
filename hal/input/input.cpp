#include "hal/input/input.hpp"

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <mutex>
#include <string_view>

#include "files/files.hpp"
#include "hal/evdev/evdev.hpp"
#include "hal/hidapi/hidapi.hpp"
#include "hal/import/import.hpp"
#include "hal/libusb/libusb.hpp"

namespace furrow::hal::input {
namespace {

using files::printable;

bool parse_hex16(std::string_view s, uint16_t& v) {
  if (s.empty() || s.size() > 4) return false;
  unsigned n = 0;
  for (char c : s) {
    const int d = (c >= '0' && c <= '9') ? c - '0' : (c >= 'a' && c <= 'f') ? c - 'a' + 10 : (c >= 'A' && c <= 'F') ? c - 'A' + 10 : -1;
    if (d < 0) return false;
    n = n * 16 + unsigned(d);
  }
  v = uint16_t(n);
  return true;
}

// "VID:PID", both hexadecimal USB ids.
bool parse_usb_id(std::string_view arg, uint16_t& vendor, uint16_t& product) {
  const size_t colon = arg.find(':');
  return colon != std::string_view::npos && parse_hex16(arg.substr(0, colon), vendor) &&
         parse_hex16(arg.substr(colon + 1), product);
}

// "name:..." where name could be a backend's (lower-case letters, digits, '_', '-').
bool looks_like_scheme(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) return false;
  return true;
}

std::string usb_id(uint16_t v, uint16_t p) {
  char b[16];
  std::snprintf(b, sizeof b, "%04x:%04x", v, p);
  return b;
}

process::ProcessOptions with_quirks(const DeviceOptions& d, uint16_t vendor, uint16_t product, bool reports_proximity) {
  process::ProcessOptions o = d.processing;
  if (const tablets::Tablet* t = known_tablets().find(vendor, product)) {
    if (t->quirks.stuck_tip_timeout_us) o.stuck_tip_timeout_us = t->quirks.stuck_tip_timeout_us;
    if (t->quirks.proximity_timeout_us) o.proximity_timeout_us = t->quirks.proximity_timeout_us;
    o.filters.merge(t->quirks.filters);
  }
  // A tablet that never says the pen left: end proximity on silence.
  if (!reports_proximity && o.proximity_timeout_us == 0) o.proximity_timeout_us = 500000;
  if (d.stuck_tip_timeout_us) o.stuck_tip_timeout_us = *d.stuck_tip_timeout_us;
  if (d.proximity_timeout_us) o.proximity_timeout_us = *d.proximity_timeout_us;
  return o;
}

std::unique_ptr<PenSource> open_evdev(const std::string& path, const DeviceOptions& o, std::string& error) {
  evdev::EvdevOptions eo;
  eo.grab = o.grab;
  eo.quirks_for = [](const evdev::DeviceDescription& d) {
    evdev::TabletQuirks q;
    if (const tablets::Tablet* t = known_tablets().find(d.vendor, d.product)) q.tilt_reported_range = t->quirks.tilt_reported_range;
    return q;
  };
  auto s = evdev::open_evdev_source(path, eo, error);
  if (!s) return nullptr;
  // Which device was opened decides the quirks: look it up again by its description.
  uint16_t vendor = 0, product = 0;
  bool prox = true;
  std::string e;
  for (const auto& c : evdev::find_evdev_tablets(eo, e)) {
    if (c.description.name != s->info().name) continue;
    vendor = c.description.vendor;
    product = c.description.product;
    prox = evdev::TabletState(c.description).reports_proximity();
    break;
  }
  return process::make_processed_source(std::move(s), with_quirks(o, vendor, product, prox));
}

std::unique_ptr<PenSource> open_hidapi(uint16_t v, uint16_t p, const DeviceOptions& o, std::string& error) {
  auto s = hidapi::open_source(v, p, error);
  if (!s) return nullptr;
  return process::make_processed_source(std::move(s), with_quirks(o, v, p, true));
}

std::unique_ptr<PenSource> open_libusb(uint16_t v, uint16_t p, const DeviceOptions& o, std::string& error) {
  libusb::Options lo;
  lo.detach_kernel_driver = o.detach_kernel_driver;
  lo.tablets = &known_tablets();
  auto s = libusb::open_source(v, p, lo, error);
  if (!s) return nullptr;
  return process::make_processed_source(std::move(s), with_quirks(o, v, p, true));
}

// Tries evdev, then hidapi, then libusb (known tablets only).
std::unique_ptr<PenSource> try_all(const DeviceOptions& o, std::string& error) {
  std::string e1, e2, e3;
  if (auto s = open_evdev("", o, e1)) return s;
  if (auto s = open_hidapi(0, 0, o, e2)) return s;
  if (auto s = open_libusb(0, 0, o, e3)) return s;
  error = "no pen tablet found (" + e1 + "; " + e2 + "; " + e3 + ")";
  return nullptr;
}

// "auto" with no tablet plugged in yet: a kiosk that boots before the tablet is connected
// waits for it instead of failing.
class AutoSource final : public PenSource {
 public:
  AutoSource(const DeviceOptions& o, std::string first_error) : options_(o), error_(std::move(first_error)) {}
  const PenDeviceInfo& info() const override { return inner_ ? inner_->info() : info_; }
  const std::string& error() const override { return inner_ ? inner_->error() : error_; }
  int poll_fd() const override { return inner_ ? inner_->poll_fd() : -1; }
  PenFilters filters() const override { return inner_ ? inner_->filters() : PenFilters{}; }
  SourceState read(std::vector<PenSample>& out, int64_t now_us) override {
    if (inner_) return inner_->read(out, now_us);
    if (now_us < next_try_us_) return SourceState::disconnected;
    next_try_us_ = now_us + 1000000;
    std::string e;
    inner_ = try_all(options_, e);
    if (!inner_) {
      error_ = e;
      return SourceState::disconnected;
    }
    return inner_->read(out, now_us);
  }

 private:
  DeviceOptions options_;
  std::unique_ptr<PenSource> inner_;
  PenDeviceInfo info_;
  std::string error_;
  int64_t next_try_us_ = 0;
};

}  // namespace

const tablets::Database& known_tablets() {
  static tablets::Database db;
  static std::once_flag once;
  std::call_once(once, [] {
    std::string e;
    if (!db.load_directory(tablets::default_directory(), e)) std::cerr << "furrow: tablets: " << e << std::endl;
  });
  return db;
}

bool parse_source_spec(const std::string& text, SourceSpec& out, std::string& error) {
  if (text.empty()) {
    error = std::string("empty pen source (expected ") + source_spec_help + ")";
    return false;
  }
  SourceSpec spec;
  spec.text = text;
  const size_t colon = text.find(':');
  const bool has_arg = colon != std::string::npos;
  const std::string_view name = std::string_view(text).substr(0, colon);
  const std::string_view arg = has_arg ? std::string_view(text).substr(colon + 1) : std::string_view();
  const auto refuse = [&](const std::string& expected) {
    error = printable(text) + ": " + expected;
    return false;
  };
  if (name == "evdev") {
    if (has_arg && arg.empty()) return refuse("expected evdev or evdev:PATH (e.g. evdev:/dev/input/event5)");
    spec.kind = SourceKind::evdev;
    spec.path = std::string(arg);
  } else if (name == "hidapi" || name == "libusb") {
    if (has_arg && !parse_usb_id(arg, spec.vendor, spec.product))
      return refuse("expected " + std::string(name) + " or " + std::string(name) +
                    ":VID:PID with hexadecimal USB ids (e.g. " + std::string(name) + ":056a:0374)");
    spec.kind = name == "hidapi" ? SourceKind::hidapi : SourceKind::libusb;
  } else if (name == "auto") {
    if (has_arg) return refuse("'auto' takes no argument");
    spec.kind = SourceKind::automatic;
  } else if (name == "replay" && has_arg) {
    if (arg.empty()) return refuse("expected replay:FILE");
    spec.kind = SourceKind::replay;
    spec.path = std::string(arg);
  } else if (has_arg && looks_like_scheme(name) && access(text.c_str(), F_OK) != 0) {
    // "bluetooth:..." is an unknown source, unless a file of exactly that name exists.
    return refuse("unknown pen source '" + printable(name) + "' (expected " + source_spec_help + ")");
  } else {
    // A bare "replay" with no colon is more likely a file of that name than a spec.
    spec.kind = SourceKind::replay;
    spec.path = text;
  }
  out = std::move(spec);
  return true;
}

std::unique_ptr<PenSource> open_source(const SourceSpec& spec, const DeviceOptions& o, const ReplayOptions& replay,
                                       std::string& error) {
  switch (spec.kind) {
    case SourceKind::replay: {
      // evemu, hid-recorder and libinput record files replay too, told by content; .fpen files
      // are read as they play.
      if (!is_foreign_recording(spec.path)) return open_replay_file(spec.path, replay, error);
      Recording recording;
      if (!load_foreign_recording(spec.path, recording, error)) return nullptr;
      return make_replay_source(std::move(recording), replay);
    }
    case SourceKind::evdev: return open_evdev(spec.path, o, error);
    case SourceKind::hidapi: return open_hidapi(spec.vendor, spec.product, o, error);
    case SourceKind::libusb: return open_libusb(spec.vendor, spec.product, o, error);
    case SourceKind::automatic: {
      std::string e;
      if (auto s = try_all(o, e)) return s;
      return std::make_unique<AutoSource>(o, e);
    }
  }
  error = printable(spec.text) + ": unknown pen source";
  return nullptr;
}

std::unique_ptr<PenSource> open_source(const std::string& text, const DeviceOptions& device, const ReplayOptions& replay,
                                       std::string& error) {
  SourceSpec spec;
  if (!parse_source_spec(text, spec, error)) return nullptr;
  return open_source(spec, device, replay, error);
}

std::vector<Device> list_devices(std::vector<std::string>& problems) {
  std::vector<Device> out;
  std::string e;
  if (!evdev::evdev_available()) problems.push_back("evdev: not built (libevdev missing)");
  for (const auto& c : evdev::find_evdev_tablets(evdev::EvdevOptions{}, e)) {
    const PenDeviceInfo i = evdev::pen_device_info(c.description);
    out.push_back({"evdev", "evdev:" + c.path, c.description.name,
                   c.path + " " + usb_id(c.description.vendor, c.description.product) + " x 0.." + std::to_string(i.x.max) +
                       " y 0.." + std::to_string(i.y.max) + " pressure 0.." + std::to_string(i.pressure.max)});
  }
  if (!e.empty()) problems.push_back("evdev: " + e);
  e.clear();
  for (const auto& c : hidapi::find_tablets(0, 0, e))
    out.push_back({"hidapi", "hidapi:" + usb_id(c.vendor, c.product), c.name, c.path + " " + usb_id(c.vendor, c.product)});
  if (!e.empty()) problems.push_back("hidapi: " + e);
  e.clear();
  libusb::Options lo;
  lo.tablets = &known_tablets();
  for (const auto& c : libusb::find_tablets(0, 0, lo, e))
    out.push_back({"libusb", "libusb:" + usb_id(c.vendor, c.product), c.name,
                   "bus " + std::to_string(c.bus) + " device " + std::to_string(c.address) + " " + usb_id(c.vendor, c.product)});
  if (!e.empty()) problems.push_back("libusb: " + e);
  return out;
}

bool is_foreign_recording(const std::string& path) {
  // Only the start of a regular file is looked at (a FIFO or device is not waited on); a line
  // cut at the end of the sample would only hide the last line from the sniffer.
  std::string head, error;
  return files::read_head(path, 64 * 1024, head, error) && import::detect_format(head) != import::Format::unknown;
}

bool load_foreign_recording(const std::string& path, Recording& out, std::string& error, std::vector<std::string>* notes) {
  import::ImportOptions o;
  o.tablets = &known_tablets();
  import::Imported im;
  if (!import::import_file(path, o, im, error)) return false;
  out = std::move(im.recording);
  if (notes) notes->insert(notes->end(), im.notes.begin(), im.notes.end());
  return true;
}

}  // namespace furrow::hal::input
