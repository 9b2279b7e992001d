// Pen input: how fast reports and frames decode, and what the HAL adds to each sample's way
// from the device to the gesture layer.
//
//   reports/s   HID pen reports (the Huion H1161's real descriptor, report 8) through the field
//               map decoder, beside a naive decoder that walks the descriptor's fields bit by bit
//               for every report (what a parser without a precomputed pen map would do).
//   frames/s    evdev frames of the five real evemu recordings through the tablet state machine.
//   latency     per sample, the HAL's own work between "bytes read" and "sample handed over":
//               HID decode + pen processing, and evdev state machine + pen processing (µs).
//   vendor mode the Huion New 1060 Plus's real raw reports (UC-Logic v2, DIGImend recording)
//               through PenDecoder with the uclogic-v2 template and its report rules, beside the
//               same reports rewritten beforehand through the template without rules.
// Each measurement is repeated; medians are printed, with the naive/fast ratio per repetition.
//
// Usage: bench_hal [repetitions]   (default 9)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "hal/evdev/evdev.hpp"
#include "hal/hid/hid.hpp"
#include "hal/import/import.hpp"
#include "hal/process/process.hpp"
#include "hal/tablets/tablets.hpp"
#include "tests/support/files.hpp"
#include "tests/support/hal_input.hpp"

using namespace furrow::hal;
using clock_type = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

// The reference: for each report, every input field of the descriptor is visited and each of
// its elements extracted bit by bit; the pen usages are picked out by name.
hid::PenReport naive_decode(const hid::ReportDescriptor& d, const std::vector<uint8_t>& report) {
  hid::PenReport r;
  const uint8_t id = report[0];
  for (const hid::Field& f : d.fields) {
    if (f.kind != hid::MainKind::input || f.report_id != id || !f.is_variable()) continue;
    for (uint32_t e = 0; e < f.count && e < f.usages.size(); ++e) {
      uint64_t v = 0;
      for (uint32_t b = 0; b < f.bit_size && b < 32; ++b) {
        const uint32_t bit = 8 + f.bit_offset + e * f.bit_size + b;
        if (bit / 8 < report.size() && (report[bit / 8] >> (bit % 8) & 1)) v |= uint64_t(1) << b;
      }
      int32_t s = int32_t(v);
      if (f.is_signed() && f.bit_size < 32 && (v >> (f.bit_size - 1) & 1)) s = int32_t(v | ~((uint64_t(1) << f.bit_size) - 1));
      switch (f.usages[e]) {
        case hid::usage_x: r.x = s; break;
        case hid::usage_y: r.y = s; break;
        case hid::usage_tip_pressure: r.pressure = s; break;
        case hid::usage_x_tilt: r.tilt_x = s; break;
        case hid::usage_y_tilt: r.tilt_y = s; break;
        case hid::usage_tip_switch: r.tip_switch = s != 0; break;
        case hid::usage_in_range: r.in_range = s != 0; break;
        default: break;
      }
    }
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 9;
  const std::string data = FURROW_SHARED_DATA;

  // Reports: the real drag recording's motion packed into the H1161's report 8.
  const std::string bin = furrow_test::read_file(data + "/hid/Huion_H1161__0003:256C:006D.0008.hid.bin");
  const std::vector<uint8_t> desc(bin.begin(), bin.end());
  hid::ReportDescriptor d;
  std::vector<hid::PenReportLayout> pens;
  std::string e;
  if (!hid::parse_descriptor(desc, d, e) || !hid::find_pen_reports(d, pens, e) || pens.empty()) {
    std::fprintf(stderr, "bench_hal: %s\n", e.c_str());
    return 1;
  }
  const hid::PenReportLayout& l = pens[0];
  import::Imported motion;
  if (!import::import_file(data + "/evemu/Wacom_Intuos4_6x9.stylus-drag.events", {}, motion, e)) {
    std::fprintf(stderr, "bench_hal: %s\n", e.c_str());
    return 1;
  }
  std::vector<std::vector<uint8_t>> reports;
  for (const PenSample& s : motion.recording.samples) {
    std::vector<uint8_t> r(l.report_bytes, 0);
    r[0] = l.report_id;
    auto put = [&](const hid::PenField& f, uint32_t v) {
      for (uint32_t b = 0; b < f.bit_size; ++b)
        if (v >> b & 1) r[1 + (f.bit_offset + b) / 8] |= uint8_t(1u << ((f.bit_offset + b) % 8));
    };
    put(l.x, uint32_t(s.x));
    put(l.y, uint32_t(s.y));
    put(l.pressure, uint32_t(s.pressure * 4));
    put(l.tip_switch, s.tip_down);
    put(l.in_range, 1);
    reports.push_back(r);
  }
  const int passes = 2000;  // ~700k reports per repetition
  std::vector<double> fast_rate, naive_rate, ratio;
  int64_t sink = 0;
  for (int rep = 0; rep < reps; ++rep) {
    auto t0 = clock_type::now();
    for (int p = 0; p < passes; ++p)
      for (const auto& r : reports) sink += hid::decode_pen_report(l, r).x;
    const double fast = double(passes) * reports.size() / seconds_since(t0);
    t0 = clock_type::now();
    for (int p = 0; p < passes / 10; ++p)
      for (const auto& r : reports) sink += naive_decode(d, r).x;
    const double naive = double(passes / 10) * reports.size() / seconds_since(t0);
    fast_rate.push_back(fast);
    naive_rate.push_back(naive);
    ratio.push_back(fast / naive);
  }

  // evdev frames: all five recordings' events through the state machine.
  struct Stream {
    evdev::DeviceDescription desc;
    std::vector<evdev::InputEvent> events;
  };
  std::vector<Stream> streams;
  const std::string intuos = furrow_test::read_file(data + "/evemu/Wacom_Intuos4_6x9_Pen.desc");
  for (const char* name : {"UC-LOGIC_Tablet_WP5540U_Pen.events", "Wacom_Cintiq_12WX.events", "Wacom_Intuos4_6x9.stylus-drag.events",
                           "Wacom_Intuos4_6x9.stylus-move.events", "Wacom_Intuos4_6x9.stylus-tap.events"}) {
    const std::string text = furrow_test::read_file(data + "/evemu/" + name);
    Stream s;
    const bool separate = std::string(name).find("Intuos4") != std::string::npos;
    if (!import::parse_evemu_description(separate ? intuos : text, s.desc, e)) return 1;
    if (!import::parse_evemu_events(text, s.events, e)) return 1;
    streams.push_back(std::move(s));
  }
  std::vector<double> frame_rate, evdev_latency, hid_latency;
  for (int rep = 0; rep < reps; ++rep) {
    int64_t frames = 0;
    auto t0 = clock_type::now();
    for (int p = 0; p < 200; ++p)
      for (const Stream& s : streams) {
        evdev::TabletState st(s.desc);
        PenSample out;
        for (const auto& ev : s.events) frames += st.feed(ev, out);
      }
    frame_rate.push_back(double(frames) / seconds_since(t0));

    // Per-sample work of the whole HAL path: state machine (or decoder) plus pen processing.
    int64_t samples = 0;
    std::vector<PenSample> out;
    out.reserve(4096);
    t0 = clock_type::now();
    for (int p = 0; p < 200; ++p)
      for (const Stream& s : streams) {
        evdev::TabletState st(s.desc);
        process::PenProcessor proc(evdev::pen_device_info(s.desc), process::ProcessOptions{});
        PenSample ps;
        out.clear();
        for (const auto& ev : s.events)
          if (st.feed(ev, ps)) proc.feed(ps, ps.t_us, out), ++samples;
      }
    evdev_latency.push_back(seconds_since(t0) * 1e6 / double(samples));

    samples = 0;
    hid::PenDecoder dec;
    dec.init(desc, "H1161", e);
    process::PenProcessor proc(dec.info(), process::ProcessOptions{});
    t0 = clock_type::now();
    for (int p = 0; p < 500; ++p) {
      out.clear();
      for (const auto& r : reports) {
        PenSample ps;
        if (dec.decode(r, samples, ps)) proc.feed(ps, ps.t_us, out), ++samples;
      }
    }
    hid_latency.push_back(seconds_since(t0) * 1e6 / double(samples));
  }

  // Vendor mode: the cost of the report rules on the decoder's path.
  std::vector<std::vector<uint8_t>> raw, rewritten;
  hid::TabletReports with_rules, without_rules;
  {
    tablets::Database db;
    if (!db.load_directory(tablets::default_directory(), e)) std::fprintf(stderr, "bench_hal: %s\n", e.c_str());
    const tablets::Tablet* t = db.find(0x256c, 0x006e);
    std::map<std::string, int64_t> facts{{"x_max", 50800}, {"y_max", 31750}, {"pressure_max", 8191}, {"resolution", 5080}};
    tablets::ReadyMode ready;
    if (!t || !tablets::prepare_mode(db.modes(*t).front(), nullptr, &facts, ready, e) ||
        !hid::read_tablet_reports({}, ready.descriptor, ready.rules, with_rules, e) ||
        !hid::read_tablet_reports(ready.descriptor, {}, {}, without_rules, e)) {
      std::fprintf(stderr, "bench_hal: uclogic-v2: %s\n", e.c_str());
      return 1;
    }
    raw = hal_test::hid_recorder_reports(furrow_test::read_file(data + "/digimend/Huion_New_1060_Plus/pen_coords.hidrec"));
    for (std::vector<uint8_t> r : raw) {
      hid::apply_report_rules(ready.rules, r);
      rewritten.push_back(r);
    }
  }
  std::vector<double> rules_rate, plain_rate, rules_ratio;
  for (int rep = 0; rep < reps; ++rep) {
    auto rate = [&](hid::TabletReports layout, const std::vector<std::vector<uint8_t>>& in) {
      hid::PenDecoder dec;
      dec.init(std::move(layout), "1060", e);
      PenSample ps;
      int64_t n = 0;
      const auto t0 = clock_type::now();
      for (int p = 0; p < 200; ++p)
        for (const auto& r : in) n += dec.decode(r, n, ps), sink += ps.x;
      return double(n) / seconds_since(t0);
    };
    rules_rate.push_back(rate(with_rules, raw));
    plain_rate.push_back(rate(without_rules, rewritten));
    rules_ratio.push_back(plain_rate.back() / rules_rate.back());
  }

  std::printf("bench_hal: %d repetitions (medians)\n", reps);
  std::printf("HID pen reports decoded:  %.1f M/s   naive field walk: %.2f M/s   ratio %.1fx\n", median(fast_rate) / 1e6,
              median(naive_rate) / 1e6, median(ratio));
  std::printf("evdev frames decoded:     %.1f M/s (%zu recordings, state machine)\n", median(frame_rate) / 1e6, streams.size());
  std::printf("HAL work per sample:      HID decode + processing %.3f us, evdev frame + processing %.3f us\n",
              median(hid_latency), median(evdev_latency));
  std::printf("vendor mode (UC-Logic v2): %.1f M reports/s with the rules, %.1f M/s rewritten beforehand, ratio %.2fx\n",
              median(rules_rate) / 1e6, median(plain_rate) / 1e6, median(rules_ratio));
  std::printf("(sink %lld)\n", static_cast<long long>(sink % 10));
  return 0;
}
