// Regression check of the HID parser on every real descriptor in shared/data/hid: the parse
// (fields, collections, reports) and the pen reports found must stay what they were when the
// reference, tests/hid_corpus.ref, was written.
//
//   test_hid_corpus                 compares with the reference
//   test_hid_corpus --write FILE    writes a reference from the code as built
//
// The parse is compared by a 64-bit FNV-1a digest of its full text dump; the pen reports by
// their text, one line per report, so a difference shows which report and field changed.
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "hal/hid/hid.hpp"
#include "tests/support/files.hpp"

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::hal::hid;

static const std::string hid_dir = std::string(FURROW_SHARED_DATA) + "/hid";
static const std::string reference_path = std::string(FURROW_SOURCE_DIR) + "/tests/hid_corpus.ref";

static uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

static std::string dump_parse(const ReportDescriptor& d) {
  std::string s = "ids " + std::to_string(d.uses_report_ids) + "\n";
  char b[256];
  for (const Collection& c : d.collections) {
    std::snprintf(b, sizeof b, "c %08x %u %d\n", c.usage, unsigned(c.type), c.parent);
    s += b;
  }
  for (const ReportInfo& r : d.reports) {
    std::snprintf(b, sizeof b, "r %d %u %u\n", int(r.kind), unsigned(r.id), r.bits);
    s += b;
  }
  for (const Field& f : d.fields) {
    std::snprintf(b, sizeof b, "f %d %u %u %u %u %x %08x %08x %" PRId64 " %" PRId64 " %" PRId64 " %" PRId64 " %x %d %d %zu:",
                  int(f.kind), unsigned(f.report_id), f.bit_offset, f.bit_size, f.count, f.flags, f.usage_min, f.usage_max,
                  f.logical_min, f.logical_max, f.physical_min, f.physical_max, f.unit, f.unit_exponent, f.collection,
                  f.descriptor_offset);
    s += b;
    for (uint32_t u : f.usages) {
      std::snprintf(b, sizeof b, " %x", u);
      s += b;
    }
    s += "\n";
  }
  return s;
}

static std::string dump_field(const char* name, const PenField& f) {
  if (!f.present) return "";
  char b[200];
  std::snprintf(b, sizeof b, " %s=%u/%u%s/%" PRId64 "..%" PRId64 "/%" PRId64 "..%" PRId64 "/%x/%d", name, f.bit_offset,
                f.bit_size, f.is_signed ? "s" : "", f.logical_min, f.logical_max, f.physical_min, f.physical_max, f.unit,
                f.unit_exponent);
  return b;
}

static std::string dump_pen(const PenReportLayout& l) {
  std::string s = "report " + std::to_string(l.report_id) + (l.has_report_id ? "" : " (no id)") + " bytes " +
                  std::to_string(l.report_bytes) + " collection " + std::to_string(l.collection);
  s += dump_field("x", l.x) + dump_field("y", l.y) + dump_field("pressure", l.pressure) + dump_field("tilt_x", l.tilt_x) +
       dump_field("tilt_y", l.tilt_y) + dump_field("tip", l.tip_switch) + dump_field("range", l.in_range) +
       dump_field("barrel", l.barrel) + dump_field("barrel2", l.secondary_barrel) + dump_field("eraser", l.eraser) +
       dump_field("invert", l.invert);
  return s;
}

// "NAME parse DIGEST" and "NAME pen LAYOUT" lines for every descriptor, in file-name order.
// Pen lines of pointer-collection pens (found since the reference was written) also go to
// `pointer_lines` when it is given.
static std::vector<std::string> corpus_lines(std::set<std::string>* pointer_lines = nullptr) {
  std::vector<std::string> out;
  for (const std::string& path : furrow_test::files_with_suffix(hid_dir, ".hid.bin")) {
    const std::string name = path.substr(path.rfind('/') + 1);
    ReportDescriptor d;
    std::string error;
    std::string parse = parse_descriptor(furrow_test::read_bytes(path), d, error) ? dump_parse(d) : "error " + error;
    char digest[32];
    std::snprintf(digest, sizeof digest, "%016" PRIx64, fnv1a(parse));
    out.push_back(name + " parse " + digest);
    std::vector<PenReportLayout> pens;
    if (!find_pen_reports(d, pens, error)) out.push_back(name + " pen error " + error);
    for (const PenReportLayout& l : pens) {
      out.push_back(name + " pen " + dump_pen(l));
      if (pointer_lines && l.pointer) pointer_lines->insert(out.back());
    }
  }
  return out;
}

static void matches_reference(void** state) {
  (void)state;
  std::string text;
  assert_true(furrow_test::read_file(reference_path, text));
  std::istringstream f(text);
  std::vector<std::string> reference;
  for (std::string line; std::getline(f, line);)
    if (!line.empty() && line[0] != '#') reference.push_back(line);
  std::set<std::string> pointer_lines;
  const std::vector<std::string> now = corpus_lines(&pointer_lines);
  assert_true(reference.size() >= 400);
  const std::set<std::string> now_set(now.begin(), now.end()), ref_set(reference.begin(), reference.end());
  int missing = 0, added = 0, pointer_pens = 0;
  for (const std::string& r : reference)
    if (!now_set.count(r)) print_message("no longer: %s\n", r.c_str()), ++missing;
  for (const std::string& n : now) {
    if (ref_set.count(n)) continue;
    if (pointer_lines.count(n)) {
      ++pointer_pens;
      continue;
    }
    print_message("new: %s\n", n.c_str());
    ++added;
  }
  // Every parse and every pen report of the reference is still there, unchanged; the only
  // additions are the pens that report through a pointer collection (XP-Pen tablets' mouse
  // mode interfaces: absolute X/Y, buttons and Tip Pressure in a Mouse collection).
  assert_int_equal(missing, 0);
  assert_int_equal(added, 0);
  assert_int_equal(pointer_pens, 11);
  assert_int_equal(now.size(), reference.size() + size_t(pointer_pens));
}

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--write") == 0) {
    std::ofstream out(argv[2]);
    out << "# The HID parser's reading of shared/data/hid (tests/test_hid_corpus.cpp writes and checks it).\n";
    for (const std::string& line : corpus_lines()) out << line << "\n";
    return out ? 0 : 1;
  }
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(matches_reference),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
