// The HID report-descriptor parser, pen field map and report decoder against ~400 real
// descriptors (shared/data/hid), each checked against its decoded text read independently.
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "hal/hid/hid.hpp"
#include "tests/support/hal_input.hpp"

// cmocka last (its macros clash with the C++ headers); 1.1 declares its API without C linkage.
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::hal;
using namespace furrow::hal::hid;

static const std::string hid_dir = std::string(FURROW_SHARED_DATA) + "/hid";

static std::string txt_of(const std::string& bin) { return bin.substr(0, bin.size() - 4) + ".txt"; }

static const PenField* field_of(const PenReportLayout& l, const std::string& usage) {
  if (usage == "X") return &l.x;
  if (usage == "Y") return &l.y;
  if (usage == "Tip Pressure") return &l.pressure;
  if (usage == "X Tilt") return &l.tilt_x;
  if (usage == "Y Tilt") return &l.tilt_y;
  if (usage == "Tip Switch") return &l.tip_switch;
  if (usage == "In Range") return &l.in_range;
  return nullptr;
}

static bool stylus_usage(const hal_test::TxtElement& e) {
  return e.in_stylus && ((e.page == "Desktop" && (e.usage == "X" || e.usage == "Y")) ||
                         (e.page == "Digitizer" && (e.usage == "Tip Pressure" || e.usage == "Tip Switch" ||
                                                    e.usage == "In Range" || e.usage == "X Tilt" || e.usage == "Y Tilt")));
}

static void every_descriptor_parses(void** state) {
  (void)state;
  const auto bins = furrow_test::files_with_suffix(hid_dir, ".hid.bin");
  assert_true(bins.size() >= 400);
  int with_pen = 0;
  for (const std::string& path : bins) {
    ReportDescriptor d;
    std::string error;
    const bool ok = parse_descriptor(furrow_test::read_bytes(path), d, error);
    if (!ok) print_message("%s: %s\n", path.c_str(), error.c_str());
    assert_true(ok);
    std::vector<PenReportLayout> pens;
    const bool pen_ok = find_pen_reports(d, pens, error);
    if (!pen_ok) print_message("%s: %s\n", path.c_str(), error.c_str());
    assert_true(pen_ok);
    if (!pens.empty()) ++with_pen;
  }
  print_message("%zu descriptors parsed, %d with a pen\n", bins.size(), with_pen);
  assert_true(with_pen >= 200);
}

// For every descriptor with a stylus collection: X, Y and Tip Pressure are found in the same
// report, at the bit position and with the logical maximum that the decoded text states.
static void stylus_fields_match_decoded_text(void** state) {
  (void)state;
  int descriptors = 0, checked = 0, without_axes = 0;
  for (const std::string& bin : furrow_test::files_with_suffix(hid_dir, ".hid.bin")) {
    const std::string txt = txt_of(bin);
    if (!std::filesystem::exists(txt)) continue;
    const hal_test::TxtDescriptor t = hal_test::parse_txt(txt);
    bool has_stylus = false, has_axes = false;
    for (const auto& e : t.inputs) {
      has_stylus |= e.in_stylus;
      has_axes |= stylus_usage(e) && e.usage == "X";
    }
    if (!has_stylus) continue;
    ReportDescriptor d;
    std::string error;
    assert_true(parse_descriptor(furrow_test::read_bytes(bin), d, error));
    std::vector<PenReportLayout> pens;
    assert_true(find_pen_reports(d, pens, error));
    if (!has_axes) {
      // A stylus collection with no position (a remote's battery report) is not a pen.
      assert_true(pens.empty());
      ++without_axes;
      continue;
    }
    ++descriptors;
    std::map<std::pair<int, std::string>, bool> seen;
    int found_xyp = 0;
    for (const auto& e : t.inputs) {
      if (!stylus_usage(e)) continue;
      if (seen[{e.report_id, e.usage}]) continue;  // the first of duplicates is the pen's
      seen[{e.report_id, e.usage}] = true;
      const PenReportLayout* layout = nullptr;
      for (const auto& l : pens)
        if (l.report_id == e.report_id) layout = &l;
      if (!layout) print_message("%s: no pen report %d\n", bin.c_str(), e.report_id);
      assert_non_null(layout);
      const PenField* f = field_of(*layout, e.usage);
      assert_non_null(f);
      if (!f->present || f->logical_max != e.logical_max || f->bit_offset != e.bit_offset || f->bit_size != e.bit_size)
        print_message("%s: report %d %s: found %d max %lld at %u/%u, text says max %lld at %u/%u\n", bin.c_str(),
                      e.report_id, e.usage.c_str(), f->present, (long long)f->logical_max, f->bit_offset, f->bit_size,
                      e.logical_max, e.bit_offset, e.bit_size);
      assert_true(f->present);
      assert_int_equal(f->logical_max, e.logical_max);
      assert_int_equal(f->logical_min, e.logical_min);
      assert_int_equal(f->bit_offset, e.bit_offset);
      assert_int_equal(f->bit_size, e.bit_size);
      if (e.usage == "X" || e.usage == "Y" || e.usage == "Tip Pressure") ++found_xyp;
      ++checked;
    }
    if (found_xyp < 3) print_message("%s: X, Y or Tip Pressure missing from the text\n", bin.c_str());
    assert_true(found_xyp >= 3);
    // The report length on the wire agrees with the text's bit count.
    for (const auto& l : pens) {
      auto it = t.input_bits.find(l.report_id);
      if (it == t.input_bits.end()) continue;
      assert_int_equal(l.report_bytes, (it->second + 7) / 8 + (t.uses_report_ids ? 1 : 0));
    }
  }
  print_message("%d stylus descriptors, %d pen fields checked against their text (%d stylus collections without axes)\n",
                descriptors, checked, without_axes);
  assert_true(descriptors >= 200);
}

// Reports built bit by bit from the text's layout decode to the values packed into them.
static void reports_decode_bit_exact(void** state) {
  (void)state;
  int reports = 0;
  for (const std::string& bin : furrow_test::files_with_suffix(hid_dir, ".hid.bin")) {
    const std::string txt = txt_of(bin);
    if (!std::filesystem::exists(txt)) continue;
    const hal_test::TxtDescriptor t = hal_test::parse_txt(txt);
    ReportDescriptor d;
    std::string error;
    assert_true(parse_descriptor(furrow_test::read_bytes(bin), d, error));
    std::vector<PenReportLayout> pens;
    assert_true(find_pen_reports(d, pens, error));
    for (const PenReportLayout& l : pens) {
      std::map<std::string, const hal_test::TxtElement*> el;
      for (const auto& e : t.inputs)
        if (e.report_id == l.report_id && stylus_usage(e) && !el.count(e.usage)) el[e.usage] = &e;
      if (!el.count("X") || !el.count("Y") || !el.count("Tip Pressure")) continue;
      for (int step = 0; step < 16; ++step) {
        std::vector<uint8_t> report(t.input_bits.at(l.report_id) / 8 + 1, 0);
        // Values over the whole range, both ends included; odd steps set the tip.
        auto value = [&](const hal_test::TxtElement* e) {
          const long long span = e->logical_max - e->logical_min;
          return e->logical_min + span * step / 15;
        };
        const long long x = value(el["X"]), y = value(el["Y"]), p = value(el["Tip Pressure"]);
        hal_test::pack_bits(report, el["X"]->bit_offset, el["X"]->bit_size, x);
        hal_test::pack_bits(report, el["Y"]->bit_offset, el["Y"]->bit_size, y);
        hal_test::pack_bits(report, el["Tip Pressure"]->bit_offset, el["Tip Pressure"]->bit_size, p);
        long long tx = 0;
        if (el.count("X Tilt")) {
          tx = value(el["X Tilt"]);
          hal_test::pack_bits(report, el["X Tilt"]->bit_offset, el["X Tilt"]->bit_size, tx);
        }
        const bool tip = step % 2 == 1;
        if (el.count("Tip Switch")) hal_test::pack_bits(report, el["Tip Switch"]->bit_offset, 1, tip);
        if (t.uses_report_ids) report.insert(report.begin(), uint8_t(l.report_id));
        assert_ptr_equal(match_pen_report(pens, report), &l);
        const PenReport r = decode_pen_report(l, report);
        assert_int_equal(r.x, x);
        assert_int_equal(r.y, y);
        assert_int_equal(r.pressure, p);
        if (el.count("X Tilt")) assert_int_equal(r.tilt_x, tx);
        if (el.count("Tip Switch")) assert_int_equal(r.tip_switch, tip);
        ++reports;
      }
    }
  }
  print_message("%d reports decoded\n", reports);
  assert_true(reports > 3000);
}

static void bit_extraction(void** state) {
  (void)state;
  const std::vector<uint8_t> data{0xb4, 0x5a, 0xf0, 0x0f, 0x81, 0x7e, 0xff, 0x01};
  // Little-endian bit order: bit 0 is the low bit of byte 0.
  assert_int_equal(extract_bits(data, 0, 8), 0xb4);
  assert_int_equal(extract_bits(data, 2, 3), (0xb4 >> 2) & 7);
  // Crossing byte boundaries: 12 bits from bit 4.
  assert_int_equal(extract_bits(data, 4, 12), (0x5ab4 >> 4) & 0xfff);
  // 24 bits at an odd offset, and a full 32-bit field crossing five bytes.
  assert_int_equal(extract_bits(data, 3, 24), (0x0ff05ab4u >> 3) & 0xffffff);
  const uint64_t wide = 0x7e810ff05ab4ull;
  assert_int_equal(extract_bits(data, 5, 32), uint32_t(wide >> 5));
  assert_int_equal(extract_bits(data, 0, 32), 0x0ff05ab4u);
  // Signed fields: sign-extended from their own width.
  assert_int_equal(extract_signed_bits(data, 0, 8), int8_t(0xb4));
  assert_int_equal(extract_signed_bits(data, 8, 4), -6);  // 0xa
  assert_int_equal(extract_signed_bits(data, 12, 4), 5);
  assert_int_equal(extract_signed_bits(data, 48, 16), int16_t(0x01ff));
  assert_int_equal(extract_signed_bits(data, 32, 32), int32_t(0x01ff7e81u));
  // Past the end reads as zero.
  assert_int_equal(extract_bits(data, 60, 16), 0);
}

static bool parse_hex(const std::vector<uint8_t>& bytes, std::string& error) {
  ReportDescriptor d;
  if (!parse_descriptor(bytes, d, error)) return false;
  std::vector<PenReportLayout> pens;
  return find_pen_reports(d, pens, error);
}

static void malformed_descriptors(void** state) {
  (void)state;
  std::string e;
  // Truncated: Logical Maximum with two data bytes announced, one given.
  assert_false(parse_hex({0x05, 0x0d, 0x26, 0xff}, e));
  assert_non_null(strstr(e.c_str(), "truncated"));
  // Pop without Push.
  assert_false(parse_hex({0x05, 0x01, 0xb4}, e));
  assert_non_null(strstr(e.c_str(), "Pop without Push"));
  // Push deeper than the stack.
  assert_false(parse_hex({0xa4, 0xa4, 0xa4, 0xa4, 0xa4}, e));
  // A long item (none is defined).
  assert_false(parse_hex({0x05, 0x0d, 0xfe, 0x02, 0x10, 0x00, 0x00}, e));
  assert_non_null(strstr(e.c_str(), "long item"));
  assert_false(parse_hex({0xfe, 0x05}, e));
  // Report ID 0, End Collection without Collection, a collection left open.
  assert_false(parse_hex({0x85, 0x00}, e));
  assert_false(parse_hex({0xc0}, e));
  assert_false(parse_hex({0x05, 0x0d, 0x09, 0x02, 0xa1, 0x01}, e));
  assert_non_null(strstr(e.c_str(), "left open"));
  // Report Size beyond any report.
  assert_false(parse_hex({0x76, 0x00, 0x10}, e));
  // Pen fields of 0 or more than 32 bits cannot be decoded.
  const std::vector<uint8_t> pen_prefix{0x05, 0x0d, 0x09, 0x02, 0xa1, 0x01, 0x09, 0x20, 0xa1, 0x00,
                                        0x09, 0x42, 0x15, 0x00, 0x25, 0x01, 0x75, 0x01, 0x95, 0x01, 0x81, 0x02,
                                        0x75, 0x07, 0x81, 0x03, 0x05, 0x01, 0x09, 0x30, 0x09, 0x31, 0x27, 0xff,
                                        0xff, 0x00, 0x00};
  for (uint8_t size : {uint8_t(0), uint8_t(33), uint8_t(40)}) {
    std::vector<uint8_t> d = pen_prefix;
    d.insert(d.end(), {0x75, size, 0x95, 0x02, 0x81, 0x02, 0xc0, 0xc0});
    assert_false(parse_hex(d, e));
    assert_non_null(strstr(e.c_str(), "bits wide"));
  }
  // ... and the same descriptor with 16-bit axes is a pen.
  std::vector<uint8_t> good = pen_prefix;
  good.insert(good.end(), {0x75, 0x10, 0x95, 0x02, 0x81, 0x02, 0xc0, 0xc0});
  ReportDescriptor d;
  assert_true(parse_descriptor(good, d, e));
  std::vector<PenReportLayout> pens;
  assert_true(find_pen_reports(d, pens, e));
  assert_int_equal(pens.size(), 1);
  assert_int_equal(pens[0].x.bit_offset, 8);
  assert_int_equal(pens[0].y.bit_offset, 24);
  assert_int_equal(pens[0].x.logical_max, 65535);  // unsigned: the minimum is not negative
  // Every truncation of every real descriptor fails cleanly or parses (never crashes).
  int truncated = 0;
  for (const std::string& bin : furrow_test::files_with_suffix(hid_dir, ".hid.bin")) {
    const auto bytes = furrow_test::read_bytes(bin);
    for (size_t n = 1; n < bytes.size(); n += 7) {
      std::vector<uint8_t> part(bytes.begin(), bytes.begin() + long(n));
      std::string err;
      if (!parse_hex(part, err)) {
        assert_false(err.empty());
        ++truncated;
      }
    }
  }
  assert_true(truncated > 1000);
}

// The pen sample of a report: proximity, eraser end, buttons.
static void report_to_sample(void** state) {
  (void)state;
  // Huion H1161 (report 8): tip, barrel, pick, 3 pad bits, in range, pad; X, Y 24 bits; pressure 16; tilts 8.
  const std::string bin = hid_dir + "/Huion_H1161__0003:256C:006D.0008.hid.bin";
  ReportDescriptor d;
  std::string e;
  assert_true(parse_descriptor(furrow_test::read_bytes(bin), d, e));
  std::vector<PenReportLayout> pens;
  assert_true(find_pen_reports(d, pens, e));
  assert_int_equal(pens.size(), 1);
  const PenReportLayout& l = pens[0];
  assert_int_equal(l.report_id, 8);
  assert_int_equal(l.x.logical_max, 55880);
  assert_int_equal(l.y.logical_max, 34925);
  assert_int_equal(l.pressure.logical_max, 8191);
  assert_int_equal(l.tilt_x.logical_min, -60);
  const PenDeviceInfo info = pen_device_info(l, "Huion H1161");
  // 55880 units over 11.000 inch = 200 units per mm... 5080 per inch.
  assert_int_equal(info.x.resolution, 200);
  assert_int_equal(info.tilt_x.resolution, 1);
  std::vector<uint8_t> r(l.report_bytes, 0);
  r[0] = 8;
  r[1] = 0x01 | 0x02 | 0x40;  // tip, barrel, in range
  hal_test::pack_bits(r, 8 + 8, 24, 12345);
  hal_test::pack_bits(r, 8 + 32, 24, 23456);
  hal_test::pack_bits(r, 8 + 56, 16, 4000);
  hal_test::pack_bits(r, 8 + 72, 8, -20);
  hal_test::pack_bits(r, 8 + 80, 8, 33);
  PenSample s = pen_sample(l, decode_pen_report(l, r), 777);
  assert_int_equal(s.t_us, 777);
  assert_int_equal(s.x, 12345);
  assert_int_equal(s.y, 23456);
  assert_int_equal(s.pressure, 4000);
  assert_int_equal(s.tilt_x, -20);
  assert_int_equal(s.tilt_y, 33);
  assert_true(s.in_proximity);
  assert_true(s.tip_down);
  assert_int_equal(s.buttons, button_stylus);
  assert_int_equal(int(s.tool), int(PenTool::pen));
  r[1] = 0;  // out of range
  s = pen_sample(l, decode_pen_report(l, r), 778);
  assert_false(s.in_proximity);
  assert_false(s.tip_down);
  // A report of another ID is not a pen report; a short one reads zero-padded.
  r[0] = 9;
  assert_null(match_pen_report(pens, r));
  const std::vector<uint8_t> short_report{8, 0x41};
  assert_ptr_equal(match_pen_report(pens, short_report), &l);
  const PenReport sr = decode_pen_report(l, short_report);
  assert_true(sr.tip_switch);
  assert_int_equal(sr.x, 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(bit_extraction),
      cmocka_unit_test(every_descriptor_parses),
      cmocka_unit_test(stylus_fields_match_decoded_text),
      cmocka_unit_test(reports_decode_bit_exact),
      cmocka_unit_test(malformed_descriptors),
      cmocka_unit_test(report_to_sample),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
