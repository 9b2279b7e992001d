// Helpers for the pen-input tests: file reading, an independent reading of the decoded
// descriptor texts (*.hid.txt) and of evemu files, and a bit packer for building HID reports.
// Nothing here calls the code under test, so the tests compare two independent readings.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sys/wait.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace hal_test {

inline std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// A shell command's exit status, standard output and standard error (through err_file).
struct CommandResult {
  int status = -1;
  std::string out, err;
};
inline CommandResult run_command(const std::string& command, const std::string& err_file) {
  CommandResult r;
  FILE* p = popen((command + " 2>" + err_file).c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.err = read_text(err_file);
  return r;
}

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

inline std::vector<uint8_t> read_bytes(const std::string& path) {
  const std::string s = read_text(path);
  return std::vector<uint8_t>(s.begin(), s.end());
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

inline std::vector<std::string> files_with_suffix(const std::string& dir, const std::string& suffix) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string p = e.path().string();
    if (p.size() >= suffix.size() && p.compare(p.size() - suffix.size(), suffix.size(), suffix) == 0) out.push_back(p);
  }
  std::sort(out.begin(), out.end());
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
  std::istringstream in(read_text(path));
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

// An evemu file read line by line, independently of the importer.
struct EvemuFacts {
  std::map<int, std::pair<long long, long long>> absinfo;  // code -> (min, max) from A: lines
  int frames_with_pen_state = 0;  // SYN_REPORT frames holding at least one EV_ABS or EV_KEY event
  int touch_down = 0, touch_up = 0;  // BTN_TOUCH 0->1 and 1->0 transitions
};

inline EvemuFacts evemu_facts(const std::string& events_text, const std::string& desc_text) {
  EvemuFacts f;
  auto scan_a = [&](const std::string& t) {
    std::istringstream in(t);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("A:", 0) != 0) continue;
      std::istringstream w(line.substr(2));
      std::string code;
      long long mn = 0, mx = 0;
      w >> code >> mn >> mx;
      f.absinfo[int(std::strtol(code.c_str(), nullptr, 16))] = {mn, mx};
    }
  };
  scan_a(desc_text);
  scan_a(events_text);
  std::istringstream in(events_text);
  std::string line;
  bool pen = false;
  int touch = 0;
  while (std::getline(in, line)) {
    if (line.rfind("E:", 0) != 0) continue;
    std::istringstream w(line.substr(2));
    std::string t, type, code;
    long long value = 0;
    w >> t >> type >> code >> value;
    const long ty = std::strtol(type.c_str(), nullptr, 16), co = std::strtol(code.c_str(), nullptr, 16);
    if (ty == 0 && co == 0) {
      if (pen) ++f.frames_with_pen_state;
      pen = false;
    } else if (ty == 1 || ty == 3) {
      pen = true;
    }
    if (ty == 1 && co == 0x14a) {
      const int v = value != 0;
      if (v && !touch) ++f.touch_down;
      if (!v && touch) ++f.touch_up;
      touch = v;
    }
  }
  return f;
}

}  // namespace hal_test
