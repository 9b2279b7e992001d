#include "hal/hid/hid.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace furrow::hal::hid {
namespace {

struct GlobalState {
  uint16_t usage_page = 0;
  int64_t logical_min = 0, logical_max = 0;
  int64_t physical_min = 0, physical_max = 0;
  int32_t unit_exponent = 0;
  uint32_t unit = 0;
  uint32_t report_size = 0;
  uint32_t report_count = 0;
  uint8_t report_id = 0;
};

struct LocalUsage {
  uint32_t usage;  // a short usage is tagged with the page in force when it was read
  bool extended;   // declared with a 4-byte item, page included
};

struct LocalState {
  std::vector<LocalUsage> usages;
  bool have_min = false, have_max = false;
  uint32_t usage_min = 0, usage_max = 0;
  bool min_extended = false, max_extended = false;
  int delimiter_depth = 0;
  int delimiter_branch = 0;
  void clear() {
    usages.clear();
    have_min = have_max = false;
    usage_min = usage_max = 0;
    min_extended = max_extended = false;
    delimiter_depth = 0;
    delimiter_branch = 0;
  }
};

std::string at(size_t offset, const std::string& what) {
  return "offset " + std::to_string(offset) + ": " + what;
}

class Parser {
 public:
  Parser(std::span<const uint8_t> bytes, ReportDescriptor& out) : bytes_(bytes), out_(out) {}

  bool run(std::string& error) {
    out_ = ReportDescriptor{};
    // An empty descriptor (an interface that declares nothing) is valid and has no reports.
    if (bytes_.size() > max_descriptor_bytes)
      return fail(error, 0, "report descriptor of " + std::to_string(bytes_.size()) + " bytes is too long");
    size_t pos = 0;
    while (pos < bytes_.size()) {
      const size_t item_at = pos;
      const uint8_t prefix = bytes_[pos++];
      if (prefix == 0xfe) {
        // Long items: the spec reserves them and defines none; the kernel refuses them too.
        if (pos + 2 > bytes_.size()) return fail(error, item_at, "truncated long item");
        const uint8_t size = bytes_[pos];
        const uint8_t tag = bytes_[pos + 1];
        if (pos + 2 + size > bytes_.size()) return fail(error, item_at, "truncated long item");
        return fail(error, item_at, "unknown long item (tag " + std::to_string(tag) + ")");
      }
      static constexpr std::array<uint32_t, 4> sizes{0, 1, 2, 4};
      const uint32_t size = sizes[prefix & 3];
      const uint32_t type = (prefix >> 2) & 3;
      const uint32_t tag = prefix >> 4;
      if (pos + size > bytes_.size())
        return fail(error, item_at, "truncated item (needs " + std::to_string(size) + " data bytes, " +
                                        std::to_string(bytes_.size() - pos) + " left)");
      uint32_t u = 0;
      for (uint32_t i = 0; i < size; ++i) u |= uint32_t(bytes_[pos + i]) << (8 * i);
      int32_t s = 0;
      if (size == 1) s = int8_t(u);
      else if (size == 2) s = int16_t(u);
      else if (size == 4) s = int32_t(u);
      pos += size;
      bool ok = true;
      switch (type) {
        case 0: ok = main_item(tag, u, item_at, error); break;
        case 1: ok = global_item(tag, u, s, size, item_at, error); break;
        case 2: ok = local_item(tag, u, size, item_at, error); break;
        default: break;  // reserved short items carry nothing we use; the kernel skips them too
      }
      if (!ok) return false;
    }
    if (!collection_stack_.empty())
      return fail(error, bytes_.size(), std::to_string(collection_stack_.size()) + " collection(s) left open");
    for (const ReportInfo& r : out_.reports) {
      const uint32_t bytes = (r.bits + 7) / 8 + (out_.uses_report_ids ? 1 : 0);
      if (bytes > max_report_bytes)
        return fail(error, bytes_.size(), "report " + std::to_string(r.id) + " is " + std::to_string(bytes) +
                                              " bytes long (at most " + std::to_string(max_report_bytes) + ")");
    }
    return true;
  }

 private:
  bool fail(std::string& error, size_t offset, const std::string& what) {
    error = at(offset, what);
    return false;
  }

  bool main_item(uint32_t tag, uint32_t data, size_t item_at, std::string& error) {
    switch (tag) {
      case 0x8: case 0x9: case 0xb: {
        const MainKind kind = tag == 0x8 ? MainKind::input : tag == 0x9 ? MainKind::output : MainKind::feature;
        if (!add_field(kind, data, item_at, error)) return false;
        break;
      }
      case 0xa: {  // Collection
        if (collection_stack_.size() >= max_collection_depth)
          return fail(error, item_at, "collections nested deeper than " + std::to_string(max_collection_depth));
        Collection c;
        c.type = uint8_t(data);
        if (!local_.usages.empty()) c.usage = resolve(local_.usages.front());
        else if (local_.have_min) c.usage = local_.min_extended ? local_.usage_min : page_of(local_.usage_min);
        c.parent = collection_stack_.empty() ? -1 : collection_stack_.back();
        out_.collections.push_back(c);
        collection_stack_.push_back(int(out_.collections.size()) - 1);
        break;
      }
      case 0xc:  // End Collection
        if (collection_stack_.empty()) return fail(error, item_at, "End Collection without Collection");
        collection_stack_.pop_back();
        break;
      default:
        break;  // reserved main tags: ignored, as the kernel does
    }
    local_.clear();
    return true;
  }

  uint32_t page_of(uint32_t id) const { return uint32_t(global_.usage_page) << 16 | (id & 0xffff); }
  uint32_t resolve(const LocalUsage& u) const { return u.extended ? u.usage : page_of(u.usage); }

  bool add_field(MainKind kind, uint32_t data, size_t item_at, std::string& error) {
    const uint32_t count = global_.report_count;
    const uint32_t size = global_.report_size;
    // A zero-width field occupies no bits; real descriptors have them (a Pop back to a state
    // before any Report Size). Only a pen field of width 0 is refused, by find_pen_reports.
    ReportInfo& report = report_for(kind, global_.report_id);
    const uint64_t total = uint64_t(size) * count;
    if (uint64_t(report.bits) + total > uint64_t(max_report_bytes) * 8)
      return fail(error, item_at, "report " + std::to_string(global_.report_id) + " grows past " +
                                      std::to_string(max_report_bytes) + " bytes");
    Field f;
    f.kind = kind;
    f.report_id = global_.report_id;
    f.bit_offset = report.bits;
    f.bit_size = size;
    f.count = count;
    f.flags = data;
    f.logical_min = global_.logical_min;
    f.logical_max = global_.logical_max;
    f.physical_min = global_.physical_min;
    f.physical_max = global_.physical_max;
    // HID: when both physical bounds are 0 they default to the logical ones.
    if (f.physical_min == 0 && f.physical_max == 0) {
      f.physical_min = f.logical_min;
      f.physical_max = f.logical_max;
    }
    f.unit = global_.unit;
    f.unit_exponent = global_.unit_exponent;
    f.collection = collection_stack_.empty() ? -1 : collection_stack_.back();
    f.descriptor_offset = item_at;
    report.bits += uint32_t(total);

    // Usages of 16 bits or less take the usage page in force at the main item; walking back from
    // the last one as the kernel does keeps usages whose page was already right.
    std::vector<uint32_t> usages;
    usages.reserve(local_.usages.size());
    for (const LocalUsage& u : local_.usages) usages.push_back(u.usage);
    for (size_t i = local_.usages.size(); i-- > 0;) {
      if (local_.usages[i].extended) continue;
      if ((usages[i] >> 16) == global_.usage_page) break;
      usages[i] = page_of(usages[i]);
    }
    uint32_t umin = 0, umax = 0;
    const bool have_range = local_.have_min && local_.have_max;
    if (have_range) {
      umin = local_.min_extended ? local_.usage_min : page_of(local_.usage_min);
      umax = local_.max_extended ? local_.usage_max : ((umin & 0xffff0000u) | (local_.usage_max & 0xffff));
      if (umax < umin) return fail(error, item_at, "Usage Maximum below Usage Minimum");
    }
    if (f.is_variable() && !f.is_constant()) {
      // One usage per element: the listed usages, then the range, the last repeating.
      f.usages.reserve(count);
      for (uint32_t i = 0; i < count; ++i) {
        uint32_t u = 0;
        if (i < usages.size()) {
          u = usages[i];
        } else if (have_range && uint64_t(umin) + (i - usages.size()) <= umax) {
          u = umin + uint32_t(i - usages.size());
        } else if (have_range) {
          u = umax;
        } else if (!usages.empty()) {
          u = usages.back();
        }
        f.usages.push_back(u);
      }
    } else if (!f.is_constant()) {
      f.usages = std::move(usages);
      f.usage_min = umin;
      f.usage_max = umax;
    }
    out_.fields.push_back(std::move(f));
    return true;
  }

  ReportInfo& report_for(MainKind kind, uint8_t id) {
    for (ReportInfo& r : out_.reports)
      if (r.kind == kind && r.id == id) return r;
    out_.reports.push_back(ReportInfo{kind, id, 0});
    return out_.reports.back();
  }

  bool global_item(uint32_t tag, uint32_t u, int32_t s, uint32_t size, size_t item_at, std::string& error) {
    switch (tag) {
      case 0x0: global_.usage_page = uint16_t(u); break;
      case 0x1: global_.logical_min = s; break;
      // The kernel reads a maximum as unsigned unless the minimum is negative.
      case 0x2: global_.logical_max = global_.logical_min < 0 ? int64_t(s) : int64_t(u); break;
      case 0x3: global_.physical_min = s; break;
      case 0x4: global_.physical_max = global_.physical_min < 0 ? int64_t(s) : int64_t(u); break;
      case 0x5:
        // A value that fits a nibble is the spec's 4-bit two's complement exponent.
        global_.unit_exponent = (u & 0xfffffff0u) == 0 ? (u & 8 ? int32_t(u) - 16 : int32_t(u)) : s;
        break;
      case 0x6: global_.unit = u; break;
      case 0x7:
        if (u > max_report_size_bits)
          return fail(error, item_at, "Report Size " + std::to_string(u) + " (at most " +
                                          std::to_string(max_report_size_bits) + ")");
        global_.report_size = u;
        break;
      case 0x8:
        if (size == 0 || u == 0) return fail(error, item_at, "Report ID 0 is reserved");
        if (u > 255) return fail(error, item_at, "Report ID " + std::to_string(u) + " (at most 255)");
        global_.report_id = uint8_t(u);
        if (!out_.uses_report_ids && !out_.fields.empty()) {
          // Fields declared before the first Report ID would be ambiguous on the wire.
          for (const Field& f : out_.fields)
            if (f.report_id == 0 && f.count * f.bit_size > 0)
              return fail(error, item_at, "Report ID after fields that have none");
        }
        out_.uses_report_ids = true;
        break;
      case 0x9:
        if (u > max_report_count)
          return fail(error, item_at, "Report Count " + std::to_string(u) + " (at most " +
                                          std::to_string(max_report_count) + ")");
        global_.report_count = u;
        break;
      case 0xa:
        if (stack_.size() >= max_push_depth)
          return fail(error, item_at, "Push nested deeper than " + std::to_string(max_push_depth));
        stack_.push_back(global_);
        break;
      case 0xb:
        if (stack_.empty()) return fail(error, item_at, "Pop without Push");
        global_ = stack_.back();
        stack_.pop_back();
        break;
      default:
        return fail(error, item_at, "unknown global item tag " + std::to_string(tag));
    }
    return true;
  }

  bool local_item(uint32_t tag, uint32_t u, uint32_t size, size_t item_at, std::string& error) {
    const bool extended = size == 4;
    switch (tag) {
      case 0x0:  // Usage
        // Inside a delimiter only the first usage of the set counts (alternates name the same control).
        if (local_.delimiter_depth > 0 && local_.delimiter_branch > 0) break;
        if (local_.delimiter_depth > 0) local_.delimiter_branch++;
        if (local_.usages.size() >= max_local_usages)
          return fail(error, item_at, "more than " + std::to_string(max_local_usages) + " usages before one main item");
        local_.usages.push_back(LocalUsage{extended ? u : (uint32_t(global_.usage_page) << 16 | (u & 0xffff)), extended});
        break;
      case 0x1:
        local_.have_min = true;
        local_.usage_min = u;
        local_.min_extended = extended;
        break;
      case 0x2:
        local_.have_max = true;
        local_.usage_max = u;
        local_.max_extended = extended;
        break;
      case 0xa:  // Delimiter
        if (u == 1) {
          if (local_.delimiter_depth > 0) return fail(error, item_at, "nested Delimiter");
          local_.delimiter_depth = 1;
          local_.delimiter_branch = 0;
        } else if (u == 0) {
          if (local_.delimiter_depth == 0) return fail(error, item_at, "Delimiter close without open");
          local_.delimiter_depth = 0;
        } else {
          return fail(error, item_at, "Delimiter " + std::to_string(u));
        }
        break;
      default:
        break;  // designators and strings: nothing a pen needs
    }
    return true;
  }

  std::span<const uint8_t> bytes_;
  ReportDescriptor& out_;
  GlobalState global_;
  LocalState local_;
  std::vector<GlobalState> stack_;
  std::vector<int> collection_stack_;
};

// The pen class of the innermost Digitizer-page collection around a field, or, with none, of
// the innermost Generic Desktop Pointer or Mouse collection (a pen that reports as a mouse).
enum class DigitizerKind { none, pen, pointer, other };

DigitizerKind digitizer_kind(const ReportDescriptor& d, int collection, int& pen_collection) {
  int pointer = -1;
  for (int c = collection; c >= 0 && c < int(d.collections.size()); c = d.collections[size_t(c)].parent) {
    const uint32_t u = d.collections[size_t(c)].usage;
    if (pointer < 0 && (u == usage_pointer || u == usage_mouse)) pointer = c;
    if ((u >> 16) != page_digitizer) continue;
    if (u == usage_digitizer || u == usage_pen || u == usage_light_pen || u == usage_stylus) {
      pen_collection = c;
      return DigitizerKind::pen;
    }
    return DigitizerKind::other;  // finger, puck, touch screen, touch pad, ...
  }
  pen_collection = pointer;
  return pointer >= 0 ? DigitizerKind::pointer : DigitizerKind::none;
}

// In a pointer collection the mouse buttons are the pen's: 1 the tip, 2 and 3 the barrel.
uint32_t pointer_button_as_pen(uint32_t u) {
  if (u == usage(page_button, 1)) return usage_tip_switch;
  if (u == usage(page_button, 2)) return usage_barrel_switch;
  if (u == usage(page_button, 3)) return usage_secondary_barrel_switch;
  return u;
}

const char* pen_usage_name(uint32_t u) {
  switch (u) {
    case usage_x: return "X";
    case usage_y: return "Y";
    case usage_tip_pressure: return "Tip Pressure";
    case usage_x_tilt: return "X Tilt";
    case usage_y_tilt: return "Y Tilt";
    case usage_tip_switch: return "Tip Switch";
    case usage_in_range: return "In Range";
    case usage_barrel_switch: return "Barrel Switch";
    case usage_secondary_barrel_switch: return "Secondary Barrel Switch";
    case usage_eraser: return "Eraser";
    case usage_invert: return "Invert";
    default: return nullptr;
  }
}

PenField* slot_for(PenReportLayout& l, uint32_t u) {
  switch (u) {
    case usage_x: return &l.x;
    case usage_y: return &l.y;
    case usage_tip_pressure: return &l.pressure;
    case usage_x_tilt: return &l.tilt_x;
    case usage_y_tilt: return &l.tilt_y;
    case usage_tip_switch: return &l.tip_switch;
    case usage_in_range: return &l.in_range;
    case usage_barrel_switch: return &l.barrel;
    case usage_secondary_barrel_switch: return &l.secondary_barrel;
    case usage_eraser: return &l.eraser;
    case usage_invert: return &l.invert;
    default: return nullptr;
  }
}

int32_t clamp32(int64_t v) {
  return int32_t(std::clamp<int64_t>(v, INT32_MIN, INT32_MAX));
}

// Units per millimetre (length) or per degree (rotation) from the logical and physical extents.
int32_t resolution_of(const PenField& f) {
  const int64_t logical = f.logical_max - f.logical_min;
  const int64_t physical = f.physical_max - f.physical_min;
  if (logical <= 0 || physical <= 0) return 0;
  // Unit nibbles: system, then the exponent of length; anything else (mass, time...) set is not
  // a position unit.
  const uint32_t system = f.unit & 0xf;
  const bool only_length = ((f.unit >> 4) & 0xf) == 1 && (f.unit & 0xffffff00u) == 0;
  double scale = 0;  // one physical unit in mm (linear) or degrees (rotation)
  if (only_length) {
    if (system == 1) scale = 10.0;                            // SI linear: centimetre
    else if (system == 3) scale = 25.4;                       // English linear: inch
    else if (system == 2) scale = 180.0 / 3.14159265358979;   // SI rotation: radian
    else if (system == 4) scale = 1.0;                        // English rotation: degree
  }
  if (scale == 0) return 0;
  const double extent = double(physical) * std::pow(10.0, f.unit_exponent) * scale;
  if (!(extent > 0)) return 0;
  const double r = std::round(double(logical) / extent);
  return r > 0 && r < 1e9 ? int32_t(r) : 0;
}

AxisRange range_of(const PenField& f) {
  AxisRange r;
  if (!f.present) return r;
  r.min = clamp32(f.logical_min);
  r.max = clamp32(f.logical_max);
  r.resolution = resolution_of(f);
  return r;
}

}  // namespace

uint32_t ReportDescriptor::report_bytes(MainKind kind, uint8_t id) const {
  for (const ReportInfo& r : reports)
    if (r.kind == kind && r.id == id) return (r.bits + 7) / 8 + (uses_report_ids ? 1 : 0);
  return 0;
}

bool parse_descriptor(std::span<const uint8_t> bytes, ReportDescriptor& out, std::string& error) {
  Parser p(bytes, out);
  return p.run(error);
}

uint32_t extract_bits(std::span<const uint8_t> data, uint32_t bit_offset, uint32_t bit_size) {
  if (bit_size == 0 || bit_size > 32) return 0;
  uint64_t acc = 0;
  const uint32_t first = bit_offset / 8;
  const uint32_t last = (bit_offset + bit_size - 1) / 8;
  for (uint32_t i = first; i <= last; ++i) {
    const uint64_t byte = i < data.size() ? data[i] : 0;
    acc |= byte << (8 * (i - first));
  }
  acc >>= bit_offset % 8;
  return uint32_t(acc & ((uint64_t(1) << bit_size) - 1));
}

int32_t extract_signed_bits(std::span<const uint8_t> data, uint32_t bit_offset, uint32_t bit_size) {
  if (bit_size == 0 || bit_size > 32) return 0;
  const uint32_t v = extract_bits(data, bit_offset, bit_size);
  if (bit_size == 32) return int32_t(v);
  const uint32_t sign = 1u << (bit_size - 1);
  return int32_t(v ^ sign) - int32_t(sign);
}

PenField field_element(const Field& f, uint32_t element) {
  PenField p;
  p.present = true;
  p.bit_offset = f.bit_offset + element * f.bit_size;
  p.bit_size = f.bit_size;
  p.is_signed = f.is_signed();
  p.logical_min = f.logical_min;
  p.logical_max = f.logical_max;
  p.physical_min = f.physical_min;
  p.physical_max = f.physical_max;
  p.unit = f.unit;
  p.unit_exponent = f.unit_exponent;
  return p;
}

int32_t read_field_value(const PenField& f, std::span<const uint8_t> data) {
  if (!f.present || f.bit_size == 0) return 0;
  return f.is_signed ? extract_signed_bits(data, f.bit_offset, f.bit_size)
                     : int32_t(extract_bits(data, f.bit_offset, f.bit_size));
}

bool find_pen_reports(const ReportDescriptor& d, std::vector<PenReportLayout>& out, std::string& error) {
  out.clear();
  // Pointer-collection reports that carry a Digitizer usage (pressure, in range, tip switch).
  std::vector<bool> digitizer_usage;
  for (const Field& f : d.fields) {
    if (f.kind != MainKind::input || f.is_constant() || !f.is_variable()) continue;
    int pen_collection = -1;
    const DigitizerKind kind = digitizer_kind(d, f.collection, pen_collection);
    if (kind != DigitizerKind::pen && kind != DigitizerKind::pointer) continue;
    for (uint32_t i = 0; i < f.count && i < f.usages.size(); ++i) {
      const uint32_t u = kind == DigitizerKind::pointer ? pointer_button_as_pen(f.usages[i]) : f.usages[i];
      PenReportLayout probe;
      if (!slot_for(probe, u)) continue;
      if ((u == usage_x || u == usage_y) && f.is_relative()) continue;
      // A mouse with a field no pen could have is not a pen: skipped, not an error.
      if (kind == DigitizerKind::pointer && (f.bit_size == 0 || f.bit_size > max_pen_field_bits)) continue;
      if (f.bit_size == 0 || f.bit_size > max_pen_field_bits)
        return error = "offset " + std::to_string(f.descriptor_offset) + ": pen field " + pen_usage_name(u) +
                       " in report " + std::to_string(f.report_id) + " is " + std::to_string(f.bit_size) +
                       " bits wide (at most " + std::to_string(max_pen_field_bits) + ")",
               false;
      auto it = std::find_if(out.begin(), out.end(), [&](const PenReportLayout& l) {
        return l.report_id == f.report_id && l.collection == pen_collection;
      });
      if (it == out.end()) {
        PenReportLayout l;
        l.report_id = f.report_id;
        l.has_report_id = d.uses_report_ids;
        l.report_bytes = d.report_bytes(MainKind::input, f.report_id);
        l.collection = pen_collection;
        l.pointer = kind == DigitizerKind::pointer;
        out.push_back(l);
        digitizer_usage.push_back(false);
        it = out.end() - 1;
      }
      if ((f.usages[i] >> 16) == page_digitizer) digitizer_usage[size_t(it - out.begin())] = true;
      PenField* slot = slot_for(*it, u);
      if (!slot->present) *slot = field_element(f, i);  // the first of duplicates wins
    }
  }
  // A report is a pen report only with both axes and something that tells contact or range; a
  // pointer's buttons alone do not make it a pen (that is a mouse with absolute axes).
  std::vector<PenReportLayout> pens;
  for (size_t i = 0; i < out.size(); ++i) {
    const PenReportLayout& l = out[i];
    if (l.x.present && l.y.present && (l.tip_switch.present || l.in_range.present || l.pressure.present) &&
        (!l.pointer || digitizer_usage[i]))
      pens.push_back(l);
  }
  out = std::move(pens);
  // Digitizer pens first: their ranges describe the device (a pointer report is its mouse mode).
  std::stable_partition(out.begin(), out.end(), [](const PenReportLayout& l) { return !l.pointer; });
  // Two pen collections in one report (rare) would decode the same bytes twice: keep the first.
  for (size_t i = 0; i < out.size(); ++i)
    for (size_t j = out.size(); j-- > i + 1;)
      if (out[j].report_id == out[i].report_id) out.erase(out.begin() + long(j));
  return true;
}

const PenReportLayout* match_pen_report(std::span<const PenReportLayout> layouts, std::span<const uint8_t> report) {
  if (layouts.empty() || report.empty()) return nullptr;
  for (const PenReportLayout& l : layouts) {
    if (!l.has_report_id) return &l;
    if (l.report_id == report[0]) return &l;
  }
  return nullptr;
}

PenReport decode_pen_report(const PenReportLayout& layout, std::span<const uint8_t> report) {
  const std::span<const uint8_t> data = layout.has_report_id && !report.empty() ? report.subspan(1) : report;
  PenReport r;
  r.x = read_field_value(layout.x, data);
  r.y = read_field_value(layout.y, data);
  r.pressure = read_field_value(layout.pressure, data);
  r.tilt_x = read_field_value(layout.tilt_x, data);
  r.tilt_y = read_field_value(layout.tilt_y, data);
  r.tip_switch = read_field_value(layout.tip_switch, data) != 0;
  r.in_range = read_field_value(layout.in_range, data) != 0;
  r.barrel = read_field_value(layout.barrel, data) != 0;
  r.secondary_barrel = read_field_value(layout.secondary_barrel, data) != 0;
  r.eraser = read_field_value(layout.eraser, data) != 0;
  r.invert = read_field_value(layout.invert, data) != 0;
  return r;
}

PenDeviceInfo pen_device_info(const PenReportLayout& layout, const std::string& name) {
  PenDeviceInfo info;
  info.name = name;
  info.x = range_of(layout.x);
  info.y = range_of(layout.y);
  info.pressure = range_of(layout.pressure);
  info.pressure.resolution = 0;
  info.tilt_x = range_of(layout.tilt_x);
  info.tilt_y = range_of(layout.tilt_y);
  return info;
}

PenSample pen_sample(const PenReportLayout& layout, const PenReport& r, int64_t t_us) {
  PenSample s;
  s.t_us = t_us;
  s.x = r.x;
  s.y = r.y;
  s.pressure = r.pressure;
  s.tilt_x = r.tilt_x;
  s.tilt_y = r.tilt_y;
  const bool touching = r.tip_switch || (layout.invert.present ? (r.invert && r.eraser) : r.eraser);
  s.in_proximity = layout.in_range.present ? (r.in_range || touching) : true;
  if (s.in_proximity) s.tool = (r.invert || r.eraser) ? PenTool::eraser : PenTool::pen;
  s.tip_down = s.in_proximity && touching;
  if (!layout.tip_switch.present && !layout.eraser.present && layout.pressure.present)
    s.tip_down = s.in_proximity && r.pressure > layout.pressure.logical_min;
  if (r.barrel) s.buttons |= button_stylus;
  if (r.secondary_barrel) s.buttons |= button_stylus2;
  return s;
}

bool PenDecoder::init(std::span<const uint8_t> descriptor, const std::string& name, std::string& error) {
  TabletReports r;
  if (!read_tablet_reports(descriptor, {}, {}, r, error)) return false;
  if (r.pens.empty()) return error = "the report descriptor has no pen field", false;
  return init(std::move(r), name, error);
}

bool PenDecoder::init(TabletReports reports, const std::string& name, std::string& error) {
  if (reports.pens.empty() && reports.pads.empty())
    return error = "the report descriptor has no pen field and no tablet controls", false;
  layouts_ = std::move(reports.pens);
  pads_ = std::move(reports.pads);
  rules_ = std::move(reports.rules);
  pad_values_.assign(pads_.size(), {});
  for (size_t i = 0; i < pads_.size(); ++i)
    for (const PadField& c : pads_[i].controls) pad_values_[i].resize(pad_values_[i].size() + std::max<uint32_t>(c.count, 1));
  pad_events_.clear();
  info_ = layouts_.empty() ? PenDeviceInfo{} : pen_device_info(layouts_.front(), name);
  info_.name = name;
  last_ = PenSample{};
  return true;
}

std::span<const uint8_t> PenDecoder::declared(std::span<const uint8_t> report) {
  if (rules_.empty() || report.empty()) return report;
  if (std::none_of(rules_.begin(), rules_.end(), [&](const ReportRule& r) { return r.report_id == report[0]; })) return report;
  scratch_.assign(report.begin(), report.end());
  apply_report_rules(rules_, scratch_);
  return scratch_;
}

bool PenDecoder::decode(std::span<const uint8_t> report, int64_t t_us, PenSample& out) {
  const std::span<const uint8_t> r = declared(report);
  if (const PenReportLayout* l = match_pen_report(layouts_, r)) {
    out = pen_sample(*l, decode_pen_report(*l, r), std::max(t_us, last_.t_us));
    last_ = out;
    return true;
  }
  for (size_t i = 0; i < pads_.size() && !r.empty(); ++i)
    if (!pads_[i].has_report_id || pads_[i].report_id == r[0]) {
      decode_pad(pads_[i], i, r, std::max(t_us, last_.t_us));
      break;
    }
  return false;
}

const PenReportLayout* PenDecoder::ranges_from(std::span<const uint8_t> report) {
  const PenReportLayout* l = match_pen_report(layouts_, declared(report));
  if (l) info_ = pen_device_info(*l, info_.name);
  return l;
}

void PenDecoder::take_pad_events(std::vector<PadEvent>& out) {
  out.insert(out.end(), pad_events_.begin(), pad_events_.end());
  pad_events_.clear();
}

bool PenDecoder::lost(int64_t t_us, PenSample& out) {
  // Pad controls held down are let go: a button must not stay pressed across an unplug.
  for (size_t i = 0; i < pads_.size(); ++i) {
    const PadReportLayout released{pads_[i].report_id, false, pads_[i].controls};
    decode_pad(released, i, {}, std::max(t_us, last_.t_us));
  }
  if (!last_.in_proximity) return false;
  out = last_;
  out.t_us = std::max(t_us, last_.t_us);
  out.tip_down = out.in_proximity = false;
  out.tool = PenTool::none;
  out.buttons = 0;
  out.pressure = 0;
  last_ = out;
  return true;
}

}  // namespace furrow::hal::hid
