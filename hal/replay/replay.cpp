// The .fpen recording: strict parser, crash-safe writer and the replay source.
#include "hal/replay/replay.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

namespace furrow::hal {
namespace {

constexpr std::string_view magic = "furrow-pen";
constexpr int sample_field_count = 8;
constexpr const char* sample_columns = "t_us x y pressure tilt_x tilt_y tool flags";

// A piece of the input for an error message: short, on one line, printable.
std::string quote(std::string_view s) {
  std::string q = "'";
  size_t n = 0;
  for (unsigned char c : s) {
    if (n++ == 32) {
      q += "...";
      break;
    }
    if (c >= 0x20 && c < 0x7f) {
      q += char(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", unsigned(c));
      q += hex;
    }
  }
  return q + "'";
}

std::string num(int64_t v) { return std::to_string(v); }

// A file name for a one-line message.
std::string printable(const std::string& path) {
  std::string out = path;
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return out;
}

bool is_blank(char c) { return c == ' ' || c == '\t'; }

// Splits on runs of spaces and tabs; keeps the first `max` fields and returns how many there are.
int split(std::string_view line, std::string_view* fields, int max) {
  int n = 0;
  size_t i = 0;
  for (;;) {
    while (i < line.size() && is_blank(line[i])) ++i;
    if (i == line.size()) return n;
    size_t j = i;
    while (j < line.size() && !is_blank(line[j])) ++j;
    if (n < max) fields[n] = line.substr(i, j - i);
    ++n;
    i = j;
  }
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

enum class IntParse { ok, not_integer, too_big };

IntParse parse_int(std::string_view s, int64_t& v) {
  const char* end = s.data() + s.size();
  const auto [p, ec] = std::from_chars(s.data(), end, v);
  if (ec == std::errc::result_out_of_range) return IntParse::too_big;
  if (ec != std::errc() || p != end) return IntParse::not_integer;
  return IntParse::ok;
}

enum Field : int { f_device, f_x, f_y, f_pressure, f_tilt_x, f_tilt_y, field_count };
constexpr const char* field_names[field_count] = {"device", "x", "y", "pressure", "tilt_x", "tilt_y"};

AxisRange* axis_of(PenDeviceInfo& info, int f) {
  switch (f) {
    case f_x: return &info.x;
    case f_y: return &info.y;
    case f_pressure: return &info.pressure;
    case f_tilt_x: return &info.tilt_x;
    case f_tilt_y: return &info.tilt_y;
    default: return nullptr;
  }
}

class Parser {
 public:
  explicit Parser(std::string_view text) : rest_(text) {}

  bool run(Recording& out, std::string& error) {
    // A UTF-8 byte order mark from an editor is not content.
    if (rest_.substr(0, 3) == "\xEF\xBB\xBF") rest_.remove_prefix(3);
    if (rest_.empty()) return fail(1, "empty file (expected the version line 'furrow-pen 1')", error);

    enum class Stage { version, header, samples } stage = Stage::version;
    size_t seen[field_count] = {};  // line of each header field, 0 while missing
    std::string_view line;
    while (next_line(line)) {
      if (line.size() > recording_max_line_length)
        return fail(line_, "line too long (" + num(int64_t(line.size())) + " characters; at most " +
                               num(int64_t(recording_max_line_length)) + ")", error);
      const std::string_view content = trim(line);
      if (content.empty() || content.front() == '#') continue;

      std::string_view f[sample_field_count + 1];
      const int n = split(content, f, sample_field_count + 1);
      switch (stage) {
        case Stage::version:
          if (!parse_version(f, n, error)) return false;
          stage = Stage::header;
          break;
        case Stage::header:
          if (f[0] == "samples") {
            if (n != 1) return fail(line_, "'samples' takes no values", error);
            for (int k = 0; k < field_count; ++k)
              if (seen[k] == 0)
                return fail(line_, std::string("missing header field '") + field_names[k] + "' before 'samples'", error);
            stage = Stage::samples;
            // A rough guess (a sample line is 30 to 60 bytes) saves most reallocations.
            out.samples.reserve(rest_.size() / 40);
          } else if (!parse_header_field(content, f, n, seen, out.info, error)) {
            return false;
          }
          break;
        case Stage::samples: {
          PenSample s;
          if (!parse_sample(f, n, out.info, s, error)) return false;
          if (!out.samples.empty() && s.t_us < out.samples.back().t_us)
            return fail(line_, "t_us: " + num(s.t_us) + " is earlier than the previous sample's " +
                                   num(out.samples.back().t_us) + " (timestamps must not go backwards)", error);
          out.samples.push_back(s);
          break;
        }
      }
    }
    if (stage == Stage::version)
      return fail(std::max<size_t>(line_, 1), "no version line (expected 'furrow-pen 1'): only comments and blank lines", error);
    if (stage == Stage::header)
      return fail(line_, "the file ends inside the header (no 'samples' line)", error);
    return true;
  }

 private:
  bool fail(size_t line, const std::string& problem, std::string& error) {
    error = num(int64_t(line)) + ": " + problem;
    return false;
  }

  // Lines end in "\n" or "\r\n"; the last one may have no ending.
  bool next_line(std::string_view& line) {
    if (rest_.empty()) return false;
    const size_t nl = rest_.find('\n');
    if (nl == std::string_view::npos) {
      line = rest_;
      rest_ = {};
    } else {
      line = rest_.substr(0, nl);
      rest_.remove_prefix(nl + 1);
    }
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_;
    return true;
  }

  bool parse_version(const std::string_view* f, int n, std::string& error) {
    if (f[0] != magic)
      return fail(line_, "not a Furrow pen recording: expected 'furrow-pen 1' first, found " + quote(f[0]), error);
    if (n != 2) return fail(line_, "the version line must be 'furrow-pen VERSION'", error);
    int64_t v = 0;
    if (parse_int(f[1], v) != IntParse::ok) return fail(line_, "version " + quote(f[1]) + " is not a number", error);
    if (v != recording_version)
      return fail(line_, "unsupported recording version " + num(v) + " (this program reads version " +
                             num(recording_version) + ")", error);
    return true;
  }

  bool parse_header_field(std::string_view content, const std::string_view* f, int n, size_t* seen,
                          PenDeviceInfo& info, std::string& error) {
    int field = -1;
    for (int k = 0; k < field_count; ++k)
      if (f[0] == field_names[k]) field = k;
    if (field < 0) {
      // A sample line before 'samples' is the likeliest cause; say so.
      int64_t ignored;
      if (parse_int(f[0], ignored) == IntParse::ok)
        return fail(line_, "sample line inside the header (the header ends with a 'samples' line)", error);
      return fail(line_, "unknown header field " + quote(f[0]), error);
    }
    if (seen[field] != 0)
      return fail(line_, std::string("duplicate header field '") + field_names[field] + "' (first on line " +
                             num(int64_t(seen[field])) + ")", error);
    seen[field] = line_;

    if (field == f_device) {
      const std::string_view name = trim(content.substr(f[0].size()));
      for (unsigned char c : name)
        if ((c < 0x20 && c != '\t') || c == 0x7f) return fail(line_, "device name contains a control character", error);
      info.name.assign(name);
      return true;
    }
    const std::string key = field_names[field];
    if (n != 4) return fail(line_, key + ": expected '" + key + " MIN MAX RESOLUTION', found " + num(n - 1) + " values", error);
    int64_t v[3];
    const char* what[3] = {"minimum", "maximum", "resolution"};
    for (int k = 0; k < 3; ++k) {
      const IntParse r = parse_int(f[k + 1], v[k]);
      if (r == IntParse::not_integer) return fail(line_, key + ": " + what[k] + " " + quote(f[k + 1]) + " is not an integer", error);
      if (r == IntParse::too_big || v[k] < INT32_MIN || v[k] > INT32_MAX)
        return fail(line_, key + ": " + what[k] + " " + quote(f[k + 1]) + " does not fit in 32 bits", error);
    }
    if (v[0] > v[1]) return fail(line_, key + ": minimum " + num(v[0]) + " is greater than maximum " + num(v[1]), error);
    if (v[2] < 0) return fail(line_, key + ": resolution " + num(v[2]) + " is negative", error);
    *axis_of(info, field) = AxisRange{int32_t(v[0]), int32_t(v[1]), int32_t(v[2])};
    return true;
  }

  bool parse_sample(const std::string_view* f, int n, const PenDeviceInfo& info, PenSample& s, std::string& error) {
    if (n != sample_field_count)
      return fail(line_, "expected " + num(sample_field_count) + " fields (" + sample_columns + "), found " + num(n), error);
    int64_t t = 0;
    const IntParse rt = parse_int(f[0], t);
    if (rt == IntParse::not_integer) return fail(line_, "t_us: " + quote(f[0]) + " is not an integer", error);
    if (rt == IntParse::too_big) return fail(line_, "t_us: " + quote(f[0]) + " is too large", error);
    if (t < 0) return fail(line_, "t_us: " + num(t) + " is negative", error);
    s.t_us = t;

    const char* names[5] = {"x", "y", "pressure", "tilt_x", "tilt_y"};
    const AxisRange* ranges[5] = {&info.x, &info.y, &info.pressure, &info.tilt_x, &info.tilt_y};
    int32_t* dest[5] = {&s.x, &s.y, &s.pressure, &s.tilt_x, &s.tilt_y};
    for (int k = 0; k < 5; ++k) {
      int64_t v = 0;
      const IntParse r = parse_int(f[k + 1], v);
      if (r == IntParse::not_integer) return fail(line_, std::string(names[k]) + ": " + quote(f[k + 1]) + " is not an integer", error);
      if (r == IntParse::too_big || v < ranges[k]->min || v > ranges[k]->max)
        return fail(line_, std::string(names[k]) + ": " + quote(f[k + 1]) + " is outside the device range " +
                               num(ranges[k]->min) + ".." + num(ranges[k]->max), error);
      *dest[k] = int32_t(v);
    }

    const std::string_view tool = f[6];
    if (tool == "p") s.tool = PenTool::pen;
    else if (tool == "e") s.tool = PenTool::eraser;
    else if (tool == "-") s.tool = PenTool::none;
    else return fail(line_, "tool: unknown tool " + quote(tool) + " (expected p for pen, e for eraser or - for none)", error);

    const std::string_view flags = f[7];
    if (flags != "-") {
      for (size_t i = 0; i < flags.size(); ++i) {
        const char c = flags[i];
        uint32_t button = 0;
        bool* flag = nullptr;
        switch (c) {
          case 'r': flag = &s.in_proximity; break;
          case 'd': flag = &s.tip_down; break;
          case '1': button = button_stylus; break;
          case '2': button = button_stylus2; break;
          case '3': button = button_stylus3; break;
          default:
            return fail(line_, "flags: unknown flag " + quote(flags.substr(i, 1)) + " in " + quote(flags) +
                                   " (expected r, d, 1, 2, 3, or - for none)", error);
        }
        if ((flag && *flag) || (button && (s.buttons & button)))
          return fail(line_, "flags: " + quote(flags.substr(i, 1)) + " given twice in " + quote(flags), error);
        if (flag) *flag = true;
        s.buttons |= button;
      }
    }
    return true;
  }

  std::string_view rest_;
  size_t line_ = 0;
};

// Text for a device name or comment line: no control characters, no surrounding blanks and
// short enough that the line stays far below recording_max_line_length.
std::string clean_line(const std::string& text) {
  constexpr size_t max_text = 256;
  std::string out = text;
  if (out.size() > max_text) {
    size_t cut = max_text;
    while (cut > 0 && (static_cast<unsigned char>(out[cut]) & 0xC0) == 0x80) --cut;  // not inside a UTF-8 character
    out.resize(cut);
  }
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
  return std::string(trim(out));
}

void append_axis(std::string& s, const char* key, const AxisRange& a) {
  s += key;
  s += ' ' + num(a.min) + ' ' + num(a.max) + ' ' + num(a.resolution) + '\n';
}

int32_t clamp_to(int32_t v, const AxisRange& a) { return v < a.min ? a.min : (v > a.max ? a.max : v); }

bool valid_axis(const AxisRange& a) { return a.min <= a.max && a.resolution >= 0; }

// Writes all of `data` (write(2) may write less than asked).
bool write_all(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t w = ::write(fd, data, size);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += w;
    size -= size_t(w);
  }
  return true;
}

std::string dir_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

bool parse_recording(std::string_view text, Recording& out, std::string& error) {
  // Into a fresh recording, so a failed parse leaves `out` as it was.
  Recording parsed;
  Parser p(text);
  if (!p.run(parsed, error)) return false;
  out = std::move(parsed);
  return true;
}

bool load_recording(const std::string& path, Recording& out, std::string& error) {
  // O_NONBLOCK: a FIFO or device given by mistake must not hang the kiosk.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  const int open_errno = errno;
  const std::string name = printable(path);
  if (fd < 0) {
    error = name + ": cannot open: " + std::strerror(open_errno);
    return false;
  }
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    error = name + (S_ISDIR(st.st_mode) ? ": is a directory, not a recording" : ": not a regular file");
    ::close(fd);
    return false;
  }
  if (st.st_size > recording_max_file_bytes) {
    error = name + ": too large for a recording (" + num(int64_t(st.st_size)) + " bytes; at most " +
            num(recording_max_file_bytes) + ")";
    ::close(fd);
    return false;
  }
  // The file may still be growing (a recording in progress): read to its end, within the limit.
  std::string text;
  text.resize(size_t(st.st_size) + 1);
  size_t used = 0;
  for (;;) {
    if (used == text.size()) {
      if (int64_t(text.size()) > recording_max_file_bytes) {
        error = name + ": too large for a recording (more than " + num(recording_max_file_bytes) + " bytes)";
        ::close(fd);
        return false;
      }
      text.resize(text.size() * 2);
    }
    const ssize_t r = ::read(fd, text.data() + used, text.size() - used);
    if (r < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      error = name + ": cannot read: " + std::strerror(err);
      ::close(fd);
      return false;
    }
    if (r == 0) break;
    used += size_t(r);
  }
  ::close(fd);
  text.resize(used);
  std::string problem;
  if (!parse_recording(text, out, problem)) {
    error = name + ":" + problem;
    return false;
  }
  return true;
}

std::string format_recording_header(const PenDeviceInfo& info) {
  std::string s = "# Furrow pen recording (format: docs/RECORDING.md)\n";
  s += std::string(magic) + ' ' + num(recording_version) + '\n';
  const std::string name = clean_line(info.name);
  s += name.empty() ? "device\n" : "device " + name + '\n';
  append_axis(s, "x", info.x);
  append_axis(s, "y", info.y);
  append_axis(s, "pressure", info.pressure);
  append_axis(s, "tilt_x", info.tilt_x);
  append_axis(s, "tilt_y", info.tilt_y);
  s += "samples\n";
  s += std::string("# ") + sample_columns + '\n';
  return s;
}

std::string format_sample(const PenSample& s) {
  char buf[128];
  char* p = buf;
  char* const end = buf + sizeof buf;
  const int64_t values[6] = {s.t_us, s.x, s.y, s.pressure, s.tilt_x, s.tilt_y};
  for (int64_t v : values) {
    p = std::to_chars(p, end, v).ptr;  // 6 numbers of at most 20 characters fit
    *p++ = ' ';
  }
  *p++ = s.tool == PenTool::pen ? 'p' : (s.tool == PenTool::eraser ? 'e' : '-');
  *p++ = ' ';
  char* const flags = p;
  if (s.in_proximity) *p++ = 'r';
  if (s.tip_down) *p++ = 'd';
  if (s.buttons & button_stylus) *p++ = '1';
  if (s.buttons & button_stylus2) *p++ = '2';
  if (s.buttons & button_stylus3) *p++ = '3';
  if (p == flags) *p++ = '-';
  *p++ = '\n';
  return std::string(buf, p);
}

bool RecordingWriter::open(const std::string& path, const PenDeviceInfo& info, std::string& error) {
  if (fd_ >= 0) {
    error = printable(path) + ": cannot record: this writer is still recording " + printable(path_);
    return false;
  }
  if (path.empty()) {
    error = "cannot record: empty file name";
    return false;
  }
  const AxisRange* axes[5] = {&info.x, &info.y, &info.pressure, &info.tilt_x, &info.tilt_y};
  const char* names[5] = {"x", "y", "pressure", "tilt_x", "tilt_y"};
  for (int k = 0; k < 5; ++k)
    if (!valid_axis(*axes[k])) {
      error = printable(path) + ": cannot record: invalid " + names[k] + " range " + num(axes[k]->min) + ".." +
              num(axes[k]->max) + " (resolution " + num(axes[k]->resolution) + ")";
      return false;
    }

  // The temporary name is unique, so an interrupted recording left behind is never overwritten.
  std::string tmpl = path + ".XXXXXX.partial";
  const int fd = mkostemps(tmpl.data(), 8, O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    error = printable(path) + ": cannot create a temporary file beside it: " + std::strerror(err);
    return false;
  }
  fchmod(fd, 0644);  // mkstemp makes it private; a recording is an ordinary file
  const std::string header = format_recording_header(info);
  if (!write_all(fd, header.data(), header.size())) {
    const int err = errno;
    error = printable(tmpl) + ": cannot write: " + std::strerror(err);
    ::close(fd);
    ::unlink(tmpl.c_str());
    return false;
  }
  fd_ = fd;
  path_ = path;
  tmp_path_ = tmpl;
  info_ = info;
  error_.clear();
  last_t_us_ = 0;
  samples_ = 0;
  good_bytes_ = int64_t(header.size());
  failed_ = false;
  return true;
}

bool RecordingWriter::append_line(const std::string& line) {
  if (!write_all(fd_, line.data(), line.size())) {
    const int err = errno;
    failed_ = true;
    error_ = printable(tmp_path_) + ": write failed after " + num(samples_) + " samples: " + std::strerror(err);
    // Cut a partly written line so the file stays a valid recording of what came before.
    if (ftruncate(fd_, off_t(good_bytes_)) != 0 || lseek(fd_, 0, SEEK_END) < 0)
      error_ += " (and the last line could not be cut off)";
    return false;
  }
  good_bytes_ += int64_t(line.size());
  return true;
}

bool RecordingWriter::write_comment(std::string_view text) {
  if (fd_ < 0 || failed_) return false;
  std::string line = "# ";
  line += clean_line(std::string(text));
  line += '\n';
  return append_line(line);
}

bool RecordingWriter::sync() {
  if (fd_ < 0 || failed_) return false;
  if (fdatasync(fd_) != 0) {
    const int err = errno;
    failed_ = true;
    error_ = printable(tmp_path_) + ": cannot sync: " + std::strerror(err);
    return false;
  }
  return true;
}

bool RecordingWriter::write(const PenSample& s) {
  if (fd_ < 0 || failed_) return false;
  PenSample c = s;
  c.x = clamp_to(c.x, info_.x);
  c.y = clamp_to(c.y, info_.y);
  c.pressure = clamp_to(c.pressure, info_.pressure);
  c.tilt_x = clamp_to(c.tilt_x, info_.tilt_x);
  c.tilt_y = clamp_to(c.tilt_y, info_.tilt_y);
  if (c.t_us < last_t_us_) c.t_us = last_t_us_;  // also lifts a negative first timestamp to 0
  if (!append_line(format_sample(c))) return false;
  last_t_us_ = c.t_us;
  ++samples_;
  return true;
}

bool RecordingWriter::close(std::string& error) {
  if (fd_ < 0) {
    error = "no recording is open";
    return false;
  }
  bool ok = !failed_;
  std::string problem = error_;
  if (fsync(fd_) != 0 && ok) {
    const int err = errno;
    ok = false;
    problem = printable(tmp_path_) + ": cannot sync: " + std::strerror(err);
  }
  if (::close(fd_) != 0 && ok) {
    const int err = errno;
    ok = false;
    problem = printable(tmp_path_) + ": cannot close: " + std::strerror(err);
  }
  fd_ = -1;
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    error = printable(path_) + ": cannot move the recording into place: " + std::strerror(err) + "; its samples are in " +
            printable(tmp_path_);
    return false;
  }
  // Make the rename itself durable.
  const int dir = ::open(dir_of(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    fsync(dir);
    ::close(dir);
  }
  if (!ok) {
    error = problem + "; the " + num(samples_) + " samples before it are kept in " + printable(path_);
    return false;
  }
  return true;
}

RecordingWriter::~RecordingWriter() {
  if (fd_ >= 0) {
    std::string ignored;
    close(ignored);
  }
}

namespace {

int64_t saturating_sub(int64_t a, int64_t b) {
  int64_t r;
  if (__builtin_sub_overflow(a, b, &r)) return b < 0 ? INT64_MAX : INT64_MIN;
  return r;
}

class ReplaySource final : public PenSource {
 public:
  ReplaySource(Recording recording, ReplayPace pace, int max_per_read)
      : rec_(std::move(recording)), pace_(pace), chunk_(max_per_read < 1 ? 1 : size_t(max_per_read)) {}

  const PenDeviceInfo& info() const override { return rec_.info; }
  const std::string& error() const override { return error_; }

  SourceState read(std::vector<PenSample>& out, int64_t now_us) override {
    const size_t total = rec_.samples.size();
    const std::vector<PadEvent>& pad = rec_.pad_events;
    if (next_ == total && next_pad_ == pad.size()) return SourceState::finished;
    if (!started_) {
      started_ = true;
      start_now_us_ = now_us;
      origin_t_us_ = total ? rec_.samples.front().t_us : pad.front().t_us;
      if (!pad.empty()) origin_t_us_ = std::min(origin_t_us_, pad.front().t_us);
    }
    const int64_t elapsed = saturating_sub(now_us, start_now_us_);
    const size_t limit = next_ + std::min(chunk_, total - next_);
    size_t end = next_;
    if (pace_ == ReplayPace::fast) {
      end = limit;
    } else {
      while (end < limit && saturating_sub(rec_.samples[end].t_us, origin_t_us_) <= elapsed) ++end;
    }
    out.insert(out.end(), rec_.samples.begin() + ptrdiff_t(next_), rec_.samples.begin() + ptrdiff_t(end));
    next_ = end;
    // Pad events are due by the same clock as the samples.
    while (next_pad_ < pad.size() &&
           (pace_ == ReplayPace::fast || saturating_sub(pad[next_pad_].t_us, origin_t_us_) <= elapsed))
      pad_due_.push_back(pad[next_pad_++]);
    return next_ == total && next_pad_ == pad.size() ? SourceState::finished : SourceState::active;
  }

  void read_pad(std::vector<PadEvent>& out) override {
    out.insert(out.end(), pad_due_.begin(), pad_due_.end());
    pad_due_.clear();
  }

 private:
  Recording rec_;
  ReplayPace pace_;
  size_t chunk_;
  size_t next_ = 0, next_pad_ = 0;
  std::vector<PadEvent> pad_due_;
  bool started_ = false;
  int64_t start_now_us_ = 0, origin_t_us_ = 0;
  std::string error_;
};

}  // namespace

std::unique_ptr<PenSource> make_replay_source(Recording recording, ReplayPace pace, int max_samples_per_read) {
  return std::make_unique<ReplaySource>(std::move(recording), pace, max_samples_per_read);
}

}  // namespace furrow::hal
