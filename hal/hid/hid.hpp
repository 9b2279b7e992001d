// HID report descriptors and reports: a generic descriptor parser, the pen field map built on it,
// and a bit-exact report decoder. Pure code: no OS, no I/O, so tests and fuzzers drive it with
// recorded descriptors and reports.
//
// The parser follows the HID 1.11 item grammar the way the Linux HID core reads it (signedness of
// logical maxima, 4-bit unit exponents, the last usage page applied to trailing usages), and
// rejects what the kernel rejects: truncated items, long items, Pop without Push, unbalanced
// collections, report ID 0, oversized report sizes and counts.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "hal/hal.hpp"

namespace furrow::hal::hid {

// Usages are 32-bit: page << 16 | id.
constexpr uint32_t usage(uint16_t page, uint16_t id) { return uint32_t(page) << 16 | id; }

inline constexpr uint16_t page_generic_desktop = 0x01;
inline constexpr uint16_t page_keyboard = 0x07;
inline constexpr uint16_t page_button = 0x09;
inline constexpr uint16_t page_consumer = 0x0c;
inline constexpr uint16_t page_digitizer = 0x0d;

inline constexpr uint32_t usage_pointer = usage(page_generic_desktop, 0x01);
inline constexpr uint32_t usage_mouse = usage(page_generic_desktop, 0x02);
inline constexpr uint32_t usage_keyboard = usage(page_generic_desktop, 0x06);
inline constexpr uint32_t usage_keypad = usage(page_generic_desktop, 0x07);
inline constexpr uint32_t usage_x = usage(page_generic_desktop, 0x30);
inline constexpr uint32_t usage_y = usage(page_generic_desktop, 0x31);
inline constexpr uint32_t usage_z = usage(page_generic_desktop, 0x32);
inline constexpr uint32_t usage_rx = usage(page_generic_desktop, 0x33);
inline constexpr uint32_t usage_ry = usage(page_generic_desktop, 0x34);
inline constexpr uint32_t usage_rz = usage(page_generic_desktop, 0x35);
inline constexpr uint32_t usage_slider = usage(page_generic_desktop, 0x36);
inline constexpr uint32_t usage_dial = usage(page_generic_desktop, 0x37);
inline constexpr uint32_t usage_wheel = usage(page_generic_desktop, 0x38);
inline constexpr uint32_t usage_consumer_control = usage(page_consumer, 0x01);
inline constexpr uint32_t usage_tablet_function_keys = usage(page_digitizer, 0x39);
inline constexpr uint32_t usage_digitizer = usage(page_digitizer, 0x01);
inline constexpr uint32_t usage_pen = usage(page_digitizer, 0x02);
inline constexpr uint32_t usage_light_pen = usage(page_digitizer, 0x03);
inline constexpr uint32_t usage_stylus = usage(page_digitizer, 0x20);
inline constexpr uint32_t usage_tip_pressure = usage(page_digitizer, 0x30);
inline constexpr uint32_t usage_in_range = usage(page_digitizer, 0x32);
inline constexpr uint32_t usage_invert = usage(page_digitizer, 0x3c);
inline constexpr uint32_t usage_x_tilt = usage(page_digitizer, 0x3d);
inline constexpr uint32_t usage_y_tilt = usage(page_digitizer, 0x3e);
inline constexpr uint32_t usage_tip_switch = usage(page_digitizer, 0x42);
inline constexpr uint32_t usage_barrel_switch = usage(page_digitizer, 0x44);
inline constexpr uint32_t usage_eraser = usage(page_digitizer, 0x45);
inline constexpr uint32_t usage_secondary_barrel_switch = usage(page_digitizer, 0x5a);

// Limits (the kernel's, where it has one).
inline constexpr uint32_t max_report_size_bits = 256;   // one field element
inline constexpr uint32_t max_report_count = 12288;     // elements in one main item
inline constexpr uint32_t max_report_bytes = 16384;     // one report, ID byte included
inline constexpr uint32_t max_push_depth = 4;
inline constexpr uint32_t max_collection_depth = 32;
inline constexpr uint32_t max_local_usages = 12288;
inline constexpr uint32_t max_descriptor_bytes = 65536;
// A pen field wider than this cannot be decoded into a sample's int32.
inline constexpr uint32_t max_pen_field_bits = 32;

enum class MainKind : uint8_t { input, output, feature };

// Bits of Field::flags (the main item's data).
inline constexpr uint32_t flag_constant = 1u << 0;
inline constexpr uint32_t flag_variable = 1u << 1;
inline constexpr uint32_t flag_relative = 1u << 2;
inline constexpr uint32_t flag_null_state = 1u << 6;

struct Collection {
  uint32_t usage = 0;  // 0 when the collection item had no usage before it
  uint8_t type = 0;    // 0 physical, 1 application, 2 logical, ...
  int parent = -1;
};

// One main item (Input, Output or Feature) with the global state it was declared under.
struct Field {
  MainKind kind = MainKind::input;
  uint8_t report_id = 0;
  uint32_t bit_offset = 0;  // of the first element, from the start of the report after its ID byte
  uint32_t bit_size = 0;    // of one element
  uint32_t count = 0;       // elements
  uint32_t flags = 0;
  // Variable fields: the usage of each element (the last usage repeats, as the HID spec says).
  // Array fields: the usages the array can report.
  std::vector<uint32_t> usages;
  uint32_t usage_min = 0, usage_max = 0;  // array fields declared with a usage range
  int64_t logical_min = 0, logical_max = 0;
  int64_t physical_min = 0, physical_max = 0;
  uint32_t unit = 0;
  int32_t unit_exponent = 0;
  int collection = -1;  // innermost enclosing collection, index into ReportDescriptor::collections
  size_t descriptor_offset = 0;  // byte offset of the main item, for messages

  bool is_constant() const { return flags & flag_constant; }
  bool is_variable() const { return flags & flag_variable; }
  bool is_relative() const { return flags & flag_relative; }
  bool is_signed() const { return logical_min < 0; }
};

struct ReportInfo {
  MainKind kind = MainKind::input;
  uint8_t id = 0;
  uint32_t bits = 0;  // data bits, ID byte excluded
};

struct ReportDescriptor {
  std::vector<Field> fields;
  std::vector<Collection> collections;
  std::vector<ReportInfo> reports;
  bool uses_report_ids = false;
  // Bytes of a report on the wire, the ID byte included when the descriptor uses report IDs;
  // 0 when there is no such report.
  uint32_t report_bytes(MainKind kind, uint8_t id) const;
};

// On error returns false and sets `error` to "offset N: problem".
bool parse_descriptor(std::span<const uint8_t> bytes, ReportDescriptor& out, std::string& error);

// `bit_size` bits starting at `bit_offset` in little-endian bit order (HID's), zero-extended.
// Bits past the end of `data` read as 0. bit_size <= 32.
uint32_t extract_bits(std::span<const uint8_t> data, uint32_t bit_offset, uint32_t bit_size);
// The same, sign-extended from bit_size bits.
int32_t extract_signed_bits(std::span<const uint8_t> data, uint32_t bit_offset, uint32_t bit_size);

// Where one pen value sits in a report.
struct PenField {
  bool present = false;
  uint32_t bit_offset = 0;  // from the start of the report data (after the ID byte)
  uint32_t bit_size = 0;
  bool is_signed = false;
  int64_t logical_min = 0, logical_max = 0;
  int64_t physical_min = 0, physical_max = 0;
  uint32_t unit = 0;
  int32_t unit_exponent = 0;
};

// Element `element` of a main item, as a value's place in a report.
PenField field_element(const Field& f, uint32_t element);
// The value at `f` in report data (after the ID byte); 0 when absent.
int32_t read_field_value(const PenField& f, std::span<const uint8_t> data);

// The pen values of one input report.
struct PenReportLayout {
  uint8_t report_id = 0;
  bool has_report_id = false;
  uint32_t report_bytes = 0;  // on the wire, the ID byte included
  int collection = -1;        // the pen (or stylus) collection the fields were found in
  bool pointer = false;       // a Pointer or Mouse collection: a pen that reports as a mouse
  PenField x, y, pressure, tilt_x, tilt_y;
  PenField tip_switch, in_range, barrel, secondary_barrel, eraser, invert;
};

// Finds every input report that carries a pen: absolute X and Y inside a Digitizer-page
// Digitizer, Pen, Light Pen or Stylus collection (not Finger, Puck or Touch Screen), with a tip
// switch, in-range bit or tip pressure beside them. A Generic Desktop Pointer or Mouse collection
// (with no Digitizer collection around it) is a pen too when it has absolute X and Y and a
// Digitizer Tip Pressure, In Range or Tip Switch; its buttons 1, 2 and 3 are the tip and the two
// barrel switches. Digitizer-collection pens come first. Sets `error` and returns false when a pen
// field cannot be decoded (wider than 32 bits, or zero bits). An empty result with true means
// the descriptor has no pen.
bool find_pen_reports(const ReportDescriptor& d, std::vector<PenReportLayout>& out, std::string& error);

// One decoded pen report, in logical units.
struct PenReport {
  int32_t x = 0, y = 0, pressure = 0, tilt_x = 0, tilt_y = 0;
  bool tip_switch = false, in_range = false, barrel = false, secondary_barrel = false;
  bool eraser = false, invert = false;
};

// The layout whose report ID matches the report's first byte (or the only layout when the
// descriptor uses no IDs); nullptr when the report is not a pen report.
const PenReportLayout* match_pen_report(std::span<const PenReportLayout> layouts,
                                        std::span<const uint8_t> report);

// Decodes `report` (as read from the device: the ID byte first when the layout has one). A report
// shorter than the layout reads as zero-padded, as the kernel does.
PenReport decode_pen_report(const PenReportLayout& layout, std::span<const uint8_t> report);

// Axis ranges and resolutions (units per mm for X/Y, per degree for tilt) from the layout.
PenDeviceInfo pen_device_info(const PenReportLayout& layout, const std::string& name);

// One pen report as a sample: In Range gives proximity (a pen whose report has no In Range bit is
// in proximity while reports come), Invert or Eraser selects the eraser, and the eraser end's
// contact (Eraser while inverted) counts as tip down.
PenSample pen_sample(const PenReportLayout& layout, const PenReport& r, int64_t t_us);

// --- Tablet (pad) controls ---------------------------------------------------------------
//
// The frame of a tablet: buttons, dials and touch strips, and the keys of frames that act as a
// keyboard (their buttons send shortcuts). Found in input reports outside any pen, touch or mouse
// collection:
//   Generic Desktop Keypad or Digitizer Tablet Function Keys collections: Button-page usages are
//     buttons (the usage's number), a relative Wheel or Dial is a dial (steps), Z, Rx, Ry, Rz,
//     Slider and an absolute Wheel or Dial are strips (position, 0 released);
//   Keyboard collections: keyboard-page usages are keys (modifier bits and key arrays);
//   Consumer Control collections: one-bit variables are buttons numbered by their place among
//     the collection's one-bit variables, array fields are keys (consumer usages).

struct PadField {
  PadControl control = PadControl::button;
  uint32_t number = 0;  // button or dial/strip number from 1; key: the usage (arrays: unused)
  PenField field;       // where the (first) value sits
  bool relative = false;  // a dial that reports steps, not a position
  // An array field: `count` elements of field.bit_size bits, each the index (from
  // field.logical_min) of a usage held down in `usages`.
  uint32_t count = 0;
  std::vector<uint32_t> usages;
};

struct PadReportLayout {
  uint8_t report_id = 0;
  bool has_report_id = false;
  std::vector<PadField> controls;
};

// Every input report with pad controls (see above). Reports that carry a pen are not pad reports.
void find_pad_reports(const ReportDescriptor& d, std::span<const PenReportLayout> pens, std::vector<PadReportLayout>& out);

// --- Report rules --------------------------------------------------------------------------
//
// Vendor modes send reports that no descriptor of the device declares; a report-descriptor
// template declares them after these rewrites of the raw report (byte 0 is the report ID), applied
// in order, each to the reports whose first byte is `report_id` when it comes:
//   subreport: when byte `byte` is `value`, the report is report `to` (byte 0 becomes `to`);
//   bytes:     declared byte i is raw byte order[i] (split fields joined; missing bytes read 0);
//   xor:       byte `byte` ^= `value` (a bit sent inverted);
//   negate:    byte `byte` = -byte (a signed axis sent the other way);
//   map:       byte `byte` becomes `to` when it is `value` (a code that is not a number).
struct ReportRule {
  enum class Op : uint8_t { subreport, bytes, xor_mask, negate, map_value };
  Op op = Op::subreport;
  uint8_t report_id = 0;
  uint8_t byte = 0, value = 0, to = 0;
  std::vector<uint8_t> order;
  friend bool operator==(const ReportRule&, const ReportRule&) = default;
};

// Rewrites `report` by the rules; false (report unchanged) when no rule applies to it.
bool apply_report_rules(std::span<const ReportRule> rules, std::vector<uint8_t>& report);

// What one tablet interface sends: the pens and pads of its own descriptor and, in a vendor mode,
// of the switched descriptor (a filled template), which wins for the report IDs it declares.
struct TabletReports {
  std::vector<PenReportLayout> pens;  // the switched descriptor's first
  std::vector<PadReportLayout> pads;
  std::vector<ReportRule> rules;
};

// `switched` empty: the descriptor alone. False with `error` when a descriptor is malformed.
bool read_tablet_reports(std::span<const uint8_t> descriptor, std::span<const uint8_t> switched,
                         std::vector<ReportRule> rules, TabletReports& out, std::string& error);

// A HID pen as the device backends see it: the descriptor's pen reports, raw reports in,
// samples out, and the pen-up that ends a stroke when the device goes away. Pad reports give
// pad events, collected until take_pad_events().
class PenDecoder {
 public:
  // False with `error` when the descriptor is malformed or has no pen.
  bool init(std::span<const uint8_t> descriptor, const std::string& name, std::string& error);
  // False with `error` when there is neither a pen nor a pad; info() is the first pen's.
  bool init(TabletReports reports, const std::string& name, std::string& error);
  // True when `report` is a pen report; `out` is its sample. A pad report queues its events.
  bool decode(std::span<const uint8_t> report, int64_t t_us, PenSample& out);
  // The pen-up (and the release of pad controls held down) when the device goes away.
  bool lost(int64_t t_us, PenSample& out);
  void take_pad_events(std::vector<PadEvent>& out);
  // The axis ranges become those of the pen report `report` is (a recording of a tablet in the
  // mode its first report shows); its layout, or nullptr when it is not a pen report.
  const PenReportLayout* ranges_from(std::span<const uint8_t> report);
  const PenDeviceInfo& info() const { return info_; }
  bool has_pen() const { return !layouts_.empty(); }
  bool has_pad() const { return !pads_.empty(); }
  // False when the pen report has no In Range bit: proximity must end on silence.
  bool reports_proximity() const { return !layouts_.empty() && layouts_.front().in_range.present; }

 private:
  // The report as its layout declares it: itself, or rewritten into scratch_ by the rules.
  std::span<const uint8_t> declared(std::span<const uint8_t> report);
  void decode_pad(const PadReportLayout& pad, size_t index, std::span<const uint8_t> report, int64_t t_us);

  std::vector<PenReportLayout> layouts_;
  std::vector<PadReportLayout> pads_;
  std::vector<ReportRule> rules_;
  std::vector<uint8_t> scratch_;
  std::vector<std::vector<int32_t>> pad_values_;  // per pad report, per control (arrays: usages held)
  std::vector<PadEvent> pad_events_;
  PenDeviceInfo info_;
  PenSample last_;
};

// What the hidapi and libusb backends share: a pen source over a HID device that may be
// unplugged. A read error ends the stroke in progress with the decoder's synthesized sample (tip
// up, out of proximity), the source goes `disconnected` and the device is looked for once a
// second. A backend only opens the device, hands over the reports it has, and closes it.
class ReconnectingSource : public PenSource {
 public:
  static constexpr int64_t retry_us = 1000000;
  const PenDeviceInfo& info() const override { return info_; }
  const std::string& error() const override { return error_; }
  SourceState read(std::vector<PenSample>& out, int64_t now_us) final;
  void read_pad(std::vector<PadEvent>& out) final;
  // Looks for the device and opens it; false with `error` when none could be.
  bool connect(std::string& error);

 protected:
  using ReportSink = std::function<void(std::span<const uint8_t> report, int64_t t_us)>;
  // Finds and opens the device, its report descriptor loaded into `decoder`.
  virtual bool open_device(PenDecoder& decoder, std::string& error) = 0;
  // Gives `sink` the reports the device has now (a bounded number); false once the device is gone.
  virtual bool read_reports(const ReportSink& sink) = 0;
  virtual void close_device() = 0;
  // The device in messages: "/dev/hidraw3", "libusb 256c:006d".
  virtual std::string device_name() const = 0;
  // CLOCK_MONOTONIC in µs, the clock reports are stamped with.
  static int64_t monotonic_us();

 private:
  PenDecoder decoder_;
  PenDeviceInfo info_;
  std::vector<PadEvent> pad_;
  SourceState state_ = SourceState::failed;
  std::string error_;
  int64_t next_retry_us_ = 0;
};

}  // namespace furrow::hal::hid
