#include "hal/tablets/tablets.hpp"

#include "files/files.hpp"
#include "hal/process/process.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <functional>

#ifndef FURROW_TABLETS_DIR_DEFAULT
#define FURROW_TABLETS_DIR_DEFAULT "/usr/share/furrow/tablets"
#endif

namespace furrow::hal::tablets {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

template <typename T>
bool number(std::string_view s, T& out, int base = 10) {
  s = trim(s);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out, base);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Tablets files and descriptor templates are small; anything bigger is not one.
constexpr uint64_t max_tablet_file_bytes = 1 << 20;

// NAME:leBITS@OFFSET, e.g. x_max:le24@2
bool parse_param(std::string_view w, ModeSwitchParam& p) {
  const size_t colon = w.find(':'), at = w.find('@');
  if (colon == std::string_view::npos || at == std::string_view::npos || at < colon) return false;
  p.name = std::string(w.substr(0, colon));
  const std::string_view kind = w.substr(colon + 1, at - colon - 1);
  uint32_t bits = 0;
  if (kind.substr(0, 2) != "le" || !number(kind.substr(2), bits) || bits % 8 || bits == 0 || bits > 32) return false;
  p.bytes = bits / 8;
  return !p.name.empty() && number(w.substr(at + 1), p.offset) && p.offset < 256;
}

bool eval(std::string_view expr, const std::map<std::string, int64_t>& values, int64_t& out, std::string& error) {
  // NAME or INTEGER, joined by * and /, left to right.
  int64_t acc = 0;
  char op = 0;
  size_t i = 0;
  while (i <= expr.size()) {
    size_t j = i;
    while (j < expr.size() && expr[j] != '*' && expr[j] != '/') ++j;
    const std::string_view term = trim(expr.substr(i, j - i));
    int64_t v = 0;
    if (!number(term, v)) {
      auto it = values.find(std::string(term));
      if (it == values.end()) return error = "unknown parameter '" + std::string(term) + "'", false;
      v = it->second;
    }
    // acc stays within +-2^40 between terms, so only the product can overflow.
    bool overflow = false;
    if (op == 0) acc = v;
    else if (op == '*') overflow = __builtin_mul_overflow(acc, v, &acc);
    else if (v == 0) return error = "division by zero in '" + std::string(expr) + "'", false;
    else acc /= v;
    if (overflow || acc > (int64_t(1) << 40) || acc < -(int64_t(1) << 40))
      return error = "value out of range in '" + std::string(expr) + "'", false;
    if (j >= expr.size()) break;
    op = expr[j];
    i = j + 1;
  }
  out = acc;
  return true;
}

// Key=Value lines with '#' comments and [Section] headers: calls section(name) and
// key(key, value), which return "" or the problem; errors are "FILE:LINE: problem".
bool each_line(std::string_view text, const std::string& file, const std::function<std::string(std::string_view)>& section,
               const std::function<std::string(std::string_view, std::string_view)>& key, std::string& error) {
  int line_no = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t nl = text.find('\n', pos);
    const std::string_view line = trim(text.substr(pos, (nl == std::string_view::npos ? text.size() : nl) - pos));
    ++line_no;
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    if (line.empty() || line.front() == '#') continue;
    std::string problem;
    if (line.front() == '[') {
      problem = line.back() != ']' || line.size() < 3 ? "expected [Tablet name]" : section(line.substr(1, line.size() - 2));
    } else if (const size_t eq = line.find('='); eq == std::string_view::npos) {
      problem = "expected Key=Value";
    } else {
      problem = key(trim(line.substr(0, eq)), trim(line.substr(eq + 1)));
    }
    if (!problem.empty()) return error = file + ":" + std::to_string(line_no) + ": " + problem, false;
  }
  return true;
}

std::vector<std::string_view> words_of(std::string_view value) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < value.size()) {
    while (i < value.size() && (value[i] == ' ' || value[i] == '\t')) ++i;
    size_t j = i;
    while (j < value.size() && value[j] != ' ' && value[j] != '\t') ++j;
    if (j > i) out.push_back(value.substr(i, j - i));
    i = j;
  }
  return out;
}

// Number in decimal or 0x hex.
bool rule_number(std::string_view w, uint8_t& out) {
  unsigned v = 0;
  const bool ok = w.substr(0, 2) == "0x" ? number(w.substr(2), v, 16) : number(w, v);
  out = uint8_t(v);
  return ok && v <= 255;
}

// A ModeSwitch* key into `m`: "" when done, "-" when `key` is not a mode key, else the problem.
std::string mode_key(std::string_view key, std::string_view value, ModeSwitch& m, const std::string& template_dir) {
  if (key == "ModeSwitch") {
    if (value.substr(0, 18) != "string-descriptor:" || !number(value.substr(18), m.string_descriptor) ||
        m.string_descriptor <= 0 || m.string_descriptor > 255)
      return "ModeSwitch needs string-descriptor:N (1..255)";
  } else if (key == "ModeSwitchParams") {
    m.params.clear();
    for (std::string_view w : words_of(value)) {
      ModeSwitchParam p;
      if (!parse_param(w, p)) return "ModeSwitchParams entries are NAME:leBITS@OFFSET";
      m.params.push_back(p);
    }
  } else if (key == "ModeSwitchUnanswered") {
    m.unanswered.clear();
    for (std::string_view w : words_of(value)) {
      const size_t colon = w.find(':');
      int64_t v = 0;
      if (colon == std::string_view::npos || colon == 0 || !number(w.substr(colon + 1), v) || v <= 0 || v > (int64_t(1) << 32))
        return "ModeSwitchUnanswered entries are NAME:VALUE (1..2^32)";
      m.unanswered[std::string(w.substr(0, colon))] = v;
    }
  } else if (key == "ModeSwitchMinLength") {
    if (!number(value, m.min_length) || m.min_length > 255) return "ModeSwitchMinLength needs bytes (0..255)";
  } else if (key == "ModeSwitchRejectText") {
    if (value != "yes" && value != "no") return "ModeSwitchRejectText needs yes or no";
    m.reject_text = value == "yes";
  } else if (key == "ModeSwitchAlsoRead") {
    m.also_read.clear();
    for (std::string_view w : words_of(value)) {
      int i = 0;
      if (!number(w, i) || i <= 0 || i > 255) return "ModeSwitchAlsoRead needs string descriptor indexes (1..255)";
      m.also_read.push_back(i);
    }
  } else if (key == "ModeSwitchOutput") {
    const std::vector<std::string_view> w = words_of(value);
    uint8_t ep = 0;
    m.output.clear();
    if (w.size() < 2 || !rule_number(w[0], ep) || ep == 0 || ep > 15) return "ModeSwitchOutput needs ENDPOINT (1..15) and hex bytes";
    m.output_endpoint = ep;
    for (size_t i = 1; i < w.size(); ++i) {
      uint8_t b = 0;
      if (w[i].size() != 2 || !number(w[i], b, 16)) return "ModeSwitchOutput needs ENDPOINT (1..15) and hex bytes";
      m.output.push_back(b);
    }
  } else if (key == "ModeSwitchInterface") {
    if (!number(value, m.interface) || m.interface < 0 || m.interface > 255) return "ModeSwitchInterface needs 0..255";
  } else if (key == "ModeSwitchReportDescriptor") {
    const std::string path = (std::filesystem::path(template_dir.empty() ? "." : template_dir) / std::string(value)).string();
    std::string problem;
    if (!files::read_file(path, max_tablet_file_bytes, m.report_descriptor_template, problem)) return problem;
    if (m.name == "inline") m.name = std::filesystem::path(path).stem().string();
  } else {
    return "-";
  }
  return "";
}

// A template that cannot be filled with its parameters, or whose descriptor does not parse, is
// refused when the files are read, not when a tablet is plugged in.
std::string check_mode(const ModeSwitch& m) {
  if (m.report_descriptor_template.empty()) return "mode '" + m.name + "' has no ModeSwitchReportDescriptor";
  std::map<std::string, int64_t> ones;
  for (const ModeSwitchParam& p : m.params) ones[p.name] = 1;
  if (m.params.empty())
    for (const char* fact : {"x_max", "y_max", "pressure_max", "resolution"}) ones.emplace(fact, 1);
  ReadyMode ready;
  std::string e;
  hid::ReportDescriptor d;
  if (!fill_report_descriptor(m.report_descriptor_template, ones, ready.descriptor, e) ||
      !parse_report_rules(m.report_descriptor_template, ready.rules, e) || !hid::parse_descriptor(ready.descriptor, d, e))
    return "mode '" + m.name + "': template: " + e;
  if (!m.unanswered.empty() && (!fill_report_descriptor(m.report_descriptor_template, m.unanswered, ready.descriptor, e) ||
                                !hid::parse_descriptor(ready.descriptor, d, e)))
    return "mode '" + m.name + "': ModeSwitchUnanswered: " + e;
  return "";
}

bool load_mode(const std::string& dir, std::string_view name, ModeSwitch& m, std::string& error) {
  const std::string path = (std::filesystem::path(dir.empty() ? "." : dir) / std::string(name)).string();
  std::string text;
  if (!files::read_file(path, max_tablet_file_bytes, text, error)) return false;
  m = ModeSwitch{};
  m.name = std::filesystem::path(path).stem().string();
  return each_line(
      text, path, [](std::string_view) { return std::string("a .mode file has no [sections]"); },
      [&](std::string_view key, std::string_view value) {
        const std::string r = mode_key(key, value, m, dir);
        return r == "-" ? "unknown key '" + std::string(key) + "'" : r;
      },
      error) && (error = check_mode(m), error.empty() || (error = path + ": " + error, false));
}

std::string parse_rule(std::string_view line, hid::ReportRule& r) {
  using Op = hid::ReportRule::Op;
  const std::vector<std::string_view> w = words_of(line);
  struct Form {
    const char* name;
    Op op;
    size_t args;
  };
  static constexpr Form forms[] = {{"@subreport", Op::subreport, 4}, {"@bytes", Op::bytes, 0}, {"@xor", Op::xor_mask, 3},
                                   {"@negate", Op::negate, 2},       {"@map", Op::map_value, 4}};
  const Form* f = nullptr;
  for (const Form& c : forms)
    if (!w.empty() && w[0] == c.name) f = &c;
  if (!f) return "unknown rule '" + std::string(w.empty() ? line : w[0]) + "'";
  std::vector<uint8_t> n;
  for (size_t i = 1; i < w.size(); ++i) {
    uint8_t v = 0;
    if (!rule_number(w[i], v)) return "'" + std::string(w[i]) + "' is not a number 0..255";
    n.push_back(v);
  }
  if (f->op == Op::bytes ? n.size() < 2 : n.size() != f->args)
    return std::string(f->name) + " needs " + (f->op == Op::bytes ? "ID and byte offsets" : std::to_string(f->args) + " numbers");
  r = hid::ReportRule{};
  r.op = f->op;
  r.report_id = n[0];
  if (f->op == Op::bytes) {
    r.order.assign(n.begin() + 1, n.end());
  } else {
    r.byte = n[1];
    if (n.size() > 2) r.value = n[2];
    if (n.size() > 3) r.to = n[3];
  }
  return "";
}

bool is_text(std::span<const uint8_t> d) {
  if (d.size() < 4) return false;
  for (size_t i = 2; i + 1 < d.size(); i += 2)
    if (d[i] < 0x20 || d[i] >= 0x7f || d[i + 1] != 0) return false;
  return true;
}

}  // namespace

bool Database::load_directory(const std::string& dir, std::string& error) {
  std::error_code ec;
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".tablet") files.push_back(e.path().string());
  if (ec) return error = dir + ": " + ec.message(), false;
  std::sort(files.begin(), files.end());
  // One broken file does not lose the others; the first problem is reported.
  bool all = true;
  for (const std::string& f : files) {
    std::string text, e;
    if (files::read_file(f, max_tablet_file_bytes, text, e) && parse(text, f, e, dir)) continue;
    if (all) error = e;
    all = false;
  }
  return all;
}

bool Database::parse(std::string_view text, const std::string& file, std::string& error, const std::string& template_dir) {
  std::vector<Tablet> found;
  ModeSwitch* inline_mode = nullptr;
  auto section = [&](std::string_view name) {
    found.push_back(Tablet{});
    found.back().file = file;
    found.back().name = std::string(name);
    inline_mode = nullptr;
    return std::string();
  };
  auto key = [&](std::string_view key, std::string_view value) -> std::string {
    if (found.empty()) return "a setting before the first [Tablet name]";
    Tablet& t = found.back();
    if (key == "MatchUSB") {
      const size_t colon = value.find(':');
      t.any_product = colon != std::string_view::npos && value.substr(colon + 1) == "*";
      if (colon == std::string_view::npos || !number(value.substr(0, colon), t.vendor, 16) ||
          (!t.any_product && !number(value.substr(colon + 1), t.product, 16)))
        return "MatchUSB needs VVVV:PPPP or VVVV:* in hex";
    } else if (key == "Name") {
      t.name = std::string(value);
    } else if (key == "Mode") {
      t.own_modes = true;
      if (value == "none") return std::string();
      for (std::string_view w : words_of(value)) {
        ModeSwitch m;
        std::string e;
        if (!load_mode(template_dir, w, m, e)) return e;
        t.modes.push_back(std::move(m));
      }
      inline_mode = nullptr;
    } else if (key.substr(0, 10) == "ModeSwitch") {
      t.own_modes = true;
      if (!inline_mode) {
        t.modes.push_back(ModeSwitch{});
        t.modes.back().name = "inline";
        t.modes.back().inline_keys = true;
        inline_mode = &t.modes.back();
      }
      const std::string r = mode_key(key, value, *inline_mode, template_dir);
      if (r == "-") return "unknown key '" + std::string(key) + "'";
      return r;
    } else if (key == "TiltReportedRange") {
      const size_t colon = value.find(':', 1);
      int32_t a = 0, b = 0;
      if (colon == std::string_view::npos || !number(value.substr(0, colon), a) || !number(value.substr(colon + 1), b) || a >= b)
        return "TiltReportedRange needs MIN:MAX";
      t.quirks.tilt_reported_range = std::make_pair(a, b);
    } else if (key == "StuckTipTimeoutMs" || key == "ProximityTimeoutMs") {
      int64_t ms = 0;
      if (!number(value, ms) || ms < 0 || ms > 60000) return std::string(key) + " needs milliseconds (0..60000)";
      (key == "StuckTipTimeoutMs" ? t.quirks.stuck_tip_timeout_us : t.quirks.proximity_timeout_us) = ms * 1000;
    } else if (key == "PenFilter" || key == "PressureFilter") {
      OneEuroSetting f;
      std::string problem;
      if (!process::parse_one_euro(value, f, problem)) return std::string(key) + ": " + problem;
      (key == "PenFilter" ? t.quirks.filters.position : t.quirks.filters.pressure) = f;
    } else {
      return "unknown key '" + std::string(key) + "'";
    }
    return "";
  };
  if (!each_line(text, file, section, key, error)) return false;
  for (const Tablet& t : found) {
    if (t.vendor == 0 && t.product == 0 && !t.any_product) return error = file + ": [" + t.name + "] has no MatchUSB", false;
    for (const ModeSwitch& m : t.modes)
      if (const std::string e = m.inline_keys ? check_mode(m) : ""; !e.empty())
        return error = file + ": [" + t.name + "] " + e, false;
  }
  tablets_.insert(tablets_.end(), found.begin(), found.end());
  return true;
}

const Tablet* Database::find(uint16_t vendor, uint16_t product) const {
  const Tablet* family = nullptr;
  for (const Tablet& t : tablets_) {
    if (t.vendor != vendor) continue;
    if (!t.any_product && t.product == product) return &t;
    if (t.any_product && !family) family = &t;
  }
  return family;
}

const std::vector<ModeSwitch>& Database::modes(const Tablet& t) const {
  if (t.own_modes || t.any_product) return t.modes;
  for (const Tablet& f : tablets_)
    if (f.any_product && f.vendor == t.vendor) return f.modes;
  return t.modes;
}

std::string default_directory() {
  if (const char* env = std::getenv("FURROW_TABLETS_DIR"); env && *env) return env;
  return FURROW_TABLETS_DIR_DEFAULT;
}

bool read_mode_switch_params(const ModeSwitch& m, std::span<const uint8_t> d, std::map<std::string, int64_t>& out,
                             std::string& error) {
  const std::string which = "string descriptor " + std::to_string(m.string_descriptor);
  if (d.size() < m.min_length)
    return error = which + " is " + std::to_string(d.size()) + " bytes, shorter than mode '" + m.name + "' answers", false;
  if (m.reject_text && is_text(d)) return error = which + " is text, not mode '" + m.name + "' parameters", false;
  for (const ModeSwitchParam& p : m.params) {
    if (p.offset + p.bytes > d.size())
      return error = which + " is " + std::to_string(d.size()) + " bytes, too short for parameter " + p.name, false;
    int64_t v = 0;
    for (uint32_t i = 0; i < p.bytes; ++i) v |= int64_t(d[p.offset + i]) << (8 * i);
    out[p.name] = v;
  }
  return true;
}

bool fill_report_descriptor(std::string_view t, const std::map<std::string, int64_t>& values, std::vector<uint8_t>& out,
                            std::string& error) {
  out.clear();
  size_t i = 0;
  while (i < t.size()) {
    const char c = t[i];
    if (c == '#' || c == '@') {  // a comment or a report rule, to the end of the line
      while (i < t.size() && t[i] != '\n') ++i;
      continue;
    }
    if (c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == ',') {
      ++i;
      continue;
    }
    if (c == '{') {
      const size_t end = t.find('}', i);
      if (end == std::string_view::npos) return error = "unterminated placeholder", false;
      const std::string_view body = t.substr(i + 1, end - i - 1);
      const size_t colon = body.rfind(':');
      unsigned width = 0;
      if (colon == std::string_view::npos || !number(body.substr(colon + 1), width) || width < 1 || width > 4)
        return error = "placeholder '{" + std::string(body) + "}' needs :WIDTH (1..4)", false;
      int64_t v = 0;
      if (!eval(body.substr(0, colon), values, v, error)) return false;
      for (unsigned b = 0; b < width; ++b) out.push_back(uint8_t(uint64_t(v) >> (8 * b)));
      i = end + 1;
      continue;
    }
    uint8_t byte = 0;
    if (i + 1 >= t.size() || !number(t.substr(i, 2), byte, 16))
      return error = "bad hex byte at character " + std::to_string(i), false;
    out.push_back(byte);
    i += 2;
  }
  return true;
}

bool parse_report_rules(std::string_view t, std::vector<hid::ReportRule>& out, std::string& error) {
  out.clear();
  int line_no = 0;
  for (size_t pos = 0; pos <= t.size();) {
    const size_t nl = std::min(t.find('\n', pos), t.size());
    std::string_view line = trim(t.substr(pos, nl - pos));
    ++line_no;
    pos = nl + 1;
    if (line.empty() || line.front() != '@') continue;
    line = trim(line.substr(0, line.find('#')));
    hid::ReportRule r;
    if (const std::string e = parse_rule(line, r); !e.empty()) return error = "line " + std::to_string(line_no) + ": " + e, false;
    out.push_back(std::move(r));
  }
  return true;
}

bool prepare_mode(const ModeSwitch& m, const StringReader& read_string, const std::map<std::string, int64_t>* facts,
                  ReadyMode& out, std::string& error, const OutputWriter& write) {
  out = ReadyMode{};
  out.mode = &m;
  if (m.string_descriptor > 0 && read_string) {
    if (!m.output.empty() && write && !write(m.output_endpoint, m.output))
      return error = "cannot send mode '" + m.name + "' its switch report", false;
    std::vector<uint8_t> answer;
    if (!read_string(m.string_descriptor, answer))
      return error = "no string descriptor " + std::to_string(m.string_descriptor) + " (mode '" + m.name + "')", false;
    if (!read_mode_switch_params(m, answer, out.params, error)) return false;
    for (int i : m.also_read) read_string(i, answer);  // answers not needed: reading is the switch
  } else if (m.string_descriptor > 0 && !facts) {
    if (m.unanswered.empty()) return error = "no string descriptors and no tablet facts for mode '" + m.name + "'", false;
    out.params = m.unanswered;
    out.assumed = true;
  } else if (facts) {
    out.params = *facts;
  }
  if (!fill_report_descriptor(m.report_descriptor_template, out.params, out.descriptor, error) ||
      !parse_report_rules(m.report_descriptor_template, out.rules, error))
    return error = "mode '" + m.name + "': " + error, false;
  return true;
}

bool first_ready_mode(const Database& db, const Tablet& t, const ModeSearch& how, ReadyMode& out) {
  for (const ModeSwitch& m : db.modes(t)) {
    if (how.interface >= 0 && m.interface >= 0 && m.interface != how.interface) continue;
    std::string e;
    if (prepare_mode(m, how.read_string, how.facts, out, e, how.write) && (!how.accept || how.accept(out))) return true;
  }
  out = ReadyMode{};
  return false;
}

std::string describe_modes(const Database& db, const Tablet& t) {
  std::string s;
  for (const ModeSwitch& m : db.modes(t)) {
    if (!s.empty()) s += ", then ";
    const std::string index = std::to_string(m.string_descriptor);
    s += m.name + (m.string_descriptor == 0 ? std::string(" (a fixed template, no switch)")
                   : m.output.empty()       ? " (string descriptor " + index + ")"
                                            : " (a vendor report, then string descriptor " + index + ")");
  }
  return s.empty() ? "none" : s;
}

std::map<int, std::vector<uint8_t>> parse_string_descriptors(std::string_view text) {
  std::map<int, std::vector<uint8_t>> out;
  for (size_t pos = 0; pos < text.size();) {
    const size_t nl = std::min(text.find('\n', pos), text.size());
    const std::vector<std::string_view> w = words_of(trim(text.substr(pos, nl - pos)));
    pos = nl + 1;
    int index = 0;
    if (w.size() < 3 || w[0] != "S" || !number(w[1], index, 16) || index <= 0 || index > 255) continue;
    std::vector<uint8_t> bytes;
    for (size_t i = 2; i < w.size(); ++i) {
      uint8_t b = 0;
      if (w[i].size() != 2 || !number(w[i], b, 16)) {
        bytes.clear();
        break;
      }
      bytes.push_back(b);
    }
    if (!bytes.empty()) out[index] = std::move(bytes);
  }
  return out;
}

int32_t remap_tilt(int32_t v, std::pair<int32_t, int32_t> reported, int32_t declared_min, int32_t declared_max) {
  const int64_t span_r = int64_t(reported.second) - reported.first;
  const int64_t span_d = int64_t(declared_max) - declared_min;
  if (span_r <= 0 || span_d <= 0) return v;
  const int64_t clamped = std::clamp<int64_t>(v, reported.first, reported.second);
  return int32_t(declared_min + (clamped - reported.first) * span_d / span_r);
}

}  // namespace furrow::hal::tablets
