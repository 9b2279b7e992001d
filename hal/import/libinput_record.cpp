// `libinput record` files, version 1: a YAML document whose devices each carry their evdev
// description (name, id, codes, absinfo, properties) and a list of event frames ("- evdev:" with
// one [sec, usec, type, code, value] per event; "- libinput:" entries are libinput's own
// interpretation and are skipped).
#include "hal/import/import.hpp"
#include "hal/import/detail.hpp"
#include "hal/import/yaml.hpp"

namespace furrow::hal::import {
namespace {

using yaml::Node;

std::string at(const Node& n, const std::string& what) { return std::to_string(n.line) + ": " + what; }

template <typename T>
bool as_int(const Node* n, T& out) {
  if (!n || !n->is_scalar()) return false;
  const std::string& s = n->scalar;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) return text::parse_int(std::string_view(s).substr(2), out, 16);
  return text::parse_int(std::string_view(s), out);
}

bool read_description(const Node& dev, evdev::DeviceDescription& d, std::string& error) {
  const Node* ev = dev.get("evdev");
  if (!ev || !ev->is_mapping()) return error = at(dev, "device without an evdev description"), false;
  if (const Node* name = ev->get("name"); name && name->is_scalar()) d.name = name->scalar;
  if (const Node* id = ev->get("id")) {
    if (!id->is_sequence() || id->items.size() != 4 || !as_int(&id->items[0], d.bustype) ||
        !as_int(&id->items[1], d.vendor) || !as_int(&id->items[2], d.product) || !as_int(&id->items[3], d.version))
      return error = at(*id, "id must be [bus, vendor, product, version]"), false;
  }
  if (const Node* codes = ev->get("codes")) {
    if (!codes->is_mapping()) return error = at(*codes, "codes must map event types to code lists"), false;
    for (size_t ci = 0; ci < codes->keys.size(); ++ci) {
      const std::string& k = codes->keys[ci];
      const Node& list = codes->values[ci];
      unsigned type = 0;
      if (!text::parse_int(std::string_view(k), type) || type >= EV_CNT || !list.is_sequence())
        return error = at(list, "codes: bad event type '" + k.substr(0, 20) + "'"), false;
      d.types.set(type);
      for (const Node& c : list.items) {
        unsigned code = 0;
        if (!as_int(&c, code)) return error = at(c, "codes: not a number"), false;
        if (type == EV_KEY && code < KEY_CNT) d.keys.set(code);
        if (type == EV_ABS && code < ABS_CNT) d.abs.set(code);
      }
    }
  }
  if (const Node* abs = ev->get("absinfo")) {
    if (!abs->is_mapping()) return error = at(*abs, "absinfo must map codes to [min, max, fuzz, flat, res]"), false;
    for (size_t ai = 0; ai < abs->keys.size(); ++ai) {
      const std::string& k = abs->keys[ai];
      const Node& v = abs->values[ai];
      unsigned code = 0;
      evdev::AbsInfo a;
      if (!text::parse_int(std::string_view(k), code) || code >= ABS_CNT || !v.is_sequence() || v.items.size() < 5 ||
          !as_int(&v.items[0], a.minimum) || !as_int(&v.items[1], a.maximum) || !as_int(&v.items[2], a.fuzz) ||
          !as_int(&v.items[3], a.flat) || !as_int(&v.items[4], a.resolution))
        return error = at(v, "absinfo entries are CODE: [min, max, fuzz, flat, resolution]"), false;
      if (a.minimum > a.maximum) return error = at(v, "absinfo: the axis's minimum is above its maximum"), false;
      d.abs.set(code);
      d.absinfo[code] = a;
    }
  }
  if (const Node* props = ev->get("properties"); props && props->is_sequence()) {
    for (const Node& p : props->items) {
      unsigned prop = 0;
      if (as_int(&p, prop) && prop < INPUT_PROP_CNT) d.props.set(prop);
    }
  }
  return true;
}

bool read_events(const Node& dev, std::vector<evdev::InputEvent>& events, std::string& error) {
  const Node* list = dev.get("events");
  if (!list || list->kind == Node::Kind::null) return true;
  if (!list->is_sequence()) return error = at(*list, "events must be a list"), false;
  for (const Node& entry : list->items) {
    if (!entry.is_mapping()) return error = at(entry, "an event entry must be 'evdev:' or 'libinput:'"), false;
    const Node* frame = entry.get("evdev");
    if (!frame) continue;  // libinput's interpretation, or hidraw data
    if (frame->kind == Node::Kind::null) continue;
    if (!frame->is_sequence()) return error = at(*frame, "evdev: must list events"), false;
    for (const Node& e : frame->items) {
      int64_t sec = 0, usec = 0;
      evdev::InputEvent ev;
      if (!e.is_sequence() || e.items.size() != 5 || !as_int(&e.items[0], sec) || !as_int(&e.items[1], usec) ||
          !as_int(&e.items[2], ev.type) || !as_int(&e.items[3], ev.code) || !as_int(&e.items[4], ev.value) || sec < 0 ||
          sec > (int64_t(1) << 40) || usec < 0 || usec > 999999)
        return error = at(e, "an evdev event is [sec, usec, type, code, value]"), false;
      ev.t_us = sec * 1000000 + usec;
      events.push_back(ev);
    }
  }
  return true;
}

}  // namespace

bool import_libinput_record(std::string_view text, Imported& out, std::string& error, const ImportOptions& options) {
  out = Imported{};
  out.format = Format::libinput_record;
  Node root;
  if (!yaml::parse(text, root, error)) return false;
  if (!root.is_mapping()) return error = "1: not a libinput record file (no top-level mapping)", false;
  const Node* version = root.get("version");
  int v = 0;
  if (!version || !as_int(version, v)) return error = "1: no 'version:' (not a libinput record file)", false;
  if (v != 1) return error = at(*version, "libinput record version " + std::to_string(v) + " (only 1 is known)"), false;
  const Node* devices = root.get("devices");
  if (!devices || !devices->is_sequence() || devices->items.empty())
    return error = at(devices ? *devices : root, "no devices"), false;
  // The first device that is a pen tablet: a recording may hold the pad or touch nodes too.
  std::string first_error;
  for (const Node& dev : devices->items) {
    if (!dev.is_mapping()) return error = at(dev, "a device must be a mapping"), false;
    evdev::DeviceDescription d;
    if (!read_description(dev, d, error)) return false;
    if (!evdev::is_pen_tablet(d)) continue;
    std::vector<evdev::InputEvent> events;
    if (!read_events(dev, events, error)) return false;
    if (!detail::run_evdev_frames(d, events, out, error, options.tablets)) return false;
    out.format = Format::libinput_record;
    if (devices->items.size() > 1) out.notes.push_back("read the first pen tablet among the recording's devices");
    return true;
  }
  return error = at(*devices, "no pen tablet among the recorded devices"), false;
}

}  // namespace furrow::hal::import
