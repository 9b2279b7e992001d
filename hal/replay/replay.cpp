// The .fpen recording: strict parser, crash-safe writer and the replay source.
#include "hal/replay/replay.hpp"

#include "files/files.hpp"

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

using files::printable;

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

}  // namespace

// The .fpen grammar, a line at a time: the whole-text parser and the file reader both feed it,
// so there is one parser of the format.
class RecordingParser {
 public:
  enum class Line : uint8_t { skipped, sample, failed };

  // One line, without its ending. A sample line gives its sample in `s`.
  Line feed(std::string_view line, PenSample& s, std::string& error) {
    ++line_;
    // A UTF-8 byte order mark from an editor is not content.
    if (line_ == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.size() > recording_max_line_length) {
      fail(line_, "line too long (" + num(int64_t(line.size())) + " characters; at most " +
                      num(int64_t(recording_max_line_length)) + ")", error);
      return Line::failed;
    }
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') return Line::skipped;
    std::string_view f[sample_field_count + 1];
    const int n = split(content, f, sample_field_count + 1);
    switch (stage_) {
      case Stage::version:
        if (!parse_version(f, n, error)) return Line::failed;
        stage_ = Stage::header;
        return Line::skipped;
      case Stage::header:
        if (f[0] != "samples") return parse_header_field(content, f, n, seen_, info_, error) ? Line::skipped : Line::failed;
        if (n != 1) return fail(line_, "'samples' takes no values", error), Line::failed;
        for (int k = 0; k < field_count; ++k)
          if (seen_[k] == 0)
            return fail(line_, std::string("missing header field '") + field_names[k] + "' before 'samples'", error),
                   Line::failed;
        stage_ = Stage::samples;
        return Line::skipped;
      case Stage::samples:
        s = PenSample{};
        if (!parse_sample(f, n, info_, s, error)) return Line::failed;
        if (samples_ > 0 && s.t_us < last_t_us_)
          return fail(line_, "t_us: " + num(s.t_us) + " is earlier than the previous sample's " + num(last_t_us_) +
                                 " (timestamps must not go backwards)", error),
                 Line::failed;
        last_t_us_ = s.t_us;
        ++samples_;
        return Line::sample;
    }
    return Line::failed;
  }

  // After the last line: whether the recording was complete.
  bool finish(std::string& error) {
    if (line_ == 0) return fail(1, "empty file (expected the version line 'furrow-pen 1')", error);
    if (stage_ == Stage::version)
      return fail(line_, "no version line (expected 'furrow-pen 1'): only comments and blank lines", error);
    if (stage_ == Stage::header) return fail(line_, "the file ends inside the header (no 'samples' line)", error);
    return true;
  }

  bool in_samples() const { return stage_ == Stage::samples; }
  const PenDeviceInfo& info() const { return info_; }
  size_t line() const { return line_; }

 private:
  bool fail(size_t line, const std::string& problem, std::string& error) {
    error = num(int64_t(line)) + ": " + problem;
    return false;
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

  enum class Stage : uint8_t { version, header, samples } stage_ = Stage::version;
  size_t seen_[field_count] = {};  // line of each header field, 0 while missing
  PenDeviceInfo info_;
  size_t line_ = 0;
  uint64_t samples_ = 0;
  int64_t last_t_us_ = 0;
};

namespace {

// Lines end in "\n" or "\r\n"; the last one may have no ending.
bool next_line(std::string_view& rest, std::string_view& line) {
  if (rest.empty()) return false;
  const size_t nl = rest.find('\n');
  line = rest.substr(0, nl);
  rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
  return true;
}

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


}  // namespace

bool parse_recording(std::string_view text, Recording& out, std::string& error) {
  // Into a fresh recording, so a failed parse leaves `out` as it was.
  Recording parsed;
  RecordingParser p;
  std::string_view line;
  PenSample s;
  bool reserved = false;
  while (next_line(text, line)) {
    const RecordingParser::Line r = p.feed(line, s, error);
    if (r == RecordingParser::Line::failed) return false;
    if (r != RecordingParser::Line::sample) continue;
    if (!reserved) {
      // A rough guess (a sample line is 30 to 60 bytes) saves most reallocations.
      parsed.samples.reserve(text.size() / 40 + 1);
      reserved = true;
    }
    parsed.samples.push_back(s);
  }
  if (!p.finish(error)) return false;
  parsed.info = p.info();
  out = std::move(parsed);
  return true;
}

// ---------------------------------------------------------------------------------------------
// Reading a file a chunk at a time

RecordingReader::RecordingReader() = default;

RecordingReader::~RecordingReader() {
  if (fd_ >= 0) ::close(fd_);
}

bool RecordingReader::stop(std::string& error, const std::string& problem) {
  error = printable(path_) + ":" + problem;
  error_ = error;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  return false;
}

bool RecordingReader::open(const std::string& path, std::string& error) {
  path_ = path;
  // Opened without blocking and looked at first: a FIFO or device is refused, not waited on.
  fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) return error = error_ = files::error_text(path, "cannot open", errno), false;
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    const bool dir = S_ISDIR(st.st_mode);
    ::close(fd_);
    fd_ = -1;
    return error = error_ = printable(path) + (dir ? ": is a directory, not a regular file" : ": not a regular file"), false;
  }
  parser_ = std::make_unique<RecordingParser>();
  // The header, up to its 'samples' line; the first sample is read ahead.
  while (!parser_->in_samples()) {
    std::string_view line;
    if (!next_file_line(line, error)) return false;
    if (at_end_) {
      std::string problem;
      parser_->finish(problem);
      return stop(error, problem);
    }
    PenSample ignored;
    std::string problem;
    if (parser_->feed(line, ignored, problem) == RecordingParser::Line::failed) return stop(error, problem);
  }
  info_ = parser_->info();
  return read_ahead(error);
}

// The next line of the file (without its '\n'), or at_end_ at the end. A line longer than the
// format allows is refused as soon as it is, without holding more of it.
bool RecordingReader::next_file_line(std::string_view& line, std::string& error) {
  for (;;) {
    const size_t nl = buffer_.find('\n', used_);
    if (nl != std::string::npos) {
      line = std::string_view(buffer_).substr(used_, nl - used_);
      used_ = nl + 1;
      return true;
    }
    if (buffer_.size() - used_ > recording_max_line_length + 1) {
      return stop(error, num(int64_t(parser_->line() + 1)) + ": line too long (more than " +
                             num(int64_t(recording_max_line_length)) + " characters)");
    }
    if (eof_) {
      at_end_ = used_ == buffer_.size();
      line = std::string_view(buffer_).substr(used_);
      used_ = buffer_.size();
      return true;
    }
    buffer_.erase(0, used_);
    used_ = 0;
    const size_t had = buffer_.size();
    buffer_.resize(had + read_chunk);
    ssize_t n;
    do n = ::read(fd_, buffer_.data() + had, read_chunk);
    while (n < 0 && errno == EINTR);
    if (n < 0) {
      const int err = errno;
      return stop(error, std::string(" read error: ") + std::strerror(err));
    }
    buffer_.resize(had + size_t(n));
    if (n == 0) eof_ = true;
  }
}

bool RecordingReader::read_ahead(std::string& error) {
  has_next_ = false;
  while (!at_end_) {
    std::string_view line;
    if (!next_file_line(line, error)) return false;
    if (at_end_) break;
    std::string problem;
    const RecordingParser::Line r = parser_->feed(line, next_, problem);
    if (r == RecordingParser::Line::failed) return stop(error, problem);
    if (r == RecordingParser::Line::sample) {
      has_next_ = true;
      return true;
    }
  }
  ::close(fd_);
  fd_ = -1;
  return true;
}

bool RecordingReader::next(PenSample& out) {
  if (!has_next_) return false;
  out = next_;
  std::string ignored;  // kept in error()
  if (!read_ahead(ignored)) has_next_ = false;
  return true;
}

bool validate_recording_file(const std::string& path, PenDeviceInfo& info, uint64_t& samples, std::string& error) {
  RecordingReader reader;
  if (!reader.open(path, error)) return false;
  info = reader.info();
  samples = 0;
  PenSample s;
  while (reader.next(s)) ++samples;
  if (!reader.error().empty()) return error = reader.error(), false;
  return true;
}

bool load_recording(const std::string& path, Recording& out, std::string& error) {
  std::string text;
  if (!files::read_file(path, uint64_t(recording_max_file_bytes), text, error)) return false;
  std::string problem;
  if (!parse_recording(text, out, problem)) {
    error = printable(path) + ":" + problem;
    return false;
  }
  return true;
}

std::string device_axes_problem(const PenDeviceInfo& info) {
  const AxisRange* axes[5] = {&info.x, &info.y, &info.pressure, &info.tilt_x, &info.tilt_y};
  const char* names[5] = {"x", "y", "pressure", "tilt_x", "tilt_y"};
  for (int k = 0; k < 5; ++k)
    if (axes[k]->min > axes[k]->max || axes[k]->resolution < 0)
      return std::string("invalid ") + names[k] + " range " + num(axes[k]->min) + ".." + num(axes[k]->max) +
             " (resolution " + num(axes[k]->resolution) + ")";
  return {};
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

bool RecordingWriter::open(const std::string& path, const PenDeviceInfo& info, std::string& error, OnFailure on_failure) {
  if (file_.is_open()) {
    error = printable(path) + ": cannot record: this writer is still recording " + printable(file_.path());
    return false;
  }
  if (path.empty()) {
    error = "cannot record: empty file name";
    return false;
  }
  if (const std::string problem = device_axes_problem(info); !problem.empty()) {
    error = printable(path) + ": cannot record: " + problem;
    return false;
  }

  // The temporary name is unique, so an interrupted recording left behind is never overwritten.
  on_failure_ = on_failure;
  if (!file_.open(path, error, on_failure == OnFailure::keep_written ? ".partial" : "")) return false;
  if (on_failure == OnFailure::keep_written) file_.keep_on_failure();
  const std::string header = format_recording_header(info);
  if (!file_.write(header)) {
    error = file_.error();
    file_.discard();
    return false;
  }
  info_ = info;
  error_.clear();
  last_t_us_ = 0;
  samples_ = 0;
  good_bytes_ = int64_t(header.size());
  failed_ = false;
  return true;
}

bool RecordingWriter::append_line(const std::string& line) {
  if (!write_all(file_.fd(), line.data(), line.size())) {
    const int err = errno;
    failed_ = true;
    // A live recording names the file that keeps its samples; a conversion, its output.
    const std::string& where = on_failure_ == OnFailure::keep_written ? file_.temp_path() : file_.path();
    error_ = printable(where) + ": write failed after " + num(samples_) + " samples: " + std::strerror(err);
    // Cut a partly written line so the file stays a valid recording of what came before.
    if (ftruncate(file_.fd(), off_t(good_bytes_)) != 0 || lseek(file_.fd(), 0, SEEK_END) < 0)
      error_ += " (and the last line could not be cut off)";
    return false;
  }
  good_bytes_ += int64_t(line.size());
  return true;
}

bool RecordingWriter::write_comment(std::string_view text) {
  if (!file_.is_open() || failed_) return false;
  std::string line = "# ";
  line += clean_line(std::string(text));
  line += '\n';
  return append_line(line);
}

bool RecordingWriter::sync() {
  if (!file_.is_open() || failed_) return false;
  if (!file_.sync()) {
    failed_ = true;
    error_ = file_.error();
    return false;
  }
  return true;
}

bool RecordingWriter::write(const PenSample& s) {
  if (!file_.is_open() || failed_) return false;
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
  if (!file_.is_open()) {
    error = "no recording is open";
    return false;
  }
  const std::string temp = file_.temp_path(), path = file_.path();
  std::string problem;
  if (failed_ && on_failure_ == OnFailure::write_nothing) {
    file_.discard();
    error = error_;
    return false;
  }
  // What was written is kept whatever happens: a failed move leaves it in the temporary file.
  if (!file_.commit(problem)) {
    error = problem + "; its samples are in " + printable(temp);
    return false;
  }
  if (failed_) {
    error = error_ + "; the " + num(samples_) + " samples before it are kept in " + printable(path);
    return false;
  }
  return true;
}

RecordingWriter::~RecordingWriter() {
  if (file_.is_open()) {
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

int64_t saturating_add(int64_t a, int64_t b) {
  int64_t r;
  if (__builtin_add_overflow(a, b, &r)) return b > 0 ? INT64_MAX : INT64_MIN;
  return r;
}

// Where a replay's samples come from: a recording in memory, or a file read as it plays.
class SampleFeed {
 public:
  virtual ~SampleFeed() = default;
  virtual bool next(PenSample& out) = 0;  // false at the end
  virtual const std::string& error() const = 0;  // set when the end was a failure
};

class RecordingFeed final : public SampleFeed {
 public:
  explicit RecordingFeed(std::vector<PenSample> samples) : samples_(std::move(samples)) {}
  bool next(PenSample& out) override {
    if (next_ == samples_.size()) return false;
    out = samples_[next_++];
    return true;
  }
  const std::string& error() const override { return error_; }

 private:
  std::vector<PenSample> samples_;
  size_t next_ = 0;
  std::string error_;
};

class FileFeed final : public SampleFeed {
 public:
  explicit FileFeed(std::unique_ptr<RecordingReader> reader) : reader_(std::move(reader)) {}
  bool next(PenSample& out) override { return reader_->next(out); }
  const std::string& error() const override { return reader_->error(); }

 private:
  std::unique_ptr<RecordingReader> reader_;
};

class ReplaySource final : public PenSource {
 public:
  ReplaySource(PenDeviceInfo info, std::unique_ptr<SampleFeed> feed, const ReplayOptions& o)
      : info_(std::move(info)),
        feed_(std::move(feed)),
        pace_(o.pace),
        chunk_(o.max_samples_per_read < 1 ? 1 : size_t(o.max_samples_per_read)),
        max_pause_us_(o.max_pause_us) {
    has_next_ = feed_->next(next_);
  }

  const PenDeviceInfo& info() const override { return info_; }
  const std::string& error() const override { return error_; }

  SourceState read(std::vector<PenSample>& out, int64_t now_us) override {
    if (!has_next_) return end_state();
    if (!started_) {
      started_ = true;
      start_now_us_ = now_us;
    }
    const int64_t elapsed = saturating_sub(now_us, start_now_us_);
    for (size_t n = 0; n < chunk_ && has_next_ && (pace_ == ReplayPace::fast || next_offset_ <= elapsed); ++n) {
      out.push_back(next_);
      advance();
    }
    return has_next_ ? SourceState::active : end_state();
  }

  int64_t next_due_us() const override {
    if (!has_next_) return -1;
    if (!started_ || pace_ == ReplayPace::fast) return 0;  // due at the first read, or at once
    return saturating_add(start_now_us_, next_offset_);
  }

 private:
  // A file that turned out bad after it was checked (it changed meanwhile) fails the replay.
  SourceState end_state() {
    if (feed_->error().empty()) return SourceState::finished;
    error_ = feed_->error();
    return SourceState::failed;
  }

  // Moves past one sample and finds when the next is due: its offset from the first sample,
  // with every pause longer than max_pause_us cut to it.
  void advance() {
    const int64_t t = next_.t_us;
    has_next_ = feed_->next(next_);
    if (!has_next_) return;
    int64_t pause = saturating_sub(next_.t_us, t);
    if (max_pause_us_ > 0 && pause > max_pause_us_) pause = max_pause_us_;
    // Far enough for any recording (70,000 years), near enough that a caller's clock can reach it.
    constexpr int64_t max_offset = INT64_MAX / 4;
    next_offset_ = std::min(saturating_add(next_offset_, pause), max_offset);
  }

  PenDeviceInfo info_;
  std::unique_ptr<SampleFeed> feed_;
  ReplayPace pace_;
  size_t chunk_;
  int64_t max_pause_us_;
  PenSample next_{};
  bool has_next_ = false;
  int64_t next_offset_ = 0;  // of next_, from the first sample
  bool started_ = false;
  int64_t start_now_us_ = 0;
  std::string error_;
};

}  // namespace

std::unique_ptr<PenSource> make_replay_source(Recording recording, const ReplayOptions& options) {
  return std::make_unique<ReplaySource>(std::move(recording.info),
                                        std::make_unique<RecordingFeed>(std::move(recording.samples)), options);
}

std::unique_ptr<PenSource> open_replay_file(const std::string& path, const ReplayOptions& options, std::string& error,
                                            bool checked) {
  PenDeviceInfo info;
  uint64_t samples = 0;
  if (!checked && !validate_recording_file(path, info, samples, error)) return nullptr;
  auto reader = std::make_unique<RecordingReader>();
  if (!reader->open(path, error)) return nullptr;
  info = reader->info();
  return std::make_unique<ReplaySource>(std::move(info), std::make_unique<FileFeed>(std::move(reader)), options);
}

std::unique_ptr<PenSource> make_replay_source(Recording recording, ReplayPace pace, int max_samples_per_read) {
  ReplayOptions o;
  o.pace = pace;
  o.max_samples_per_read = max_samples_per_read;
  return make_replay_source(std::move(recording), o);
}

}  // namespace furrow::hal
