#include "hal/tablets/tablets.hpp"

#include "files/files.hpp"
#include "hal/process/process.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <filesystem>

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
    if (op == 0) acc = v;
    else if (op == '*') acc *= v;
    else if (v == 0) return error = "division by zero in '" + std::string(expr) + "'", false;
    else acc /= v;
    if (acc > (int64_t(1) << 40) || acc < -(int64_t(1) << 40)) return error = "value out of range in '" + std::string(expr) + "'", false;
    if (j >= expr.size()) break;
    op = expr[j];
    i = j + 1;
  }
  out = acc;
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
  int line_no = 0;
  size_t pos = 0;
  auto fail = [&](const std::string& what) {
    error = file + ":" + std::to_string(line_no) + ": " + what;
    return false;
  };
  while (pos <= text.size()) {
    const size_t nl = text.find('\n', pos);
    const std::string_view line = trim(text.substr(pos, (nl == std::string_view::npos ? text.size() : nl) - pos));
    ++line_no;
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    if (line.empty() || line.front() == '#') continue;
    if (line.front() == '[') {
      if (line.back() != ']' || line.size() < 3) return fail("expected [Tablet name]");
      found.push_back(Tablet{});
      found.back().file = file;
      found.back().name = std::string(line.substr(1, line.size() - 2));
      continue;
    }
    if (found.empty()) return fail("a setting before the first [Tablet name]");
    Tablet& t = found.back();
    const size_t eq = line.find('=');
    if (eq == std::string_view::npos) return fail("expected Key=Value");
    const std::string_view key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
    if (key == "MatchUSB") {
      const size_t colon = value.find(':');
      if (colon == std::string_view::npos || !number(value.substr(0, colon), t.vendor, 16) ||
          !number(value.substr(colon + 1), t.product, 16))
        return fail("MatchUSB needs VVVV:PPPP in hex");
    } else if (key == "Name") {
      t.name = std::string(value);
    } else if (key == "ModeSwitch") {
      if (value.substr(0, 18) != "string-descriptor:" || !number(value.substr(18), t.mode_switch.string_descriptor) ||
          t.mode_switch.string_descriptor <= 0 || t.mode_switch.string_descriptor > 255)
        return fail("ModeSwitch needs string-descriptor:N (1..255)");
    } else if (key == "ModeSwitchParams") {
      t.mode_switch.params.clear();
      size_t i = 0;
      while (i < value.size()) {
        while (i < value.size() && value[i] == ' ') ++i;
        size_t j = i;
        while (j < value.size() && value[j] != ' ') ++j;
        if (j > i) {
          ModeSwitchParam p;
          if (!parse_param(value.substr(i, j - i), p)) return fail("ModeSwitchParams entries are NAME:leBITS@OFFSET");
          t.mode_switch.params.push_back(p);
        }
        i = j;
      }
    } else if (key == "ModeSwitchReportDescriptor") {
      const std::string path = (std::filesystem::path(template_dir.empty() ? "." : template_dir) / std::string(value)).string();
      std::string problem;
      if (!files::read_file(path, max_tablet_file_bytes, t.mode_switch.report_descriptor_template, problem))
        return fail(problem);
    } else if (key == "TiltReportedRange") {
      const size_t colon = value.find(':', 1);
      int32_t a = 0, b = 0;
      if (colon == std::string_view::npos || !number(value.substr(0, colon), a) || !number(value.substr(colon + 1), b) || a >= b)
        return fail("TiltReportedRange needs MIN:MAX");
      t.quirks.tilt_reported_range = std::make_pair(a, b);
    } else if (key == "StuckTipTimeoutMs" || key == "ProximityTimeoutMs") {
      int64_t ms = 0;
      if (!number(value, ms) || ms < 0 || ms > 60000) return fail(std::string(key) + " needs milliseconds (0..60000)");
      (key == "StuckTipTimeoutMs" ? t.quirks.stuck_tip_timeout_us : t.quirks.proximity_timeout_us) = ms * 1000;
    } else if (key == "PenFilter" || key == "PressureFilter") {
      OneEuroSetting f;
      std::string problem;
      if (!process::parse_one_euro(value, f, problem)) return fail(std::string(key) + ": " + problem);
      (key == "PenFilter" ? t.quirks.filters.position : t.quirks.filters.pressure) = f;
    } else {
      return fail("unknown key '" + std::string(key) + "'");
    }
  }
  for (const Tablet& t : found)
    if (t.vendor == 0 && t.product == 0) return error = file + ": [" + t.name + "] has no MatchUSB", false;
  tablets_.insert(tablets_.end(), found.begin(), found.end());
  return true;
}

const Tablet* Database::find(uint16_t vendor, uint16_t product) const {
  for (const Tablet& t : tablets_)
    if (t.vendor == vendor && t.product == product) return &t;
  return nullptr;
}

std::string default_directory() {
  if (const char* env = std::getenv("FURROW_TABLETS_DIR"); env && *env) return env;
  return FURROW_TABLETS_DIR_DEFAULT;
}

bool read_mode_switch_params(const ModeSwitch& m, std::span<const uint8_t> d, std::map<std::string, int64_t>& out,
                             std::string& error) {
  for (const ModeSwitchParam& p : m.params) {
    if (p.offset + p.bytes > d.size())
      return error = "string descriptor " + std::to_string(m.string_descriptor) + " is " + std::to_string(d.size()) +
                     " bytes, too short for parameter " + p.name,
             false;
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
    if (c == '#') {  // comment to the end of the line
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

int32_t remap_tilt(int32_t v, std::pair<int32_t, int32_t> reported, int32_t declared_min, int32_t declared_max) {
  const int64_t span_r = int64_t(reported.second) - reported.first;
  const int64_t span_d = int64_t(declared_max) - declared_min;
  if (span_r <= 0 || span_d <= 0) return v;
  const int64_t clamped = std::clamp<int64_t>(v, reported.first, reported.second);
  return int32_t(declared_min + (clamped - reported.first) * span_d / span_r);
}

}  // namespace furrow::hal::tablets
