// Helpers for the pen-input tests: an independent reading of the decoded
// descriptor texts (*.hid.txt), and a bit packer for building HID reports. Nothing here calls
// the code under test, so the tests compare two independent readings.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/files.hpp"

namespace hal_test {

// How many times the tip goes down in a sample sequence (any type with a tip_down member).
template <typename Sample>
int pen_downs(const std::vector<Sample>& samples) {
  int n = 0;
  bool down = false;
  for (const Sample& s : samples) {
    if (s.tip_down && !down) ++n;
    down = s.tip_down;
  }
  return n;
}

// The report bytes of a hid-recorder text's "E: TIME LENGTH BYTES..." lines, in order.
inline std::vector<std::vector<uint8_t>> hid_recorder_reports(const std::string& text) {
  std::vector<std::vector<uint8_t>> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("E: ", 0) != 0) continue;
    std::istringstream w(line.substr(3));
    std::string t, n, b;
    w >> t >> n;
    std::vector<uint8_t> r;
    while (w >> b) r.push_back(uint8_t(std::stoul(b, nullptr, 16)));
    out.push_back(r);
  }
  return out;
}

inline std::string trim(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == ',' || s.back() == '\r' || s.back() == '\t')) s.pop_back();
  size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
  return s.substr(i);
}

// One data element of an Input item as the decoded text describes it.
struct TxtElement {
  std::string page, usage;  // "Desktop" / "X", "Digitizer" / "Tip Pressure"
  int report_id = 0;
  long long logical_min = 0, logical_max = 0;
  unsigned bit_offset = 0, bit_size = 0;  // after the report ID byte
  bool in_stylus = false;
};

struct TxtDescriptor {
  std::vector<TxtElement> inputs;
  std::map<int, unsigned> input_bits;  // report id -> data bits
  bool uses_report_ids = false;
};

// Reads hidrd's "spec" text (Usage Page (Digitizer), Logical Maximum (8191), Push, Pop, ...),
// tracking the global state, Push/Pop, the collection stack and report bit offsets.
inline TxtDescriptor parse_txt(const std::string& path) {
  struct Globals {
    std::string page;
    long long lmin = 0, lmax = 0;
    unsigned size = 0, count = 0;
    int id = 0;
  } g;
  std::vector<Globals> stack;
  std::vector<std::string> usages;  // "page/name"
  std::vector<std::string> collections;
  TxtDescriptor d;
  std::istringstream in(furrow_test::read_file(path));
  std::string raw;
  while (std::getline(in, raw)) {
    std::string l = raw.substr(0, raw.find(';'));
    l = trim(l);
    if (l.empty()) continue;
    std::string name = l, arg;
    const size_t paren = l.find(" (");
    if (paren != std::string::npos) {
      name = l.substr(0, paren);
      arg = l.substr(paren + 2);
      if (!arg.empty() && arg.back() == ')') arg.pop_back();
    }
    if (name == "Usage Page") g.page = arg;
    else if (name == "Logical Minimum") g.lmin = std::atoll(arg.c_str());
    else if (name == "Logical Maximum") g.lmax = std::atoll(arg.c_str());
    else if (name == "Report Size") g.size = unsigned(std::atoi(arg.c_str()));
    else if (name == "Report Count") g.count = unsigned(std::atoi(arg.c_str()));
    else if (name == "Report ID") g.id = std::atoi(arg.c_str()), d.uses_report_ids = true;
    else if (name == "Push") stack.push_back(g);
    else if (name == "Pop") g = stack.back(), stack.pop_back();
    else if (name == "Usage") usages.push_back(g.page + "/" + arg);
    else if (name == "Usage Minimum") usages.push_back("range");
    else if (name == "Collection") collections.push_back(usages.empty() ? "" : usages.front()), usages.clear();
    else if (name == "End Collection") collections.pop_back(), usages.clear();
    else if (name == "Input" || name == "Output" || name == "Feature") {
      if (name == "Input") {
        unsigned& bits = d.input_bits[g.id];
        const bool constant = arg.find("Constant") != std::string::npos;
        const bool variable = arg.find("Variable") != std::string::npos;
        const bool stylus = std::find(collections.begin(), collections.end(), "Digitizer/Stylus") != collections.end();
        if (!constant && variable) {
          for (unsigned i = 0; i < g.count && !usages.empty(); ++i) {
            const std::string& u = i < usages.size() ? usages[i] : usages.back();
            TxtElement e;
            const size_t slash = u.find('/');
            e.page = u.substr(0, slash);
            e.usage = u.substr(slash + 1);
            e.report_id = g.id;
            e.logical_min = g.lmin;
            e.logical_max = g.lmax;
            e.bit_offset = bits + i * g.size;
            e.bit_size = g.size;
            e.in_stylus = stylus;
            d.inputs.push_back(e);
          }
        }
        bits += g.size * g.count;
      }
      usages.clear();
    }
  }
  return d;
}

// Writes `value` into `bits` bits at `offset` (little-endian bit order, two's complement).
inline void pack_bits(std::vector<uint8_t>& report, unsigned offset, unsigned bits, long long value) {
  for (unsigned k = 0; k < bits; ++k) {
    const unsigned pos = offset + k;
    if (pos / 8 >= report.size()) report.resize(pos / 8 + 1, 0);
    if ((static_cast<unsigned long long>(value) >> k) & 1u) report[pos / 8] |= uint8_t(1u << (pos % 8));
  }
}

}  // namespace hal_test
