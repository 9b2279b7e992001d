// libFuzzer: the vendor-mode path. Input: a template (report-descriptor hex with placeholders and
// '@' rules; also read as a tablets file and as probe.txt lines), a 0 byte, a string descriptor
// (its bytes up to the next 0 byte), then reports, each a length byte and that many bytes. The
// template is filled with parameters read from the string descriptor, and the switched decoder
// reads the reports.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "hal/hid/hid.hpp"
#include "hal/tablets/tablets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace furrow::hal;
  const uint8_t* end = data + size;
  const uint8_t* zero = static_cast<const uint8_t*>(std::memchr(data, 0, size));
  const std::string_view text(reinterpret_cast<const char*>(data), size_t((zero ? zero : end) - data));
  const uint8_t* sd_begin = zero ? zero + 1 : end;
  const uint8_t* sd_end = sd_begin < end ? static_cast<const uint8_t*>(std::memchr(sd_begin, 0, size_t(end - sd_begin))) : nullptr;
  if (!sd_end) sd_end = end;
  const std::vector<uint8_t> answer(sd_begin, sd_end);

  tablets::Database db;
  std::string error;
  (void)db.parse(text, "fuzz.tablet", error, "/nonexistent");
  (void)tablets::parse_string_descriptors(text);

  tablets::ModeSwitch m;
  m.name = "fuzz";
  m.string_descriptor = 200;
  m.min_length = 4;
  m.reject_text = true;
  m.params = {{"x_max", 2, 3}, {"y_max", 5, 3}, {"pressure_max", 8, 2}, {"resolution", 10, 2}};
  m.report_descriptor_template = std::string(text);
  const tablets::StringReader read = [&](int, std::vector<uint8_t>& out) {
    out = answer;
    return !out.empty();
  };
  tablets::ReadyMode ready;
  if (!tablets::prepare_mode(m, read, nullptr, ready, error)) return 0;
  hid::TabletReports reports;
  if (!hid::read_tablet_reports(ready.descriptor, ready.descriptor, ready.rules, reports, error)) return 0;
  hid::PenDecoder dec;
  if (!dec.init(std::move(reports), "fuzz", error)) return 0;
  PenSample s;
  std::vector<PadEvent> pad;
  int64_t t = 0;
  for (const uint8_t* p = sd_end + (sd_end < end ? 1 : 0); p < end;) {
    const size_t len = *p++;
    const size_t take = len < size_t(end - p) ? len : size_t(end - p);
    const std::span<const uint8_t> report(p, take);
    (void)dec.decode(report, t += 1000, s);
    (void)dec.ranges_from(report);
    std::vector<uint8_t> copy(report.begin(), report.end());
    (void)hid::apply_report_rules(ready.rules, copy);
    p += take;
  }
  (void)dec.lost(t + 1, s);
  dec.take_pad_events(pad);
  return 0;
}
