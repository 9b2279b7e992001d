// Tablet (pad) controls: which input fields are frame buttons, dials, strips or keys, and the
// events their changes make.
#include <algorithm>
#include <array>

#include "hal/hid/hid.hpp"

namespace furrow::hal::hid {
namespace {

enum class PadKind { none, frame, keyboard, consumer };

// The innermost frame, keyboard or consumer collection around a field; none inside a pen, touch
// or mouse collection.
PadKind pad_kind(const ReportDescriptor& d, int collection) {
  PadKind kind = PadKind::none;
  for (int c = collection; c >= 0 && c < int(d.collections.size()); c = d.collections[size_t(c)].parent) {
    const uint32_t u = d.collections[size_t(c)].usage;
    if (u == usage_pointer || u == usage_mouse) return PadKind::none;
    if ((u >> 16) == page_digitizer && u != usage_tablet_function_keys) return PadKind::none;
    if (kind != PadKind::none) continue;
    if (u == usage_keypad || u == usage_tablet_function_keys) kind = PadKind::frame;
    else if (u == usage_keyboard) kind = PadKind::keyboard;
    else if (u == usage_consumer_control) kind = PadKind::consumer;
  }
  return kind;
}

bool is_strip(uint32_t u) {
  return u == usage_z || u == usage_rx || u == usage_ry || u == usage_rz || u == usage_slider;
}

// An array field's usages by index; empty when it names none (or absurdly many).
std::vector<uint32_t> array_usages(const Field& f) {
  if (f.usage_max >= f.usage_min && f.usage_max - f.usage_min < 4096 && (f.usage_min || f.usage_max)) {
    std::vector<uint32_t> u;
    for (uint32_t v = f.usage_min; v <= f.usage_max; ++v) u.push_back(v);
    return u;
  }
  return f.usages;
}

// The controls one field gives; `one_bit` counts a consumer collection's one-bit variables.
void pad_controls(const Field& f, PadKind kind, uint32_t& dials, uint32_t& strips, uint32_t& one_bit,
                  std::vector<PadField>& out) {
  if (f.bit_size == 0 || f.bit_size > max_pen_field_bits) return;
  if (!f.is_variable()) {
    PadField p;
    p.field = field_element(f, 0);
    p.count = f.count;
    p.usages = array_usages(f);
    if (!p.usages.empty() && f.count > 0) out.push_back(std::move(p));
    return;
  }
  for (uint32_t i = 0; i < f.count && i < f.usages.size(); ++i) {
    const uint32_t u = f.usages[i];
    PadField p;
    p.field = field_element(f, i);
    p.relative = f.is_relative();
    const uint16_t page = uint16_t(u >> 16);
    if (kind == PadKind::frame && page == page_button && (u & 0xffff) != 0) {
      p.number = u & 0xffff;
    } else if (kind == PadKind::frame && (u == usage_wheel || u == usage_dial) && f.is_relative()) {
      p.control = PadControl::dial;
      p.number = ++dials;
    } else if (kind == PadKind::frame && (u == usage_wheel || u == usage_dial || is_strip(u)) && !f.is_relative()) {
      p.control = PadControl::strip;
      p.number = ++strips;
    } else if (kind == PadKind::keyboard && page == page_keyboard) {
      p.control = PadControl::key;
      p.number = u;
    } else if (kind == PadKind::consumer && f.bit_size == 1) {
      p.number = ++one_bit;
    } else {
      continue;
    }
    out.push_back(std::move(p));
  }
}

void event(std::vector<PadEvent>& out, int64_t t_us, PadControl c, uint32_t number, int32_t value) {
  out.push_back(PadEvent{t_us, c, number, value});
}

// A usage held in an array as an event: Button-page usages are buttons, the others keys.
void array_event(std::vector<PadEvent>& out, int64_t t_us, uint32_t usage, int32_t value) {
  if ((usage >> 16) == page_button) event(out, t_us, PadControl::button, usage & 0xffff, value);
  else event(out, t_us, PadControl::key, usage, value);
}

}  // namespace

void find_pad_reports(const ReportDescriptor& d, std::span<const PenReportLayout> pens, std::vector<PadReportLayout>& out) {
  out.clear();
  // Numbering runs per report: dials, strips and a consumer collection's one-bit buttons.
  std::vector<std::array<uint32_t, 3>> counters;
  for (const Field& f : d.fields) {
    if (f.kind != MainKind::input || f.is_constant()) continue;
    const bool pen_report = std::any_of(pens.begin(), pens.end(), [&](const PenReportLayout& l) {
      return l.report_id == f.report_id;
    });
    if (pen_report) continue;
    const PadKind kind = pad_kind(d, f.collection);
    if (kind == PadKind::none) continue;
    auto it = std::find_if(out.begin(), out.end(), [&](const PadReportLayout& l) { return l.report_id == f.report_id; });
    if (it == out.end()) {
      out.push_back(PadReportLayout{f.report_id, d.uses_report_ids, {}});
      counters.push_back({0, 0, 0});
      it = out.end() - 1;
    }
    auto& n = counters[size_t(it - out.begin())];
    pad_controls(f, kind, n[0], n[1], n[2], it->controls);
  }
  for (size_t i = out.size(); i-- > 0;)
    if (out[i].controls.empty()) out.erase(out.begin() + long(i));
}

void PenDecoder::decode_pad(const PadReportLayout& pad, size_t index, std::span<const uint8_t> report, int64_t t_us) {
  const std::span<const uint8_t> data = pad.has_report_id && !report.empty() ? report.subspan(1) : report;
  std::vector<int32_t>& held = pad_values_[index];
  size_t slot = 0;
  for (const PadField& c : pad.controls) {
    if (c.count == 0) {
      const int32_t v = read_field_value(c.field, data);
      if (c.control == PadControl::dial && c.relative) {
        if (v != 0) event(pad_events_, t_us, c.control, c.number, v);
      } else {
        const int32_t state = c.control == PadControl::strip ? v : int32_t(v != 0);
        if (state != held[slot]) event(pad_events_, t_us, c.control, c.number, state);
        held[slot] = state;
      }
      ++slot;
      continue;
    }
    // An array: the usages held now against those held before.
    std::vector<int32_t> now;
    for (uint32_t e = 0; e < c.count; ++e) {
      PenField f = c.field;
      f.bit_offset += e * f.bit_size;
      const int64_t index_in = int64_t(read_field_value(f, data)) - c.field.logical_min;
      if (index_in < 0 || index_in >= int64_t(c.usages.size())) continue;
      const uint32_t u = c.usages[size_t(index_in)];
      // Keyboard usages 0 to 3 are "no key" and error codes, not keys.
      if ((u & 0xffff) == 0 || ((u >> 16) == page_keyboard && (u & 0xffff) <= 3)) continue;
      if (std::find(now.begin(), now.end(), int32_t(u)) == now.end()) now.push_back(int32_t(u));
    }
    const auto before = held.begin() + long(slot), end = before + long(c.count);
    for (auto b = before; b != end; ++b)
      if (*b != 0 && std::find(now.begin(), now.end(), *b) == now.end()) array_event(pad_events_, t_us, uint32_t(*b), 0);
    for (int32_t u : now)
      if (std::find(before, end, u) == end) array_event(pad_events_, t_us, uint32_t(u), 1);
    std::fill(before, end, 0);
    std::copy(now.begin(), now.end(), before);
    slot += c.count;
  }
}

}  // namespace furrow::hal::hid
