// The reconnect loop the hidapi and libusb backends share (hid::ReconnectingSource), driven by a
// stand-in device that speaks the real Huion H1161 report descriptor: reports become samples, an
// unplug mid-stroke ends the stroke with a synthesized pen-up, and the device is looked for once a
// second until it is back.
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "hal/hid/hid.hpp"
#include "tests/support/hal_input.hpp"

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::hal;

static const std::string huion = std::string(FURROW_SHARED_DATA) + "/hid/Huion_H1161__0003:256C:006D.0008.hid.bin";

struct Layout {
  hal_test::TxtDescriptor txt;
  std::map<std::string, hal_test::TxtElement> el;  // the stylus fields of the pen report
  int id = -1;
};

static const Layout& layout() {
  static const Layout l = [] {
    Layout r;
    r.txt = hal_test::parse_txt(huion.substr(0, huion.size() - 4) + ".txt");
    for (const auto& e : r.txt.inputs)
      if (e.in_stylus && r.id < 0 && e.usage == "X" && e.page == "Desktop") r.id = e.report_id;
    for (const auto& e : r.txt.inputs)
      if (e.in_stylus && e.report_id == r.id && !r.el.count(e.usage)) r.el.emplace(e.usage, e);
    return r;
  }();
  return l;
}

// A pen report of the H1161, packed from the layout its .hid.txt states.
static std::vector<uint8_t> report(long long x, long long y, long long pressure, bool tip) {
  const Layout& l = layout();
  std::vector<uint8_t> r((l.txt.input_bits.at(l.id) + 7) / 8 + 1, 0);
  const auto at = [&](const char* u) { return &l.el.at(u); };
  hal_test::pack_bits(r, at("X")->bit_offset, at("X")->bit_size, x);
  hal_test::pack_bits(r, at("Y")->bit_offset, at("Y")->bit_size, y);
  hal_test::pack_bits(r, at("Tip Pressure")->bit_offset, at("Tip Pressure")->bit_size, pressure);
  hal_test::pack_bits(r, at("Tip Switch")->bit_offset, 1, tip);
  hal_test::pack_bits(r, at("In Range")->bit_offset, 1, 1);
  r.resize((l.txt.input_bits.at(l.id) + 7) / 8);
  if (l.txt.uses_report_ids) r.insert(r.begin(), uint8_t(l.id));
  return r;
}

class FakeTablet final : public hid::ReconnectingSource {
 public:
  bool plugged = true;
  int opens = 0, attempts = 0, closes = 0;
  std::deque<std::vector<uint8_t>> pending;
  bool unplug_after_pending = false;

 protected:
  bool open_device(hid::PenDecoder& decoder, std::string& error) override {
    ++attempts;
    if (!plugged) return error = "fake: no tablet", false;
    ++opens;
    return decoder.init(furrow_test::read_bytes(huion), "Huion H1161 (stand-in)", error);
  }
  bool read_reports(const ReportSink& sink) override {
    int64_t t = 1000;
    while (!pending.empty()) {
      sink(pending.front(), t += 5000);
      pending.pop_front();
    }
    return !(unplug_after_pending || !plugged);
  }
  void close_device() override { ++closes; }
  std::string device_name() const override { return "fake"; }
};

static void reports_unplug_and_reconnect(void** state) {
  (void)state;
  FakeTablet t;
  t.plugged = false;
  std::string e;
  assert_false(t.connect(e));
  assert_string_equal(e.c_str(), "fake: no tablet");
  t.plugged = true;
  assert_true(t.connect(e));
  const PenDeviceInfo info = t.info();
  assert_true(info.x.max == layout().el.at("X").logical_max);
  assert_true(info.pressure.max == layout().el.at("Tip Pressure").logical_max);

  // A stroke: hover, press, draw.
  t.pending = {report(1000, 2000, 0, false), report(1010, 2010, 900, true), report(1200, 2100, 1500, true)};
  std::vector<PenSample> out;
  assert_int_equal(int(t.read(out, 0)), int(SourceState::active));
  assert_int_equal(out.size(), 3);
  assert_true(out[1].tip_down && out[2].tip_down && out[2].in_proximity);
  assert_int_equal(out[2].x, 1200);
  assert_int_equal(out[2].pressure, 1500);

  // Unplugged mid-stroke: the stroke ends with a pen-up where the pen was.
  out.clear();
  t.plugged = false;
  assert_int_equal(int(t.read(out, 10000000)), int(SourceState::disconnected));
  assert_int_equal(out.size(), 1);
  assert_false(out[0].tip_down);
  assert_false(out[0].in_proximity);
  assert_int_equal(out[0].x, 1200);
  assert_int_equal(t.closes, 1);
  assert_string_equal(t.error().c_str(), "fake: tablet unplugged; waiting for it to come back");

  // Looked for once a second, never more often; the message stays while it is away.
  const int before = t.attempts;
  out.clear();
  for (int64_t now = 10000000; now < 10000000 + hid::ReconnectingSource::retry_us; now += 100000)
    assert_int_equal(int(t.read(out, now)), int(SourceState::disconnected));
  assert_int_equal(t.attempts, before);
  assert_int_equal(int(t.read(out, 11000000)), int(SourceState::disconnected));
  assert_int_equal(t.attempts, before + 1);
  assert_true(out.empty());
  assert_string_equal(t.error().c_str(), "fake: tablet unplugged; waiting for it to come back");

  // Back: the next try opens it, the reports of the same read() come through.
  t.plugged = true;
  t.pending = {report(3000, 4000, 700, true)};
  assert_int_equal(int(t.read(out, 11500000)), int(SourceState::disconnected));
  assert_int_equal(int(t.read(out, 12000000)), int(SourceState::active));
  assert_int_equal(t.opens, 2);
  assert_true(t.error().empty());
  assert_true(t.info() == info);
  assert_int_equal(out.size(), 1);
  assert_true(out[0].tip_down);
  assert_int_equal(out[0].x, 3000);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(reports_unplug_and_reconnect),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
