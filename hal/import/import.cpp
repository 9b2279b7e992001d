#include "hal/import/import.hpp"

#include "files/files.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "hal/hid/hid.hpp"
#include "hal/import/detail.hpp"

namespace furrow::hal::import {

using text::Lines;
using text::parse_int;
using text::trim;
using text::words;

namespace {

std::string quote(std::string_view line) {
  std::string s(line.substr(0, 40));
  for (char& c : s)
    if (uint8_t(c) < 0x20) c = ' ';
  return "'" + s + (line.size() > 40 ? "...'" : "'");
}

std::string at_line(int line, const std::string& what) { return std::to_string(line) + ": " + what; }

// Removes a trailing "# comment" (EVEMU 1.1 allows them at the end of any line).
std::string_view strip_comment(std::string_view line) {
  const size_t hash = line.find('#');
  return trim(hash == std::string_view::npos ? line : line.substr(0, hash));
}

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

// The "# EVEMU 1.2" comment header: the device as evemu-record describes it in prose.
class EvemuHeader {
 public:
  void line(std::string_view comment) {
    std::string_view c = trim(comment);
    if (starts_with(c, "Input device name:")) {
      std::string_view n = trim(c.substr(18));
      if (n.size() >= 2 && n.front() == '"' && n.back() == '"') n = n.substr(1, n.size() - 2);
      d.name = std::string(n);
      has_name = true;
    } else if (starts_with(c, "Input device ID:")) {
      const auto w = words(c.substr(16));
      for (size_t i = 0; i + 1 < w.size(); i += 2) {
        uint16_t v = 0;
        if (!parse_int(w[i + 1], v, 16)) continue;
        if (w[i] == "bus") d.bustype = v;
        else if (w[i] == "vendor") d.vendor = v;
        else if (w[i] == "product") d.product = v;
        else if (w[i] == "version") d.version = v;
      }
    } else if (starts_with(c, "Event type ")) {
      const auto w = words(c);
      unsigned t = 0;
      if (w.size() >= 3 && parse_int(w[2], t) && t < EV_CNT) {
        type = int(t);
        d.types.set(t);
      }
      code = -1;
    } else if (starts_with(c, "Event code ")) {
      const auto w = words(c);
      unsigned k = 0;
      code = -1;
      if (w.size() >= 3 && parse_int(w[2], k)) {
        if (type == EV_KEY && k < KEY_CNT) d.keys.set(k), code = int(k);
        if (type == EV_ABS && k < ABS_CNT) d.abs.set(k), code = int(k);
      }
    } else if (starts_with(c, "Properties:")) {
      type = -1;
      code = -1;
    } else if (starts_with(c, "Property")) {
      const auto w = words(c);
      unsigned p = 0;
      if (w.size() >= 3 && parse_int(w[2], p) && p < INPUT_PROP_CNT) d.props.set(p);
    } else if (type == EV_ABS && code >= 0) {
      const auto w = words(c);
      int32_t v = 0;
      if (w.size() == 2 && parse_int(w[1], v)) {
        evdev::AbsInfo& a = d.absinfo[size_t(code)];
        if (w[0] == "Value") a.value = v;
        else if (w[0] == "Min") a.minimum = v;
        else if (w[0] == "Max") a.maximum = v;
        else if (w[0] == "Fuzz") a.fuzz = v;
        else if (w[0] == "Flat") a.flat = v;
        else if (w[0] == "Resolution") a.resolution = v;
      }
    }
  }
  evdev::DeviceDescription d;
  bool has_name = false;

 private:
  int type = -1, code = -1;
};

struct EvemuContent {
  evdev::DeviceDescription lines;  // from N:/I:/P:/B:/A:
  bool has_lines = false;
  EvemuHeader header;
  std::vector<evdev::InputEvent> events;
  std::vector<int> event_lines;
};

bool set_bits_from_bytes(std::span<const std::string_view> hex, size_t first_byte, auto&& set_bit) {
  for (size_t i = 0; i < hex.size(); ++i) {
    uint8_t byte = 0;
    if (!parse_int(hex[i], byte, 16)) return false;
    for (int b = 0; b < 8; ++b)
      if (byte & (1u << b)) set_bit((first_byte + i) * 8 + size_t(b));
  }
  return true;
}

bool parse_evemu(std::string_view text, EvemuContent& c, std::string& error) {
  Lines lines(text);
  std::string_view raw;
  size_t bytes_seen[EV_CNT] = {};
  size_t prop_bytes = 0;
  while (lines.next(raw)) {
    const int n = lines.number();
    if (raw.size() > max_import_line) return error = at_line(n, "line too long"), false;
    const std::string_view t = trim(raw);
    if (t.empty()) continue;
    if (t.front() == '#') {
      c.header.line(t.substr(1));
      continue;
    }
    if (t.size() < 2 || t[1] != ':') return error = at_line(n, "not an evemu line: " + quote(t)), false;
    const char kind = t[0];
    const std::string_view body = strip_comment(t.substr(2));
    const auto w = words(body);
    switch (kind) {
      case 'N':
        c.lines.name = std::string(body);
        c.has_lines = true;
        break;
      case 'I': {
        if (w.size() != 4 || !parse_int(w[0], c.lines.bustype, 16) || !parse_int(w[1], c.lines.vendor, 16) ||
            !parse_int(w[2], c.lines.product, 16) || !parse_int(w[3], c.lines.version, 16))
          return error = at_line(n, "I: needs bus vendor product version in hex"), false;
        c.has_lines = true;
        break;
      }
      case 'P':
        if (!set_bits_from_bytes(w, prop_bytes, [&](size_t bit) {
              if (bit < INPUT_PROP_CNT) c.lines.props.set(bit);
            }))
          return error = at_line(n, "P: needs hex bytes"), false;
        prop_bytes += w.size();
        c.has_lines = true;
        break;
      case 'B': {
        unsigned type = 0;
        if (w.empty() || !parse_int(w[0], type, 16) || type >= EV_CNT)
          return error = at_line(n, "B: needs an event type and hex bytes"), false;
        const std::span<const std::string_view> bytes(w.data() + 1, w.size() - 1);
        const bool ok = set_bits_from_bytes(bytes, bytes_seen[type], [&](size_t bit) {
          if (type == EV_SYN && bit < EV_CNT) c.lines.types.set(bit);
          if (type == EV_KEY && bit < KEY_CNT) c.lines.keys.set(bit);
          if (type == EV_ABS && bit < ABS_CNT) c.lines.abs.set(bit);
        });
        if (!ok) return error = at_line(n, "B: needs hex bytes"), false;
        bytes_seen[type] += bytes.size();
        c.has_lines = true;
        break;
      }
      case 'A': {
        unsigned code = 0;
        evdev::AbsInfo a;
        if ((w.size() != 5 && w.size() != 6) || !parse_int(w[0], code, 16) || code >= ABS_CNT ||
            !parse_int(w[1], a.minimum) || !parse_int(w[2], a.maximum) || !parse_int(w[3], a.fuzz) ||
            !parse_int(w[4], a.flat) || (w.size() == 6 && !parse_int(w[5], a.resolution)))
          return error = at_line(n, "A: needs code min max fuzz flat [resolution]"), false;
        if (a.minimum > a.maximum) return error = at_line(n, "A: the axis's minimum is above its maximum"), false;
        c.lines.abs.set(code);
        c.lines.types.set(EV_ABS);
        c.lines.absinfo[code] = a;
        c.has_lines = true;
        break;
      }
      case 'L': case 'S':
        break;  // LED and switch states: nothing a pen needs
      case 'E': {
        evdev::InputEvent e;
        if (w.size() != 4 || !text::parse_time_us(w[0], e.t_us) || !parse_int(w[1], e.type, 16) ||
            !parse_int(w[2], e.code, 16) || !parse_int(w[3], e.value))
          return error = at_line(n, "E: needs SEC.USEC TYPE CODE VALUE"), false;
        c.events.push_back(e);
        c.event_lines.push_back(n);
        break;
      }
      default:
        return error = at_line(n, "not an evemu line: " + quote(t)), false;
    }
  }
  return true;
}

// The description an evemu file carries: its N:/B:/A: lines, completed by the comment header
// (which alone has the axes' current values), or the header alone.
bool evemu_description(const EvemuContent& c, evdev::DeviceDescription& d) {
  if (c.has_lines) {
    d = c.lines;
    for (unsigned code = 0; code < ABS_CNT; ++code)
      if (c.header.d.abs.test(code)) d.absinfo[code].value = c.header.d.absinfo[code].value;
    if (d.name.empty()) d.name = c.header.d.name;
    return true;
  }
  if (c.header.has_name && (c.header.d.abs.any() || c.header.d.keys.any())) {
    d = c.header.d;
    return true;
  }
  return false;
}

}  // namespace

bool detail::run_evdev_frames(const evdev::DeviceDescription& d, std::span<const evdev::InputEvent> events,
                              Imported& out, std::string& error, const tablets::Database* tablets) {
  if (!evdev::is_pen_tablet(d)) {
    error = "the device \"" + d.name + "\" is not a pen tablet (no ABS_X/ABS_Y with BTN_TOOL_PEN or BTN_STYLUS)";
    return false;
  }
  out.recording.info = evdev::pen_device_info(d);
  out.recording.samples.clear();
  evdev::TabletQuirks quirks;
  if (const tablets::Tablet* t = tablets ? tablets->find(d.vendor, d.product) : nullptr) {
    quirks.tilt_reported_range = t->quirks.tilt_reported_range;
    out.notes.push_back("known tablet \"" + t->name + "\" (" + t->file + ")");
  }
  evdev::TabletState state(d, quirks);
  const int64_t t0 = events.empty() ? 0 : events.front().t_us;
  PenSample s;
  for (evdev::InputEvent e : events) {
    e.t_us -= t0;
    if (e.type == EV_SYN && e.code == SYN_REPORT) ++out.frames;
    if (state.feed(e, s)) out.recording.samples.push_back(s);
  }
  out.dropped_frames = state.dropped_frames();
  if (!state.reports_proximity()) out.notes.push_back("the tablet reports no tool keys: proximity is assumed while events come");
  return true;
}

namespace {

// --- hid-recorder ---------------------------------------------------------------------------

struct HidDevice {
  int index = 0;
  std::vector<uint8_t> descriptor;
  bool has_descriptor = false;
  int descriptor_line = 0;
  std::string name;
  uint16_t bus = 0, vendor = 0, product = 0;
  struct Report {
    int64_t t_us;
    std::vector<uint8_t> bytes;
  };
  std::vector<Report> reports;
};

bool parse_hex_bytes(std::span<const std::string_view> w, std::vector<uint8_t>& out) {
  out.clear();
  out.reserve(w.size());
  for (std::string_view h : w) {
    uint8_t b = 0;
    if (h.size() > 2 || !parse_int(h, b, 16)) return false;
    out.push_back(b);
  }
  return true;
}

}  // namespace

Format detect_format(std::string_view text) {
  Lines lines(text);
  std::string_view raw;
  bool evemu_lines = false, evemu_events = false, hid_events = false;
  for (int i = 0; i < 4000 && lines.next(raw); ++i) {
    const std::string_view t = trim(raw);
    if (t.empty()) continue;
    if (starts_with(t, "# EVEMU")) return Format::evemu;  // refined below by the caller's parse
    if (starts_with(t, "# libinput record")) return Format::libinput_record;
    if (t.front() == '#') continue;
    if (starts_with(t, "version:") || starts_with(t, "ndevices:")) return Format::libinput_record;
    if (starts_with(t, "R:")) return Format::hid_recorder;
    if (starts_with(t, "B:") || starts_with(t, "A:")) evemu_lines = true;
    if (starts_with(t, "E:")) {
      const auto w = words(strip_comment(t.substr(2)));
      // evemu: TIME TYPE CODE VALUE, type and code as 4 hex digits; hid-recorder: TIME LEN BYTES...
      if (w.size() == 4 && w[1].size() == 4 && w[2].size() == 4) evemu_events = true;
      else hid_events = true;
      break;
    }
  }
  if (evemu_events) return Format::evemu;
  if (hid_events) return Format::hid_recorder;
  if (evemu_lines) return Format::evemu_description;
  return Format::unknown;
}

const char* format_name(Format f) {
  switch (f) {
    case Format::evemu: return "evemu";
    case Format::evemu_description: return "evemu device description";
    case Format::hid_recorder: return "hid-recorder";
    case Format::libinput_record: return "libinput record";
    default: return "unknown";
  }
}

bool parse_evemu_description(std::string_view text, evdev::DeviceDescription& out, std::string& error) {
  EvemuContent c;
  if (!parse_evemu(text, c, error)) return false;
  if (!evemu_description(c, out)) return error = "no device description (N:/B:/A: lines or an EVEMU comment header)", false;
  return true;
}

bool parse_evemu_events(std::string_view text, std::vector<evdev::InputEvent>& out, std::string& error) {
  EvemuContent c;
  if (!parse_evemu(text, c, error)) return false;
  out = std::move(c.events);
  return true;
}

bool import_evemu(std::string_view text, std::string_view description, Imported& out, std::string& error,
                  const ImportOptions& options) {
  out = Imported{};
  out.format = Format::evemu;
  EvemuContent c;
  if (!parse_evemu(text, c, error)) return false;
  evdev::DeviceDescription d;
  if (!description.empty()) {
    std::string e;
    if (!parse_evemu_description(description, d, e)) return error = "device description: " + e, false;
  } else if (!evemu_description(c, d)) {
    error = "no device description in the file (N:/B:/A: lines or an EVEMU comment header); give its .desc file";
    return false;
  }
  if (c.events.empty()) out.format = Format::evemu_description;
  return detail::run_evdev_frames(d, c.events, out, error, options.tablets);
}

bool import_hid_recorder(std::string_view text, Imported& out, std::string& error, const ImportOptions& options) {
  out = Imported{};
  out.format = Format::hid_recorder;
  std::vector<HidDevice> devices;
  auto device = [&](int index) -> HidDevice& {
    for (HidDevice& d : devices)
      if (d.index == index) return d;
    devices.push_back(HidDevice{});
    devices.back().index = index;
    return devices.back();
  };
  int current = 0;
  Lines lines(text);
  std::string_view raw;
  while (lines.next(raw)) {
    const int n = lines.number();
    if (raw.size() > max_import_line) return error = at_line(n, "line too long"), false;
    const std::string_view t = trim(raw);
    if (t.empty() || t.front() == '#') continue;
    if (t.size() < 2 || t[1] != ':') return error = at_line(n, "not a hid-recorder line: " + quote(t)), false;
    const std::string_view body = trim(t.substr(2));
    const auto w = words(body);
    switch (t[0]) {
      case 'D':
        if (w.size() != 1 || !parse_int(w[0], current) || current < 0 || current > 1000)
          return error = at_line(n, "D: needs a device index"), false;
        break;
      case 'R': {
        HidDevice& d = device(current);
        size_t len = 0;
        if (w.empty() || !parse_int(w[0], len)) return error = at_line(n, "R: needs a length and hex bytes"), false;
        if (!parse_hex_bytes(std::span(w).subspan(1), d.descriptor))
          return error = at_line(n, "R: needs hex bytes"), false;
        if (d.descriptor.size() != len)
          return error = at_line(n, "R: says " + std::to_string(len) + " bytes but has " +
                                        std::to_string(d.descriptor.size())),
                 false;
        d.has_descriptor = true;
        d.descriptor_line = n;
        break;
      }
      case 'N':
        device(current).name = std::string(body);
        break;
      case 'P':
        break;  // physical path
      case 'I': {
        HidDevice& d = device(current);
        if (w.size() != 3 || !parse_int(w[0], d.bus, 16) || !parse_int(w[1], d.vendor, 16) ||
            !parse_int(w[2], d.product, 16))
          return error = at_line(n, "I: needs bus vendor product in hex"), false;
        break;
      }
      case 'E': {
        HidDevice& d = device(current);
        HidDevice::Report r;
        size_t len = 0;
        if (w.size() < 2 || !text::parse_time_us(w[0], r.t_us) || !parse_int(w[1], len))
          return error = at_line(n, "E: needs SEC.USEC LENGTH BYTES"), false;
        if (!parse_hex_bytes(std::span(w).subspan(2), r.bytes)) return error = at_line(n, "E: needs hex bytes"), false;
        if (r.bytes.size() != len)
          return error = at_line(n, "E: says " + std::to_string(len) + " bytes but has " + std::to_string(r.bytes.size())),
                 false;
        d.reports.push_back(std::move(r));
        break;
      }
      default:
        return error = at_line(n, "not a hid-recorder line: " + quote(t)), false;
    }
  }
  if (devices.empty() || std::none_of(devices.begin(), devices.end(), [](const HidDevice& d) { return d.has_descriptor; }))
    return error = "no report descriptor (R: line)", false;
  // The first device whose descriptor has a pen (else the first with tablet controls);
  // hid-recorder can record several at once.
  const HidDevice* chosen = nullptr;
  hid::TabletReports reports;
  std::string mode_note;
  for (const HidDevice& d : devices) {
    if (!d.has_descriptor) continue;
    std::vector<uint32_t> ids(256, 0);
    for (const HidDevice::Report& r : d.reports)
      if (!r.bytes.empty()) ++ids[r.bytes[0]];
    hid::TabletReports rd;
    std::string e, note;
    if (!detail::recorded_tablet_reports(d.descriptor, d.vendor, d.product, ids, options, rd, note, e))
      return error = at_line(d.descriptor_line, e), false;
    if (rd.pens.empty() && (rd.pads.empty() || chosen)) continue;
    chosen = &d;
    reports = std::move(rd);
    mode_note = note;
    if (!reports.pens.empty()) break;
  }
  if (!chosen)
    return error = "the report descriptor has no pen field (no X and Y in a pen or stylus collection) and no tablet controls",
           false;
  const HidDevice& d = *chosen;
  std::string name = d.name;
  if (name.empty()) {
    char id[16];
    std::snprintf(id, sizeof id, "%04x:%04x", d.vendor, d.product);
    name = std::string("HID ") + id;
  }
  const size_t pen_reports = reports.pens.size();
  hid::PenDecoder decoder;
  std::string e;
  if (!decoder.init(std::move(reports), name, e)) return error = at_line(d.descriptor_line, e), false;
  const int64_t t0 = d.reports.empty() ? 0 : d.reports.front().t_us;
  int report_with_ranges = -1;
  for (const HidDevice::Report& r : d.reports) {
    PenSample s;
    if (decoder.decode(r.bytes, r.t_us - t0, s)) {
      // The axis ranges are those of the report the tablet sends (the mode it was recorded in).
      if (report_with_ranges < 0)
        if (const hid::PenReportLayout* l = decoder.ranges_from(r.bytes)) report_with_ranges = l->report_id;
      ++out.frames;
      out.recording.samples.push_back(s);
    }
    decoder.take_pad_events(out.recording.pad_events);
  }
  out.recording.info = decoder.info();
  if (!mode_note.empty()) out.notes.push_back(mode_note);
  if (pen_reports > 1 && report_with_ranges >= 0)
    out.notes.push_back("the descriptor has " + std::to_string(pen_reports) + " pen reports; axis ranges are those of report " +
                        std::to_string(report_with_ranges));
  if (devices.size() > 1) out.notes.push_back("read device " + std::to_string(d.index) + " of the recording");
  return true;
}

namespace {

bool import_by_format(std::string_view text, std::string_view description, Imported& out, std::string& error,
                      const ImportOptions& options) {
  switch (detect_format(text)) {
    case Format::evemu:
    case Format::evemu_description:
      return import_evemu(text, description, out, error, options);
    case Format::hid_recorder:
      return import_hid_recorder(text, out, error, options);
    case Format::libinput_record:
      return import_libinput_record(text, out, error, options);
    default:
      error = "not an evemu, hid-recorder or libinput record file";
      return false;
  }
}

}  // namespace

// Whatever the format, a device whose axes cannot hold a sample is refused here, so the input
// is blamed and not the file it would have been written to.
bool import_text(std::string_view text, std::string_view description, Imported& out, std::string& error,
                 const ImportOptions& options) {
  if (!import_by_format(text, description, out, error, options)) return false;
  if (const std::string problem = device_axes_problem(out.recording.info); !problem.empty()) {
    error = "the device has an " + problem;
    return false;
  }
  return true;
}

namespace {

// Every file an import names (the recording, its --desc) goes through the one checked reader.
bool read_whole(const std::string& path, size_t limit, std::string& out, std::string& error) {
  if (!files::read_file(path, limit, out, error)) return false;
  if (out.find('\0') != std::string::npos) return error = files::printable(path) + ": binary data, not a text recording", false;
  return true;
}

// "Wacom_Intuos4_6x9.stylus-tap.events" goes with "Wacom_Intuos4_6x9_Pen.desc": the only .desc
// beside it whose name starts with the events file's stem (or is a prefix of it).
std::string find_description(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  std::string stem = p.filename().string();
  stem = stem.substr(0, stem.find('.'));
  if (stem.empty()) return {};
  std::error_code ec;
  std::string found;
  int matches = 0;
  for (const auto& e : fs::directory_iterator(p.parent_path().empty() ? fs::path(".") : p.parent_path(), ec)) {
    if (e.path().extension() != ".desc") continue;
    const std::string d = e.path().stem().string();
    if (starts_with(d, stem) || starts_with(stem, d)) {
      found = e.path().string();
      ++matches;
    }
  }
  return matches == 1 ? found : std::string{};
}

// A tablet's string descriptors and facts for a hid-recorder file: the files options name, else
// DIGImend's probe.txt and tablet.yml beside the recording, when there.
bool load_tablet_files(const std::string& path, ImportOptions& o, std::vector<std::string>& notes, std::string& error) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(path).parent_path();
  std::error_code ec;
  std::string strings = o.strings_path, facts = o.facts_path;
  if (strings.empty() && !o.string_descriptors && fs::exists(dir / "probe.txt", ec)) strings = (dir / "probe.txt").string();
  if (facts.empty() && !o.facts && fs::exists(dir / "tablet.yml", ec)) facts = (dir / "tablet.yml").string();
  std::string text;
  if (!strings.empty()) {
    if (!read_whole(strings, max_tablet_facts_bytes, text, error)) return false;
    o.string_descriptors = tablets::parse_string_descriptors(text);
    notes.push_back("string descriptors read from " + strings);
  }
  if (!facts.empty()) {
    std::map<std::string, int64_t> f;
    if (!read_whole(facts, max_tablet_facts_bytes, text, error)) return false;
    if (!parse_tablet_facts(text, f, error)) return error = facts + ":" + error, false;
    o.facts = std::move(f);
    notes.push_back("tablet facts read from " + facts);
  }
  return true;
}

}  // namespace

bool import_file(const std::string& path, const ImportOptions& given, Imported& out, std::string& error) {
  // What the file is decides how much of it may be read: known before anything is allocated.
  std::string head;
  if (!files::read_head(path, 64 * 1024, head, error)) return false;
  const Format f = detect_format(head);
  if (f == Format::unknown) return error = path + ": not an evemu, hid-recorder or libinput record file", false;
  std::string text;
  const size_t limit = f == Format::libinput_record ? max_libinput_record_bytes : max_import_bytes;
  if (!read_whole(path, limit, text, error)) {
    if (f == Format::libinput_record && error.find("too large") != std::string::npos)
      error += ": a libinput record is read whole, about 30 bytes of memory per byte; record shorter sessions";
    return false;
  }
  ImportOptions options = given;
  std::vector<std::string> file_notes;
  if (f == Format::hid_recorder && options.tablets && !load_tablet_files(path, options, file_notes, error)) return false;
  std::string description;
  std::string description_path = options.description_path;
  if (f == Format::evemu && description_path.empty()) {
    EvemuContent c;
    std::string e;
    evdev::DeviceDescription d;
    if (parse_evemu(text, c, e) && !evemu_description(c, d)) description_path = find_description(path);
  }
  if (!description_path.empty() && (f == Format::evemu || f == Format::evemu_description)) {
    if (!read_whole(description_path, max_import_bytes, description, error)) return false;
  }
  std::string e;
  if (!import_text(text, description, out, e, options)) {
    error = path + ":" + e;
    if (e.empty() || !(e[0] >= '0' && e[0] <= '9')) error = path + ": " + e;
    return false;
  }
  if (!description.empty()) out.notes.insert(out.notes.begin(), "device description read from " + description_path);
  out.notes.insert(out.notes.begin(), file_notes.begin(), file_notes.end());
  return true;
}

std::string format_evemu(const Recording& r) {
  std::ostringstream o;
  const PenDeviceInfo& i = r.info;
  o << "# EVEMU 1.3\n";
  o << "# Input device name: \"" << i.name << "\"\n";
  o << "N: " << (i.name.empty() ? std::string("Furrow pen") : i.name) << "\n";
  o << "I: 0003 0000 0000 0000\n";
  o << "P: 00 00 00 00 00 00 00 00\n";
  // Types: SYN, KEY, ABS. Keys: BTN_TOOL_PEN 0x140, RUBBER 0x141, TOUCH 0x14a, STYLUS 0x14b,
  // STYLUS2 0x14c, STYLUS3 0x149 — bytes 40 and 41 of the key bitmask.
  o << "B: 00 0b 00 00 00 00 00 00 00\n";
  for (int line = 0; line < 12; ++line) {
    o << "B: 01";
    for (int b = 0; b < 8; ++b) {
      const int byte = line * 8 + b;
      int v = 0;
      if (byte == 40) v = 0x03;
      if (byte == 41) v = 0x1e;
      char h[4];
      std::snprintf(h, sizeof h, " %02x", v);
      o << h;
    }
    o << "\n";
  }
  // ABS_X 0, ABS_Y 1, ABS_PRESSURE 0x18, ABS_TILT_X 0x1a, ABS_TILT_Y 0x1b.
  o << "B: 03 03 00 00 0d 00 00 00 00\n";
  auto abs = [&](const char* code, const AxisRange& a, int resolution) {
    o << "A: " << code << " " << a.min << " " << a.max << " 0 0 " << resolution << "\n";
  };
  abs("00", i.x, i.x.resolution);
  abs("01", i.y, i.y.resolution);
  abs("18", i.pressure, 0);
  abs("1a", i.tilt_x, int(std::lround(i.tilt_x.resolution * 180.0 / 3.14159265358979323846)));
  abs("1b", i.tilt_y, int(std::lround(i.tilt_y.resolution * 180.0 / 3.14159265358979323846)));
  PenSample prev;
  bool first = true;
  char line[96];
  for (const PenSample& s : r.samples) {
    const int64_t sec = s.t_us / 1000000, usec = s.t_us % 1000000;
    auto ev = [&](int type, int code, int value) {
      std::snprintf(line, sizeof line, "E: %lld.%06lld %04x %04x %d\n", (long long)sec, (long long)usec, type, code, value);
      o << line;
    };
    // X and Y in every frame, so that a frame repeating the previous state still carries pen state.
    ev(EV_ABS, ABS_X, s.x);
    ev(EV_ABS, ABS_Y, s.y);
    if (first || s.pressure != prev.pressure) ev(EV_ABS, ABS_PRESSURE, s.pressure);
    if (first || s.tilt_x != prev.tilt_x) ev(EV_ABS, ABS_TILT_X, s.tilt_x);
    if (first || s.tilt_y != prev.tilt_y) ev(EV_ABS, ABS_TILT_Y, s.tilt_y);
    const bool pen = s.in_proximity && s.tool != PenTool::eraser;
    const bool rubber = s.in_proximity && s.tool == PenTool::eraser;
    const bool prev_pen = !first && prev.in_proximity && prev.tool != PenTool::eraser;
    const bool prev_rubber = !first && prev.in_proximity && prev.tool == PenTool::eraser;
    if (pen != prev_pen) ev(EV_KEY, BTN_TOOL_PEN, pen);
    if (rubber != prev_rubber) ev(EV_KEY, BTN_TOOL_RUBBER, rubber);
    if (first || s.tip_down != prev.tip_down) ev(EV_KEY, BTN_TOUCH, s.tip_down);
    const uint32_t changed = first ? 0x7u : (s.buttons ^ prev.buttons);
    if (changed & button_stylus) ev(EV_KEY, BTN_STYLUS, (s.buttons & button_stylus) != 0);
    if (changed & button_stylus2) ev(EV_KEY, BTN_STYLUS2, (s.buttons & button_stylus2) != 0);
    if (changed & button_stylus3) ev(EV_KEY, BTN_STYLUS3, (s.buttons & button_stylus3) != 0);
    ev(EV_SYN, SYN_REPORT, 0);
    prev = s;
    first = false;
  }
  return o.str();
}

}  // namespace furrow::hal::import
