// Report rules (raw vendor-mode reports into a template's layout) and the union of an interface's
// own descriptor with a switched one.
#include <algorithm>
#include <array>

#include "hal/hid/hid.hpp"

namespace furrow::hal::hid {
namespace {

void reorder(const std::vector<uint8_t>& order, std::vector<uint8_t>& r) {
  std::array<uint8_t, 256> small;  // no zeroing: only r.size() bytes are read
  std::vector<uint8_t> large;
  uint8_t* raw = small.data();
  if (r.size() > small.size()) {
    large = r;
    raw = large.data();
  } else {
    std::copy(r.begin(), r.end(), small.begin());
  }
  for (size_t i = 0; i < order.size() && i < r.size(); ++i) r[i] = order[i] < r.size() ? raw[order[i]] : 0;
}

// The input report IDs a descriptor declares.
std::vector<uint8_t> input_ids(const ReportDescriptor& d) {
  std::vector<uint8_t> ids;
  for (const ReportInfo& r : d.reports)
    if (r.kind == MainKind::input) ids.push_back(r.id);
  return ids;
}

bool read_one(std::span<const uint8_t> bytes, ReportDescriptor& d, std::vector<PenReportLayout>& pens,
              std::vector<PadReportLayout>& pads, std::string& error) {
  if (!parse_descriptor(bytes, d, error) || !find_pen_reports(d, pens, error)) return false;
  find_pad_reports(d, pens, pads);
  return true;
}

}  // namespace

bool apply_report_rules(std::span<const ReportRule> rules, std::vector<uint8_t>& r) {
  bool applied = false;
  for (const ReportRule& rule : rules) {
    if (r.empty() || r[0] != rule.report_id) continue;
    const bool has_byte = rule.byte < r.size();
    switch (rule.op) {
      case ReportRule::Op::subreport:
        if (!has_byte || r[rule.byte] != rule.value) continue;
        r[0] = rule.to;
        break;
      case ReportRule::Op::bytes:
        reorder(rule.order, r);
        break;
      case ReportRule::Op::xor_mask:
        if (has_byte) r[rule.byte] ^= rule.value;
        break;
      case ReportRule::Op::negate:
        if (has_byte) r[rule.byte] = uint8_t(-r[rule.byte]);
        break;
      case ReportRule::Op::map_value:
        if (!has_byte || r[rule.byte] != rule.value) continue;
        r[rule.byte] = rule.to;
        break;
    }
    applied = true;
  }
  return applied;
}

bool read_tablet_reports(std::span<const uint8_t> descriptor, std::span<const uint8_t> switched,
                         std::vector<ReportRule> rules, TabletReports& out, std::string& error) {
  out = TabletReports{};
  ReportDescriptor own;
  if (!read_one(descriptor, own, out.pens, out.pads, error)) return false;
  if (switched.empty()) return true;
  ReportDescriptor sw;
  TabletReports s;
  if (!read_one(switched, sw, s.pens, s.pads, error)) return error = "switched report descriptor: " + error, false;
  // The switched descriptor declares the vendor mode's reports; the interface's own descriptor
  // still describes the others (a recording may hold reports of both modes).
  const std::vector<uint8_t> declared = input_ids(sw);
  auto redeclared = [&](uint8_t id) { return std::find(declared.begin(), declared.end(), id) != declared.end(); };
  for (const PenReportLayout& l : out.pens)
    if (!redeclared(l.report_id)) s.pens.push_back(l);
  for (const PadReportLayout& l : out.pads)
    if (!redeclared(l.report_id)) s.pads.push_back(l);
  s.rules = std::move(rules);
  out = std::move(s);
  return true;
}

}  // namespace furrow::hal::hid
