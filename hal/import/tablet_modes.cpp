// hid-recorder files of tablets in a vendor mode: which mode the recording shows, its parameters
// from the recorded string descriptors or the tablet's facts.
#include <cmath>

#include "hal/import/detail.hpp"
#include "hal/import/import.hpp"
#include "hal/import/yaml.hpp"

namespace furrow::hal::import {
namespace {

// Whether the recording holds reports of the mode (`ids_seen`: how many reports of each report
// ID): raw report IDs its rules take, or IDs its descriptor declares. A mode whose parameters are
// only assumed must carry at least half the reports: one stray report of a mode's ID in a
// tablet's own stream (the H850S has one) must not turn the whole stream into that mode.
bool mode_in_recording(const tablets::ReadyMode& m, const std::vector<uint32_t>& ids_seen) {
  std::vector<bool> ids(256, false);
  for (const hid::ReportRule& r : m.rules) ids[r.report_id] = true;
  hid::ReportDescriptor d;
  std::string e;
  if (!hid::parse_descriptor(m.descriptor, d, e)) return false;
  for (const hid::ReportInfo& r : d.reports)
    if (r.kind == hid::MainKind::input) ids[r.id] = true;
  uint64_t mine = 0, all = 0;
  for (size_t id = 0; id < ids_seen.size(); ++id) {
    all += ids_seen[id];
    if (ids[id]) mine += ids_seen[id];
  }
  return m.assumed ? mine > 0 && 2 * mine >= all : mine > 0;
}

const yaml::Node* at(const yaml::Node& root, std::string_view a, std::string_view b) {
  const yaml::Node* n = root.get(a);
  return n && n->is_mapping() ? n->get(b) : nullptr;
}

bool number_of(const yaml::Node* n, double& out) {
  if (!n || !n->is_scalar() || n->scalar.empty()) return false;
  char* end = nullptr;
  out = std::strtod(n->scalar.c_str(), &end);
  return end && *end == '\0' && std::isfinite(out) && out > 0 && out < 1e7;
}

}  // namespace

bool parse_tablet_facts(std::string_view text, std::map<std::string, int64_t>& out, std::string& error) {
  yaml::Node root;
  if (!yaml::parse(text, root, error)) return false;
  if (!root.is_mapping()) return error = "not a mapping of tablet facts", false;
  double width = 0, height = 0, resolution = 0, levels = 0;
  const bool area = number_of(at(root, "working_area", "resolution"), resolution);
  if (area && number_of(at(root, "working_area", "width"), width)) out["x_max"] = std::llround(width * resolution);
  if (area && number_of(at(root, "working_area", "height"), height)) out["y_max"] = std::llround(height * resolution);
  if (area) out["resolution"] = std::llround(resolution);
  if (number_of(at(root, "pen", "pressure_levels"), levels)) out["pressure_max"] = std::llround(levels) - 1;
  return true;
}

namespace detail {

bool recorded_tablet_reports(std::span<const uint8_t> descriptor, uint16_t vendor, uint16_t product,
                             const std::vector<uint32_t>& ids_seen, const ImportOptions& options, hid::TabletReports& out,
                             std::string& note, std::string& error) {
  const tablets::Tablet* t = options.tablets ? options.tablets->find(vendor, product) : nullptr;
  // Recorded string descriptors are what the tablet said; facts stand in only without them.
  tablets::ModeSearch how;
  tablets::StringReader& read = how.read_string;
  if (options.string_descriptors)
    read = [&](int index, std::vector<uint8_t>& bytes) {
      const auto it = options.string_descriptors->find(index);
      if (it == options.string_descriptors->end()) return false;
      bytes = it->second;
      return true;
    };
  how.facts = options.string_descriptors ? nullptr : options.facts ? &*options.facts : nullptr;
  how.accept = [&](const tablets::ReadyMode& m) { return mode_in_recording(m, ids_seen); };
  tablets::ReadyMode ready;
  if (t && tablets::first_ready_mode(*options.tablets, *t, how, ready)) {
    std::string e;
    if (!hid::read_tablet_reports(descriptor, ready.descriptor, ready.rules, out, e)) return error = "report descriptor: " + e, false;
    const tablets::ModeSwitch& m = *ready.mode;
    note = t->name + ": vendor mode " + m.name + ", parameters from " +
           (m.string_descriptor == 0 ? std::string("the template itself")
            : read                   ? "string descriptor " + std::to_string(m.string_descriptor)
            : ready.assumed ? std::string("the mode's defaults (neither string descriptors nor facts recorded: positions "
                                          "keep their scale, not the tablet's size)")
                            : std::string("the tablet's facts"));
    return true;
  }
  if (!hid::read_tablet_reports(descriptor, {}, {}, out, error)) return error = "report descriptor: " + error, false;
  return true;
}

}  // namespace detail
}  // namespace furrow::hal::import
