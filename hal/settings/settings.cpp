// Pen settings from the configuration file (inih) and the command line.
#include "hal/settings/settings.hpp"

#include "files/files.hpp"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <set>
#include <sstream>

#include <ini.h>

namespace furrow::hal::settings {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Shown in messages: printable, and cut short.
std::string shown(std::string_view s) { return files::printable(s, 80); }

bool parse_number(std::string_view s, double& out) {
  s = trim(s);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out);
}

bool parse_milliseconds(std::string_view s, int64_t& us, std::string& error) {
  s = trim(s);
  int64_t ms = -1;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), ms);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || ms < 0 || ms > 3600000)
    return error = "expected whole milliseconds in 0..3600000 (0: off), not '" + shown(s) + "'", false;
  us = ms * 1000;
  return true;
}

bool parse_bool(std::string_view s, bool& out, std::string& error) {
  std::string v(trim(s));
  std::transform(v.begin(), v.end(), v.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (v == "true" || v == "yes" || v == "on" || v == "1") return out = true, true;
  if (v == "false" || v == "no" || v == "off" || v == "0") return out = false, true;
  return error = "expected true or false, not '" + shown(s) + "'", false;
}

// "ON[,OFF]" in percent of the pressure range; OFF defaults to half of ON.
bool parse_tip_threshold(std::string_view s, double& on, double& off, std::string& error) {
  const size_t comma = s.find(',');
  double a = 0, b = 0;
  const bool ok = parse_number(s.substr(0, comma), a) && (comma == std::string_view::npos || parse_number(s.substr(comma + 1), b));
  if (comma == std::string_view::npos) b = a / 2;
  if (!ok || a < 0 || a > 100 || b < 0 || b > a)
    return error = "expected ON[,OFF] percent of the pressure range, 0 <= OFF <= ON <= 100, not '" + shown(s) + "'", false;
  on = a / 100;
  off = b / 100;
  return true;
}

// The problem text from process:: parsers starts with their own label ("rotation '45': ...");
// keep only the part after it, since the caller names the key.
std::string after_label(const std::string& e) {
  const size_t at = e.find("': ");
  return at == std::string::npos ? e : e.substr(at + 3);
}

// RRGGBB,RRGGBB,...: each six hex digits.
bool parse_palette(std::string_view s, std::vector<uint32_t>& out, std::string& error) {
  out.clear();
  size_t start = 0;
  for (;;) {
    const size_t comma = s.find(',', start);
    std::string_view c = s.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    while (!c.empty() && c.front() == ' ') c.remove_prefix(1);
    while (!c.empty() && c.back() == ' ') c.remove_suffix(1);
    uint32_t v = 0;
    bool ok = c.size() == 6;
    for (char ch : c) {
      const int d = ch >= '0' && ch <= '9' ? ch - '0' : ch >= 'a' && ch <= 'f' ? ch - 'a' + 10 : ch >= 'A' && ch <= 'F' ? ch - 'A' + 10 : -1;
      ok = ok && d >= 0;
      v = v * 16 + uint32_t(d < 0 ? 0 : d);
    }
    if (!ok) return error = "expected colours RRGGBB,RRGGBB,... (six hex digits each), not '" + shown(c) + "'", false;
    out.push_back(0xff000000u | v);
    if (out.size() > max_palette) return error = "at most " + std::to_string(max_palette) + " colours", false;
    if (comma == std::string_view::npos) return true;
    start = comma + 1;
  }
}

template <size_t N>
bool one_of(const std::array<std::string_view, N>& names, std::string_view s, std::optional<std::string>& out, std::string& error) {
  for (std::string_view n : names)
    if (n == s) return out = std::string(s), true;
  std::string list;
  for (std::string_view n : names) list += (list.empty() ? "" : ", ") + std::string(n);
  return error = "expected one of " + list + ", not '" + shown(s) + "'", false;
}

struct ParseState {
  PenSettings settings;
  KioskSettings kiosk;
  int line = 0;  // the line the reader handed over last
  int error_line = 0;
  std::string error;
  std::set<std::string> seen;
  std::string_view rest;  // text not yet handed to inih
};

// inih reads lines through this, so the handler knows which line it is called for.
char* next_line(char* buffer, int size, void* stream) {
  auto* st = static_cast<ParseState*>(stream);
  if (st->rest.empty()) return nullptr;
  const size_t end = st->rest.find('\n');
  const size_t take = std::min(end == std::string_view::npos ? st->rest.size() : end + 1, size_t(size - 1));
  std::memcpy(buffer, st->rest.data(), take);
  buffer[take] = '\0';
  st->rest.remove_prefix(take);
  ++st->line;
  return buffer;
}

bool parse_matrix(std::string_view value, std::optional<calib::Matrix>& out, std::string& error) {
  std::array<double, 6> m{};
  std::string text(value);
  for (char& c : text)
    if (c == ',') c = ' ';
  std::istringstream in(text);
  std::string rest;
  for (double& v : m)
    if (!(in >> v)) return error = "expected six numbers A B C D E F, not '" + shown(value) + "'", false;
  calib::Matrix fixed;
  if ((in >> rest) || !matrix_from(m, fixed))
    return error = "expected six numbers A B C D E F within +-100, not '" + shown(value) + "'", false;
  out = fixed;
  return true;
}

// The line's key when it is a `key = value` line.
std::string_view key_of(std::string_view line) {
  const size_t eq = line.find_first_of("=:");
  return eq == std::string_view::npos ? std::string_view() : trim(line.substr(0, eq));
}

int on_key(void* user, const char* section, const char* name, const char* value) {
  auto* st = static_cast<ParseState*>(user);
  if (st->error_line) return 1;  // report the first problem only
  const auto fail = [&](std::string e) {
    st->error_line = st->line;
    st->error = std::move(e);
    return 0;
  };
  const std::string sec = section;
  if (sec.empty()) return fail(std::string(name) + ": a key before any section (expected [pen] first)");
  if (sec != "pen" && sec != "kiosk") return fail("unknown section [" + shown(sec) + "] (expected [pen] or [kiosk])");
  if (!st->seen.insert(sec + "." + name).second)
    return fail(std::string(name) + ": given twice (an indented line continues the key above it)");
  std::string e;
  const bool ok = sec == "pen" ? set(st->settings, name, value, e) : set(st->kiosk, name, value, e);
  if (!ok) return fail(shown(name) + ": " + e);
  if (sec == "kiosk" && std::string_view(name) == "pad-actions") st->kiosk.pad_actions_line = st->line;
  return 1;
}

}  // namespace

void PenSettings::merge(const PenSettings& o) {
  if (o.input) input = o.input;
  if (o.pressure_curve) pressure_curve = o.pressure_curve;
  if (o.tip_on) tip_on = o.tip_on;
  if (o.tip_off) tip_off = o.tip_off;
  if (o.area) area = o.area;
  if (o.rotation) rotation = o.rotation;
  if (o.left_handed) left_handed = o.left_handed;
  if (o.stuck_tip_timeout_us) stuck_tip_timeout_us = o.stuck_tip_timeout_us;
  if (o.proximity_timeout_us) proximity_timeout_us = o.proximity_timeout_us;
  if (o.pen_filter) pen_filter = o.pen_filter;
  if (o.pressure_filter) pressure_filter = o.pressure_filter;
  if (o.calibration) calibration = o.calibration;
}

bool PenSettings::changes_processing() const {
  return pressure_curve || tip_on || tip_off || area || rotation || left_handed || stuck_tip_timeout_us ||
         proximity_timeout_us;
}

bool set(PenSettings& s, std::string_view key, std::string_view raw, std::string& error) {
  const std::string_view value = trim(raw);
  if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
    error = "unknown key (expected one of";
    for (std::string_view k : keys) {
      error += ' ';
      error += k;
    }
    error += ")";
    return false;
  }
  if (value.empty()) return error = "no value", false;
  std::string e;
  if (key == "input") {
    s.input = std::string(value);
  } else if (key == "pressure-curve") {
    process::PressureCurve c;
    if (!process::PressureCurve::parse(value, c, e)) return error = after_label(e) + ", not '" + shown(value) + "'", false;
    s.pressure_curve = c;
  } else if (key == "tip-threshold") {
    double on = 0, off = 0;
    if (!parse_tip_threshold(value, on, off, error)) return false;
    s.tip_on = on;
    s.tip_off = off;
  } else if (key == "area") {
    process::ActiveArea a;
    if (!process::ActiveArea::parse(value, a, e)) return error = after_label(e) + ", not '" + shown(value) + "'", false;
    s.area = std::array<double, 4>{a.left, a.top, a.right, a.bottom};
  } else if (key == "rotate") {
    calib::Rotation r{};
    if (!process::ActiveArea::parse_rotation(value, r, e)) return error = after_label(e) + ", not '" + shown(value) + "'", false;
    s.rotation = r;
  } else if (key == "left-handed") {
    bool b = false;
    if (!parse_bool(value, b, error)) return false;
    s.left_handed = b;
  } else if (key == "pen-filter" || key == "pressure-filter") {
    OneEuroSetting f;
    if (!process::parse_one_euro(value, f, e)) return error = after_label(e) + ", not '" + shown(value) + "'", false;
    (key == "pen-filter" ? s.pen_filter : s.pressure_filter) = f;
  } else if (key == "calibration-matrix") {
    if (!parse_matrix(value, s.calibration, error)) return false;
  } else {
    int64_t us = 0;
    if (!parse_milliseconds(value, us, error)) return false;
    (key == "stuck-tip-timeout-ms" ? s.stuck_tip_timeout_us : s.proximity_timeout_us) = us;
  }
  return true;
}

bool matrix_from(const std::array<double, 6>& m, calib::Matrix& out) {
  for (size_t i = 0; i < 6; ++i) {
    if (!std::isfinite(m[i]) || std::fabs(m[i]) > 100) return false;
    out.raw[i] = int32_t(std::lround(m[i] * double(calib::Matrix::one)));
  }
  return true;
}

bool write_key(const std::string& path, std::string_view key, const std::string& value, std::string& error) {
  std::string text;
  struct stat st {};
  if (stat(path.c_str(), &st) == 0 && !files::read_file(path, 1 << 20, text, error)) return false;
  PenSettings check;
  if (!text.empty() && !parse_text(text, files::printable(path), check, error)) return false;
  std::string line(key);
  line.append(" = ").append(value).push_back('\n');
  std::istringstream in(text);
  std::string out, l, section;
  bool done = false;
  while (std::getline(in, l)) {
    const std::string_view t = trim(l);
    const bool in_pen = section == "pen";
    if (!t.empty() && t.front() == '[') {
      if (in_pen && !done) out.append(line), done = true;
      section = std::string(trim(t.substr(1, t.find(']') - 1)));
    } else if (in_pen && key_of(t) == key) {
      if (!done) out.append(line);  // the key's first line replaced, any later ones dropped
      done = true;
      continue;
    }
    out.append(l).push_back('\n');
  }
  if (!done && section != "pen") out.append(out.empty() ? "[pen]\n" : "\n[pen]\n");
  if (!done) out.append(line);
  if (!parse_text(out, files::printable(path), check, error)) return false;
  return files::write_file_atomically(path, out, error);
}

bool from_options(const std::map<std::string, std::string>& values, PenSettings& out, std::string& error) {
  for (const auto& [key, value] : values) {
    if (value.empty()) continue;
    std::string e;
    if (!set(out, key, value, e)) return error = "--" + key + ": " + e, false;
  }
  return true;
}

namespace {
bool parse_idle_timeout(std::string_view raw, std::optional<int64_t>& out, std::string& error) {
  const std::string_view value = trim(raw);
  int64_t seconds = -1;
  const auto r = std::from_chars(value.data(), value.data() + value.size(), seconds);
  if (value.empty() || r.ec != std::errc() || r.ptr != value.data() + value.size() || seconds < 1 || seconds > 86400)
    return error = "expected whole seconds in 1..86400, not '" + shown(value) + "'", false;
  out = seconds * 1'000'000;
  return true;
}

bool parse_count(std::string_view raw, int64_t max, std::optional<int64_t>& out, std::string& error) {
  const std::string_view value = trim(raw);
  int64_t n = -1;
  const auto r = std::from_chars(value.data(), value.data() + value.size(), n);
  if (value.empty() || r.ec != std::errc() || r.ptr != value.data() + value.size() || n < 1 || n > max)
    return error = "expected a whole number in 1.." + std::to_string(max) + ", not '" + shown(value) + "'", false;
  out = n;
  return true;
}

bool parse_folder(std::string_view raw, std::optional<std::string>& out, std::string& error) {
  const std::string_view value = trim(raw);
  if (value.empty()) return error = "expected a folder or none", false;
  out = std::string(value);
  return true;
}

// A service's working folder is not the operator's, so the path must not depend on it.
bool parse_attract_folder(std::string_view raw, std::optional<std::string>& out, std::string& error) {
  const std::string folder(trim(raw));
  if (folder.empty() || folder[0] != '/') return error = "expected an absolute folder path, not '" + shown(folder) + "'", false;
  std::vector<std::string> recordings;
  if (!attract_recordings(folder, recordings, error)) return false;
  out = folder;
  return true;
}

// Model specs separated by commas, each named once.
bool parse_models(std::string_view value, std::optional<std::vector<std::string>>& out, std::string& error) {
  std::vector<std::string> specs;
  size_t i = 0;
  while (i <= value.size()) {
    const size_t comma = std::min(value.find(',', i), value.size());
    const std::string spec(trim(value.substr(i, comma - i)));
    i = comma + 1;
    if (spec.empty()) return error = "expected model specs separated by commas, not '" + shown(value) + "'", false;
    if (std::find(specs.begin(), specs.end(), spec) != specs.end()) return error = "'" + shown(spec) + "' listed twice", false;
    specs.push_back(spec);
  }
  if (specs.size() > max_models)
    return error = "at most " + std::to_string(max_models) + " models, not " + std::to_string(specs.size()), false;
  out = std::move(specs);
  return true;
}
}  // namespace

bool attract_recordings(const std::string& folder, std::vector<std::string>& out, std::string& error) {
  out.clear();
  DIR* dir = opendir(folder.c_str());
  if (!dir) return error = files::error_text(folder, "cannot read the folder", errno), false;
  while (const dirent* e = readdir(dir)) {
    const std::string name = e->d_name;
    if (name.size() <= 5 || name.compare(name.size() - 5, 5, ".fpen") != 0) continue;
    const std::string path = folder + (folder.back() == '/' ? "" : "/") + name;
    struct stat st {};
    if (stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) out.push_back(path);
  }
  closedir(dir);
  std::sort(out.begin(), out.end());
  if (out.empty()) return error = files::printable(folder) + ": no .fpen recordings in the folder", false;
  return true;
}

bool set(KioskSettings& k, std::string_view key, std::string_view value, std::string& error) {
  if (key == "palette") {
    std::vector<uint32_t> colours;
    if (!parse_palette(value, colours, error)) return false;
    k.palette = std::move(colours);
    return true;
  }
  if (key == "tool-strip-side") return one_of(tool_strip_sides, value, k.tool_strip_side, error);
  if (key == "barrel-button") return one_of(barrel_buttons, value, k.barrel_button, error);
  if (key == "idle-timeout") return parse_idle_timeout(value, k.idle_timeout_us, error);
  if (key == "gallery") return parse_folder(value, k.gallery, error);
  if (key == "gallery-keep-sessions") return parse_count(value, max_gallery_count, k.gallery_keep_sessions, error);
  if (key == "gallery-max-mb") return parse_count(value, max_gallery_count, k.gallery_max_mb, error);
  if (key == "attract-folder") return parse_attract_folder(value, k.attract_folder, error);
  if (key == "models") return parse_models(value, k.models, error);
  if (key == "pad-actions") {
    if (trim(value).empty()) return error = "expected CONTROL=ACTION,... (docs/INPUT.md)", false;
    k.pad_actions = std::string(trim(value));
    return true;
  }
  std::string list;
  for (std::string_view n : kiosk_keys) list += (list.empty() ? "" : ", ") + std::string(n);
  return error = "unknown key in [kiosk] (expected " + list + ")", false;
}

bool parse_text(std::string_view text, const std::string& name, PenSettings& out, std::string& error) {
  KioskSettings unused;
  return parse_text(text, name, out, unused, error);
}

bool parse_text(std::string_view text, const std::string& name, PenSettings& out, KioskSettings& kiosk, std::string& error) {
  // inih reads at most INI_MAX_LINE - 1 characters a line and takes the rest as another line;
  // a NUL would end the text early. Both are refused here with the right line number.
  int line = 1;
  size_t start = 0;
  for (size_t i = 0; i <= text.size(); ++i) {
    if (i < text.size() && text[i] == '\0')
      return error = name + ":" + std::to_string(line) + ": a NUL byte (not a text file)", false;
    if (i == text.size() || text[i] == '\n') {
      if (i - start > size_t(INI_MAX_LINE - 2))
        return error = name + ":" + std::to_string(line) + ": line longer than " + std::to_string(INI_MAX_LINE - 2) +
                       " characters",
               false;
      ++line;
      start = i + 1;
    }
  }
  ParseState st;
  st.rest = text;
  const int bad = ini_parse_stream(next_line, &st, on_key, &st);
  if (bad < 0) return error = name + ": cannot be read", false;
  if (bad > 0 && (st.error_line == 0 || bad < st.error_line))
    return error = name + ":" + std::to_string(bad) + ": expected [section], key = value or a comment", false;
  if (st.error_line) return error = name + ":" + std::to_string(st.error_line) + ": " + st.error, false;
  out = st.settings;
  kiosk = st.kiosk;
  return true;
}

bool load_file(const std::string& path, PenSettings& out, std::string& error) {
  KioskSettings unused;
  return load_file(path, out, unused, error);
}

bool load_file(const std::string& path, PenSettings& out, KioskSettings& kiosk, std::string& error) {
  constexpr uint64_t max_bytes = 1 << 20;  // far more than any configuration file
  std::string text;
  if (!files::read_file(path, max_bytes, text, error)) return false;
  return parse_text(text, path, out, kiosk, error);
}

std::string default_config_file() {
  struct stat sb{};
  std::string base;
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x == '/') base = x;
  else if (const char* h = std::getenv("HOME"); h && *h == '/') base = std::string(h) + "/.config";
  if (!base.empty()) {
    const std::string user = base + "/furrow/furrow.conf";
    if (stat(user.c_str(), &sb) == 0) return user;
  }
  const std::string system = "/etc/furrow/furrow.conf";
  return stat(system.c_str(), &sb) == 0 ? system : std::string();
}

PenFilters filters(const PenSettings& s) {
  PenFilters f;
  f.position = s.pen_filter;
  f.pressure = s.pressure_filter;
  return f;
}

process::ProcessOptions processing(const PenSettings& s, process::ProcessOptions o) {
  if (s.pressure_curve) o.curve = *s.pressure_curve;
  if (s.tip_on) o.tip_on = *s.tip_on;
  if (s.tip_off) o.tip_off = *s.tip_off;
  if (s.area) {
    o.area.left = (*s.area)[0];
    o.area.top = (*s.area)[1];
    o.area.right = (*s.area)[2];
    o.area.bottom = (*s.area)[3];
  }
  if (s.rotation) o.area.rotation = *s.rotation;
  if (s.left_handed) o.area.left_handed = *s.left_handed;
  if (s.stuck_tip_timeout_us) o.stuck_tip_timeout_us = *s.stuck_tip_timeout_us;
  if (s.proximity_timeout_us) o.proximity_timeout_us = *s.proximity_timeout_us;
  return o;
}

input::DeviceOptions device_options(const PenSettings& s, input::DeviceOptions d) {
  d.processing = processing(s, d.processing);
  if (s.stuck_tip_timeout_us) d.stuck_tip_timeout_us = s.stuck_tip_timeout_us;
  if (s.proximity_timeout_us) d.proximity_timeout_us = s.proximity_timeout_us;
  return d;
}

std::unique_ptr<PenSource> open_source(const std::string& text, const PenSettings& s, const input::DeviceOptions& device_base,
                                       const ReplayOptions& replay_options, std::string& error) {
  input::SourceSpec spec;
  if (!input::parse_source_spec(text, spec, error)) return nullptr;
  if (spec.is_device()) return input::open_source(spec, device_options(s, device_base), replay_options, error);
  std::unique_ptr<PenSource> source = input::open_source(spec, device_base, replay_options, error);
  if (!source || !s.changes_processing()) return source;
  // A recording already went through a tablet's processing when it was made: start from none.
  process::ProcessOptions as_recorded;
  as_recorded.tip_on = as_recorded.tip_off = 0;
  return process::make_processed_source(std::move(source), processing(s, as_recorded));
}

}  // namespace furrow::hal::settings
