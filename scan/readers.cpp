// Point file readers: OFF, OBJ (vertices and faces), XYZ / PWN, PLY (ascii and binary).
//
// Every reader works on a stream of lines (and bytes, for binary PLY), from memory or read from
// the file a chunk at a time, reports the first problem with its line (text) or vertex / face
// number (binary) as soon as it reaches it, and never trusts a count in a header further than
// the bytes that are actually there, nor beyond max_points and max_triangles.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <string_view>

#include "files/files.hpp"
#include "scan/scan.hpp"

namespace furrow::scan {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

constexpr size_t max_line_bytes = size_t(1) << 20;

// Where a parser's bytes come from: a file image in memory, or a file read a chunk at a time, so
// that a huge file is never held whole and its first bad line is reported as soon as it is read.
// Lines are handed out without their '\n' and counted from 1; a line longer than max_line_bytes
// is refused (in memory too, so both give one answer). A view stays valid until the next call.
class Source {
 public:
  Source(const char* begin, const char* end) : p_(begin), end_(end), size_(uint64_t(end - begin)) {}
  Source(int fd, uint64_t size) : fd_(fd), size_(size), buffer_(buffer_bytes), at_end_(false) {
    p_ = end_ = buffer_.data();
  }

  bool next_line(std::string_view& line) {
    for (;;) {
      const char* nl = static_cast<const char*>(std::memchr(p_, '\n', size_t(end_ - p_)));
      if (nl || at_end_) {
        if (!nl && p_ == end_) return false;
        const char* stop = nl ? nl : end_;
        if (size_t(stop - p_) > max_line_bytes) return too_long();
        line = std::string_view(p_, size_t(stop - p_));
        p_ = nl ? nl + 1 : end_;
        ++number_;
        if (!content_) content_ = std::any_of(line.begin(), line.end(), [](char c) { return !is_space(c); });
        return true;
      }
      if (size_t(end_ - p_) > max_line_bytes) return too_long();
      if (!fill()) return false;
    }
  }
  // The next n bytes (binary data), or nullptr if fewer remain.
  const uint8_t* take(size_t n) {
    while (size_t(end_ - p_) < n) {
      if (at_end_ || n > max_line_bytes) return nullptr;
      if (!fill()) return nullptr;
    }
    content_ = true;
    const char* at = p_;
    p_ += n;
    return reinterpret_cast<const uint8_t*>(at);
  }
  size_t line_number() const { return number_; }
  // Bytes of the input not yet handed out (by its size when opened).
  uint64_t bytes_left() const {
    const uint64_t handed = read_ - uint64_t(end_ - p_);
    return fd_ < 0 ? uint64_t(end_ - p_) : (size_ > handed ? size_ - handed : 0);
  }
  bool saw_content() const { return content_; }
  // Set when reading failed or a line was too long; it is the answer whatever the parser says.
  const std::string& failure() const { return failure_; }

 private:
  static constexpr size_t buffer_bytes = size_t(4) << 20;
  // Moves what is left to the front and reads more after it; false (at_end_) at the end.
  bool fill() {
    if (fd_ < 0) return at_end_ = true, false;
    const size_t left = size_t(end_ - p_);
    std::memmove(buffer_.data(), p_, left);
    p_ = buffer_.data();
    end_ = p_ + left;
    for (;;) {
      const ssize_t n = ::read(fd_, buffer_.data() + left, buffer_.size() - left);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) failure_ = std::string("read error: ") + std::strerror(errno);
      if (n <= 0) return at_end_ = true, false;
      read_ += uint64_t(n);
      if (read_ > max_input_bytes) {  // grown past the limit since it was opened
        failure_ = "too large (more than " + std::to_string(max_input_bytes) + " bytes)";
        return at_end_ = true, false;
      }
      end_ += n;
      return true;
    }
  }
  bool too_long() {
    failure_ = "line " + std::to_string(number_ + 1) + ": longer than " + std::to_string(max_line_bytes) +
               " bytes (not a point file?)";
    p_ = end_;
    at_end_ = true;
    return false;
  }

  const char* p_;
  const char* end_;
  int fd_ = -1;
  uint64_t size_ = 0, read_ = 0;
  std::vector<char> buffer_;
  bool at_end_ = true;
  bool content_ = false;
  size_t number_ = 0;
  std::string failure_;
};

std::string_view strip_comment(std::string_view line) {
  const size_t hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

// Whitespace-separated tokens of one line.
class Tokens {
 public:
  explicit Tokens(std::string_view s) : s_(s) {}
  bool next(std::string_view& token) {
    while (i_ < s_.size() && is_space(s_[i_])) ++i_;
    if (i_ >= s_.size()) return false;
    const size_t start = i_;
    while (i_ < s_.size() && !is_space(s_[i_])) ++i_;
    token = s_.substr(start, i_ - start);
    return true;
  }
  size_t count() const {
    Tokens copy(s_);
    std::string_view t;
    size_t n = 0;
    while (copy.next(t)) ++n;
    return n;
  }

 private:
  std::string_view s_;
  size_t i_ = 0;
};

enum class NumberStatus { ok, not_a_number, non_finite, out_of_range };

NumberStatus parse_double(std::string_view token, double& out) {
  if (!token.empty() && token[0] == '+') token.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  if (ec == std::errc::result_out_of_range && ptr == token.data() + token.size()) return NumberStatus::out_of_range;
  if (ec != std::errc() || ptr != token.data() + token.size()) return NumberStatus::not_a_number;
  return std::isfinite(out) ? NumberStatus::ok : NumberStatus::non_finite;
}

bool parse_count(std::string_view token, uint64_t& out) {
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && ptr == token.data() + token.size();
}

std::string quoted(std::string_view token) {
  std::string t(token.substr(0, 40));
  for (char& c : t)
    if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
  return "'" + t + (token.size() > 40 ? "...'" : "'");
}

std::string at_line(size_t line, const std::string& what) { return "line " + std::to_string(line) + ": " + what; }

// Reads `n` numbers from `tokens` into `values`; false with `problem` set otherwise.
bool read_numbers(Tokens& tokens, size_t n, double* values, size_t line, std::string& problem) {
  for (size_t i = 0; i < n; ++i) {
    std::string_view t;
    if (!tokens.next(t)) {
      problem = at_line(line, "expected " + std::to_string(n) + " numbers, found " + std::to_string(i));
      return false;
    }
    const NumberStatus s = parse_double(t, values[i]);
    if (s == NumberStatus::non_finite) {
      problem = at_line(line, "non-finite number " + quoted(t));
      return false;
    }
    if (s == NumberStatus::out_of_range) {
      problem = at_line(line, "number beyond the floating-point range " + quoted(t));
      return false;
    }
    if (s != NumberStatus::ok) {
      problem = at_line(line, "not a number: " + quoted(t));
      return false;
    }
  }
  return true;
}

// A header count that promises more vertices than bytes left cannot be honoured; reserving it
// would only risk a huge allocation. What is reserved but never filled costs address space only.
size_t safe_reserve(uint64_t claimed, uint64_t bytes_left, size_t min_bytes_per_item) {
  const uint64_t possible = bytes_left / std::max<size_t>(min_bytes_per_item, 1) + 1;
  return size_t(std::min({claimed, possible, max_points}));
}

std::string too_many(const char* what, uint64_t limit) {
  return std::string("more than ") + std::to_string(limit) + " " + what +
         " (the most one build holds in memory); thin the scan first, e.g. keep every second point";
}

// Counts a header declares, refused before anything is read or allocated for them.
bool within_limits(uint64_t points, uint64_t faces, std::string& problem) {
  if (points > max_points) problem = too_many("points", max_points);
  else if (faces > max_triangles) problem = too_many("faces", max_triangles);
  else return true;
  return false;
}

bool add_point(PointCloud& out, const Point3& p, const Point3* normal, std::string& problem) {
  if (out.points.size() >= max_points) {
    problem = too_many("points", max_points);
    return false;
  }
  out.points.push_back(p);
  if (normal) out.normals.push_back(*normal);
  return true;
}

// A polygon as a fan of triangles (the area-weighted normals only need the fan's vector area,
// which for a planar polygon is the polygon's). Fewer than three corners: no face.
bool add_polygon(const uint32_t* corners, size_t n, std::vector<Face>& faces, std::string& problem) {
  if (n > 2 && faces.size() + (n - 2) > max_triangles) {
    problem = too_many("triangles", max_triangles);
    return false;
  }
  for (size_t i = 2; i < n; ++i) faces.push_back({{corners[0], corners[i - 1], corners[i]}});
  return true;
}

std::string corner_out_of_range(uint64_t index, size_t vertices) {
  return "face corner " + std::to_string(index) + " out of range (" + std::to_string(vertices) + " vertices)";
}

// ---------------------------------------------------------------------------------------------

bool parse_off(Source& lines, PointCloud& out, std::string& problem) {
  std::string_view line;
  // The header keyword, possibly followed by the counts on the same line.
  std::string_view rest;
  bool normals = false;
  for (;;) {
    if (!lines.next_line(line)) {
      problem = "no OFF header";
      return false;
    }
    line = strip_comment(line);
    Tokens t(line);
    std::string_view keyword;
    if (!t.next(keyword)) continue;
    if (keyword.size() < 3 || keyword.substr(keyword.size() - 3) != "OFF") {
      problem = at_line(lines.line_number(), "expected an OFF header, found " + quoted(keyword));
      return false;
    }
    for (char c : keyword.substr(0, keyword.size() - 3)) {
      if (c == 'N') {
        normals = true;
      } else if (c != 'C' && c != 'S' && c != 'T') {
        problem = at_line(lines.line_number(), "unsupported OFF variant " + quoted(keyword));
        return false;
      }
    }
    rest = line.substr(size_t(keyword.data() + keyword.size() - line.data()));
    break;
  }
  if (Tokens(rest).count() > 0 && Tokens(rest).count() < 3) {
    std::string_view w;
    Tokens(rest).next(w);
    if (w == "BINARY") {
      problem = "binary OFF is not supported";
      return false;
    }
  }
  // Counts: vertices faces [edges].
  uint64_t vertex_count = 0, face_count = 0;
  {
    std::string_view counts = rest;
    while (Tokens(counts).count() == 0) {
      if (!lines.next_line(line)) {
        problem = "no vertex count after the OFF header";
        return false;
      }
      counts = strip_comment(line);
    }
    Tokens t(counts);
    std::string_view first;
    t.next(first);
    if (first == "BINARY") {
      problem = "binary OFF is not supported";
      return false;
    }
    if (!parse_count(first, vertex_count)) {
      problem = at_line(lines.line_number(), "bad vertex count " + quoted(first));
      return false;
    }
    std::string_view second;
    if (t.next(second) && !parse_count(second, face_count)) {
      problem = at_line(lines.line_number(), "bad face count " + quoted(second));
      return false;
    }
  }
  if (vertex_count == 0) {
    problem = "no points (vertex count is 0)";
    return false;
  }
  if (!within_limits(vertex_count, face_count, problem)) return false;
  const size_t columns = normals ? 6 : 3;
  out.points.reserve(safe_reserve(vertex_count, lines.bytes_left(), 6));
  if (normals) out.normals.reserve(out.points.capacity());
  while (out.points.size() < vertex_count) {
    if (!lines.next_line(line)) {
      problem = "truncated: " + std::to_string(out.points.size()) + " of " + std::to_string(vertex_count) +
                " vertices";
      return false;
    }
    line = strip_comment(line);
    Tokens t(line);
    if (t.count() == 0) continue;
    double v[6];
    if (!read_numbers(t, columns, v, lines.line_number(), problem)) return false;
    out.points.push_back({v[0], v[1], v[2]});
    if (normals) out.normals.push_back({v[3], v[4], v[5]});
  }
  // Faces: a corner count, the corners, perhaps a colour.
  out.faces.reserve(safe_reserve(face_count, lines.bytes_left(), 8));
  std::vector<uint32_t> corners;
  for (uint64_t f = 0; f < face_count;) {
    if (!lines.next_line(line)) {
      problem = "truncated: " + std::to_string(f) + " of " + std::to_string(face_count) + " faces";
      return false;
    }
    Tokens t(strip_comment(line));
    std::string_view token;
    if (!t.next(token)) continue;
    uint64_t n = 0;
    if (!parse_count(token, n)) {
      problem = at_line(lines.line_number(), "bad face corner count " + quoted(token));
      return false;
    }
    corners.clear();
    for (uint64_t i = 0; i < n; ++i) {
      uint64_t c = 0;
      if (!t.next(token) || !parse_count(token, c)) {
        problem = at_line(lines.line_number(), "face has fewer than " + std::to_string(n) + " corners");
        return false;
      }
      if (c >= vertex_count) {
        problem = at_line(lines.line_number(), corner_out_of_range(c, size_t(vertex_count)));
        return false;
      }
      corners.push_back(uint32_t(c));
    }
    if (!add_polygon(corners.data(), corners.size(), out.faces, problem)) return false;
    ++f;
  }
  return true;
}

// One corner of an OBJ face, "v", "v/vt", "v//vn" or "v/vt/vn": the vertex, 1-based, or
// negative counting back from the last vertex read so far. Returns a 0-based index (perhaps
// beyond the vertices read so far: OBJ lets a face come before its vertices), or -1.
int64_t obj_corner(std::string_view token, size_t vertices_so_far) {
  token = token.substr(0, token.find('/'));
  int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || ptr != token.data() + token.size() || v == 0) return -1;
  if (v < 0) return int64_t(vertices_so_far) + v;  // -1 is the last vertex read
  return v - 1;
}

bool parse_obj(Source& lines, PointCloud& out, std::string& problem) {
  std::string_view line;
  out.points.reserve(safe_reserve(max_points, lines.bytes_left(), 8));
  std::vector<uint32_t> corners;
  int64_t highest = -1;  // the largest corner index, checked once every vertex is known
  size_t highest_line = 0;
  while (lines.next_line(line)) {
    if (line.size() < 2 || !is_space(line[1])) continue;
    if (line[0] == 'f') {
      Tokens t(strip_comment(line.substr(2)));
      std::string_view token;
      corners.clear();
      while (t.next(token)) {
        const int64_t c = obj_corner(token, out.points.size());
        if (c < 0 || c > int64_t(UINT32_MAX)) {
          problem = at_line(lines.line_number(), "bad face corner " + quoted(token));
          return false;
        }
        if (c > highest) {
          highest = c;
          highest_line = lines.line_number();
        }
        corners.push_back(uint32_t(c));
      }
      if (!add_polygon(corners.data(), corners.size(), out.faces, problem)) return false;
      continue;
    }
    if (line[0] != 'v') continue;
    Tokens t(strip_comment(line.substr(2)));
    double v[3];
    if (!read_numbers(t, 3, v, lines.line_number(), problem)) return false;
    // Further numbers are a weight or a colour: ignored, but they must be numbers.
    std::string_view extra;
    while (t.next(extra)) {
      double ignored;
      if (parse_double(extra, ignored) == NumberStatus::not_a_number) {
        problem = at_line(lines.line_number(), "not a number: " + quoted(extra));
        return false;
      }
    }
    if (!add_point(out, {v[0], v[1], v[2]}, nullptr, problem)) return false;
  }
  if (out.points.empty()) {
    problem = "no vertices ('v' lines)";
    return false;
  }
  if (highest >= int64_t(out.points.size())) {
    problem = at_line(highest_line, corner_out_of_range(uint64_t(highest) + 1, out.points.size()));
    return false;
  }
  return true;
}

// x y z, or x y z nx ny nz, one point a line; an optional first line with just the count.
bool parse_xyz(Source& lines, PointCloud& out, std::string& problem) {
  std::string_view line;
  size_t columns = 0;
  size_t first_line = 0;
  bool count_line_allowed = true;
  while (lines.next_line(line)) {
    line = strip_comment(line);
    Tokens t(line);
    const size_t n = t.count();
    if (n == 0) continue;
    if (count_line_allowed && n == 1) {
      std::string_view token;
      t.next(token);
      uint64_t ignored;
      count_line_allowed = false;
      if (parse_count(token, ignored)) continue;
      problem = at_line(lines.line_number(), "expected 3 or 6 numbers, found 1");
      return false;
    }
    count_line_allowed = false;
    if (n != 3 && n != 6) {
      problem = at_line(lines.line_number(), "expected 3 or 6 numbers, found " + std::to_string(n));
      return false;
    }
    if (columns == 0) {
      columns = n;
      first_line = lines.line_number();
      out.points.reserve(safe_reserve(max_points, lines.bytes_left() + line.size() + 1, 2 * n));
      if (n == 6) out.normals.reserve(out.points.capacity());
    } else if (n != columns) {
      problem = at_line(lines.line_number(), std::to_string(n) + " numbers, but line " + std::to_string(first_line) +
                                            " has " + std::to_string(columns));
      return false;
    }
    double v[6];
    if (!read_numbers(t, n, v, lines.line_number(), problem)) return false;
    const Point3 normal{v[3], v[4], v[5]};
    if (!add_point(out, {v[0], v[1], v[2]}, n == 6 ? &normal : nullptr, problem)) return false;
  }
  if (out.points.empty()) {
    problem = "no points";
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// PLY

enum class PlyType : uint8_t { none, i8, u8, i16, u16, i32, u32, f32, f64 };

PlyType ply_type(std::string_view name) {
  if (name == "char" || name == "int8") return PlyType::i8;
  if (name == "uchar" || name == "uint8") return PlyType::u8;
  if (name == "short" || name == "int16") return PlyType::i16;
  if (name == "ushort" || name == "uint16") return PlyType::u16;
  if (name == "int" || name == "int32") return PlyType::i32;
  if (name == "uint" || name == "uint32") return PlyType::u32;
  if (name == "float" || name == "float32") return PlyType::f32;
  if (name == "double" || name == "float64") return PlyType::f64;
  return PlyType::none;
}

size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::i8: case PlyType::u8: return 1;
    case PlyType::i16: case PlyType::u16: return 2;
    case PlyType::i32: case PlyType::u32: case PlyType::f32: return 4;
    case PlyType::f64: return 8;
    default: return 0;
  }
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::none;
  PlyType count_type = PlyType::none;  // set for list properties
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

double read_binary(const uint8_t* p, PlyType t, bool swap) {
  uint8_t b[8];
  const size_t n = ply_size(t);
  std::memcpy(b, p, n);
  if (swap) std::reverse(b, b + n);
  switch (t) {
    case PlyType::i8: { int8_t v; std::memcpy(&v, b, 1); return v; }
    case PlyType::u8: return b[0];
    case PlyType::i16: { int16_t v; std::memcpy(&v, b, 2); return v; }
    case PlyType::u16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
    case PlyType::i32: { int32_t v; std::memcpy(&v, b, 4); return v; }
    case PlyType::u32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
    case PlyType::f32: { float v; std::memcpy(&v, b, 4); return double(v); }
    case PlyType::f64: { double v; std::memcpy(&v, b, 8); return v; }
    default: return 0;
  }
}

bool parse_ply(Source& lines, PointCloud& out, std::string& problem) {
  std::string_view line;
  if (!lines.next_line(line) || (line != "ply" && line != "ply\r")) {
    problem = "not a PLY file (no 'ply' magic line)";
    return false;
  }
  enum class Format { none, ascii, little, big } format = Format::none;
  std::vector<PlyElement> elements;
  bool header_done = false;
  while (lines.next_line(line)) {
    Tokens t(line);
    std::string_view word;
    if (!t.next(word)) continue;
    if (word == "end_header") {
      header_done = true;
      break;
    }
    if (word == "comment" || word == "obj_info") continue;
    if (word == "format") {
      std::string_view f;
      t.next(f);
      if (f == "ascii") format = Format::ascii;
      else if (f == "binary_little_endian") format = Format::little;
      else if (f == "binary_big_endian") format = Format::big;
      else {
        problem = at_line(lines.line_number(), "unknown PLY format " + quoted(f));
        return false;
      }
    } else if (word == "element") {
      std::string_view name, count;
      PlyElement e;
      if (!t.next(name) || !t.next(count) || !parse_count(count, e.count)) {
        problem = at_line(lines.line_number(), "bad element line");
        return false;
      }
      e.name = std::string(name);
      elements.push_back(std::move(e));
    } else if (word == "property") {
      if (elements.empty()) {
        problem = at_line(lines.line_number(), "property before any element");
        return false;
      }
      PlyProperty p;
      std::string_view type, name;
      if (!t.next(type)) {
        problem = at_line(lines.line_number(), "bad property line");
        return false;
      }
      if (type == "list") {
        std::string_view count_type, item_type;
        if (!t.next(count_type) || !t.next(item_type) || !t.next(name)) {
          problem = at_line(lines.line_number(), "bad list property line");
          return false;
        }
        p.count_type = ply_type(count_type);
        p.type = ply_type(item_type);
        if (p.count_type == PlyType::none || p.count_type == PlyType::f32 || p.count_type == PlyType::f64 ||
            p.type == PlyType::none) {
          problem = at_line(lines.line_number(), "bad list property types");
          return false;
        }
      } else {
        p.type = ply_type(type);
        if (p.type == PlyType::none || !t.next(name)) {
          problem = at_line(lines.line_number(), "unknown property type " + quoted(type));
          return false;
        }
      }
      p.name = std::string(name);
      elements.back().properties.push_back(std::move(p));
    } else {
      problem = at_line(lines.line_number(), "unknown header line " + quoted(word));
      return false;
    }
  }
  if (!header_done) {
    problem = "truncated header (no end_header)";
    return false;
  }
  if (format == Format::none) {
    problem = "no format line in the header";
    return false;
  }
  size_t vertex_element = elements.size();
  for (size_t i = 0; i < elements.size(); ++i)
    if (elements[i].name == "vertex") {
      vertex_element = i;
      break;
    }
  if (vertex_element == elements.size()) {
    problem = "no vertex element";
    return false;
  }
  const PlyElement& vertex = elements[vertex_element];
  int slot[6] = {-1, -1, -1, -1, -1, -1};  // x y z nx ny nz
  const char* names[6] = {"x", "y", "z", "nx", "ny", "nz"};
  for (size_t i = 0; i < vertex.properties.size(); ++i)
    for (int s = 0; s < 6; ++s)
      if (vertex.properties[i].name == names[s]) {
        if (vertex.properties[i].count_type != PlyType::none) {
          problem = std::string("vertex property ") + names[s] + " is a list";
          return false;
        }
        slot[s] = int(i);
      }
  if (slot[0] < 0 || slot[1] < 0 || slot[2] < 0) {
    problem = "vertex element lacks x, y or z";
    return false;
  }
  const bool normals = slot[3] >= 0 && slot[4] >= 0 && slot[5] >= 0;
  if (vertex.count == 0) {
    problem = "no points (vertex count is 0)";
    return false;
  }

  // The faces' corner lists, when the file has a face element with one.
  size_t face_element = elements.size();
  size_t face_list = 0;
  for (size_t i = 0; i < elements.size() && face_element == elements.size(); ++i) {
    if (elements[i].name != "face") continue;
    for (size_t k = 0; k < elements[i].properties.size(); ++k) {
      const PlyProperty& prop = elements[i].properties[k];
      if ((prop.name == "vertex_indices" || prop.name == "vertex_index") && prop.count_type != PlyType::none) {
        face_element = i;
        face_list = k;
        break;
      }
    }
  }
  // Elements after the last one needed are never read (a damaged tail there does not matter).
  const size_t last_needed = face_element == elements.size() ? vertex_element : std::max(vertex_element, face_element);
  std::vector<uint32_t> corners;
  // A corner read as a number: an index of a vertex the header declares, else false with `problem`.
  auto take_corner = [&](double c, const std::string& where) {
    if (!(c >= 0 && c < double(vertex.count) && c == std::floor(c))) {
      problem = where + corner_out_of_range(uint64_t(std::max(c, 0.0)), size_t(vertex.count));
      return false;
    }
    corners.push_back(uint32_t(c));
    return true;
  };
  auto vertices_truncated = [&]() {
    problem = "truncated: " + std::to_string(out.points.size()) + " of " + std::to_string(vertex.count) + " vertices";
    return false;
  };
  auto faces_truncated = [&](uint64_t read) {
    problem = "truncated: " + std::to_string(read) + " of " + std::to_string(elements[face_element].count) + " faces";
    return false;
  };

  // The counts the body can hold (a lying header is found truncated, not refused as too large).
  const uint64_t faces_declared = face_element == elements.size() ? 0 : elements[face_element].count;
  const size_t min_vertex_bytes = format == Format::ascii ? 6 : 3, min_face_bytes = format == Format::ascii ? 8 : 4;
  if (!within_limits(std::min(vertex.count, lines.bytes_left() / min_vertex_bytes + 1),
                     std::min(faces_declared, lines.bytes_left() / min_face_bytes + 1), problem))
    return false;
  if (format == Format::ascii) {
    std::vector<double> values;
    for (size_t e = 0; e <= last_needed; ++e) {
      const PlyElement& element = elements[e];
      if (e == vertex_element) {
        out.points.reserve(safe_reserve(vertex.count, lines.bytes_left(), 6));
        if (normals) out.normals.reserve(out.points.capacity());
      } else if (e == face_element) {
        out.faces.reserve(safe_reserve(element.count, lines.bytes_left(), 8));
      }
      for (uint64_t item = 0; item < element.count;) {
        if (!lines.next_line(line)) {
          if (e == vertex_element) return vertices_truncated();
          if (e == face_element) return faces_truncated(item);
          problem = "truncated: file ends in element '" + element.name + "'";
          return false;
        }
        Tokens t(line);
        if (t.count() == 0) continue;
        ++item;
        if (e != vertex_element && e != face_element) continue;  // one item per line, skipped
        values.clear();
        corners.clear();
        for (size_t k = 0; k < element.properties.size(); ++k) {
          const PlyProperty& p = element.properties[k];
          uint64_t items = 1;
          if (p.count_type != PlyType::none) {
            std::string_view c;
            if (!t.next(c) || !parse_count(c, items)) {
              problem = at_line(lines.line_number(), "bad list count");
              return false;
            }
          }
          for (uint64_t i = 0; i < items; ++i) {
            double v = 0;
            if (!read_numbers(t, 1, &v, lines.line_number(), problem)) return false;
            if (e == face_element && k == face_list && !take_corner(v, at_line(lines.line_number(), ""))) return false;
            if (i == 0) values.push_back(v);
          }
          if (items == 0) values.push_back(0);
        }
        if (e == face_element) {
          if (!add_polygon(corners.data(), corners.size(), out.faces, problem)) return false;
          continue;
        }
        out.points.push_back({values[size_t(slot[0])], values[size_t(slot[1])], values[size_t(slot[2])]});
        if (normals) out.normals.push_back({values[size_t(slot[3])], values[size_t(slot[4])], values[size_t(slot[5])]});
      }
    }
    return true;
  }

  const bool swap = (format == Format::big) != (std::endian::native == std::endian::big);
  // Reads one item of `e` property by property (lists need their counts read), keeping the
  // vertex slots in v and the face's corners; false when the file ends inside it or a corner is
  // bad (problem set for a bad corner only).
  double v[6] = {0, 0, 0, 0, 0, 0};
  auto read_item = [&](const PlyElement& e, bool is_vertex, bool is_face, uint64_t index) {
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const PlyProperty& prop = e.properties[k];
      uint64_t items = 1;
      if (prop.count_type != PlyType::none) {
        const uint8_t* count = lines.take(ply_size(prop.count_type));
        if (!count) return false;
        const double c = read_binary(count, prop.count_type, swap);
        items = c < 0 ? 0 : uint64_t(c);
      }
      if (lines.bytes_left() / ply_size(prop.type) < items) return false;
      for (uint64_t i = 0; i < items; ++i) {
        const uint8_t* item = lines.take(ply_size(prop.type));
        if (!item) return false;
        if (is_vertex) {
          for (int s = 0; s < 6; ++s)
            if (slot[s] == int(k) && i == 0) v[s] = read_binary(item, prop.type, swap);
        } else if (is_face && k == face_list &&
                   !take_corner(read_binary(item, prop.type, swap), "face " + std::to_string(index) + ": ")) {
          return false;
        }
      }
    }
    return true;
  };
  bool fixed_size = true;
  size_t stride = 0;
  std::vector<size_t> offset(vertex.properties.size());
  for (size_t i = 0; i < vertex.properties.size(); ++i) {
    offset[i] = stride;
    if (vertex.properties[i].count_type != PlyType::none) fixed_size = false;
    stride += ply_size(vertex.properties[i].type);
  }
  for (size_t e = 0; e <= last_needed; ++e) {
    const PlyElement& element = elements[e];
    if (e == vertex_element) {
      if (fixed_size && lines.bytes_left() / stride < vertex.count) {
        problem = "truncated: binary vertex data holds " + std::to_string(lines.bytes_left() / stride) + " of " +
                  std::to_string(vertex.count) + " vertices";
        return false;
      }
      out.points.reserve(safe_reserve(vertex.count, lines.bytes_left(), stride));
      if (normals) out.normals.reserve(out.points.capacity());
      for (uint64_t i = 0; i < vertex.count; ++i) {
        if (fixed_size) {
          const uint8_t* record = lines.take(stride);
          if (!record) return vertices_truncated();
          for (int s = 0; s < 6; ++s)
            if (slot[s] >= 0) v[s] = read_binary(record + offset[size_t(slot[s])], vertex.properties[size_t(slot[s])].type, swap);
        } else if (!read_item(vertex, true, false, i)) {
          problem = "truncated: binary vertex data holds " + std::to_string(out.points.size()) + " of " +
                    std::to_string(vertex.count) + " vertices";
          return false;
        }
        for (int s = 0; s < (normals ? 6 : 3); ++s)
          if (!std::isfinite(v[s])) {
            problem = "vertex " + std::to_string(i) + ": non-finite number";
            return false;
          }
        out.points.push_back({v[0], v[1], v[2]});
        if (normals) out.normals.push_back({v[3], v[4], v[5]});
      }
      continue;
    }
    const bool is_face = e == face_element;
    if (is_face) out.faces.reserve(safe_reserve(element.count, lines.bytes_left(), 13));
    for (uint64_t i = 0; i < element.count; ++i) {
      corners.clear();
      problem.clear();
      if (!read_item(element, false, is_face, i)) {
        if (!problem.empty()) return false;
        if (is_face) return faces_truncated(i);
        problem = "truncated: file ends in element '" + element.name + "'";
        return false;
      }
      if (is_face && !add_polygon(corners.data(), corners.size(), out.faces, problem)) return false;
    }
  }
  return true;
}

}  // namespace

PointFormat point_format_of(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return PointFormat::unknown;
  const std::string ext = lower(path.substr(dot + 1));
  if (ext == "off") return PointFormat::off;
  if (ext == "obj") return PointFormat::obj;
  if (ext == "xyz") return PointFormat::xyz;
  if (ext == "pwn") return PointFormat::pwn;
  if (ext == "ply") return PointFormat::ply;
  return PointFormat::unknown;
}

namespace {

// The one parse of every format, from memory or from a file.
bool parse_source(Source& in, PointFormat format, PointCloud& out, std::string& problem) {
  out = PointCloud{};
  bool ok = false;
  switch (format) {
    case PointFormat::off: ok = parse_off(in, out, problem); break;
    case PointFormat::obj: ok = parse_obj(in, out, problem); break;
    case PointFormat::xyz:
    case PointFormat::pwn: ok = parse_xyz(in, out, problem); break;
    case PointFormat::ply: ok = parse_ply(in, out, problem); break;
    default: problem = "unknown point file format"; break;
  }
  if (!in.failure().empty()) {
    problem = in.failure();
    ok = false;
  } else if (!ok && !in.saw_content()) {
    problem = "empty file";
  }
  if (!ok) out = PointCloud{};
  return ok;
}

}  // namespace

bool parse_points(const uint8_t* data, size_t size, PointFormat format, PointCloud& out, std::string& problem) {
  const char* begin = reinterpret_cast<const char*>(data);
  Source in(begin, begin + size);
  return parse_source(in, format, out, problem);
}

bool read_point_file(const std::string& path, PointCloud& out, std::string& error) {
  const PointFormat format = point_format_of(path);
  if (format == PointFormat::unknown) {
    error = path + ": unknown extension (expected .off, .obj, .xyz, .pwn or .ply)";
    return false;
  }
  // Opened without blocking and looked at first: a FIFO or device is refused, not waited on.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error = files::error_text(path, "cannot open", errno);
    return false;
  }
  struct stat st {};
  std::string problem;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    problem = S_ISDIR(st.st_mode) ? "is a directory, not a regular file" : "not a regular file";
  } else if (uint64_t(st.st_size) > max_input_bytes) {
    problem = "too large (" + std::to_string(st.st_size) + " bytes, at most " + std::to_string(max_input_bytes) + ")";
  } else {
    Source in(fd, uint64_t(st.st_size));
    parse_source(in, format, out, problem);
  }
  ::close(fd);
  if (!problem.empty()) error = files::printable(path) + ": " + problem;
  return problem.empty();
}

}  // namespace furrow::scan
