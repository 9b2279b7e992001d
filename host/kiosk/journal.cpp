#include "host/kiosk/journal.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "files/files.hpp"
#include "device/volume/volume.hpp"
#include "host/platform.hpp"

namespace furrow::host {

namespace {

constexpr char magic[8] = {'F', 'U', 'R', 'R', 'O', 'W', 'J', '\n'};
constexpr size_t header_bytes = 12;
constexpr size_t record_head_bytes = 8;  // length and CRC
constexpr uint32_t max_record_bytes = 64u << 20;
// A skeleton point: position and normal (6 fixed), pressure, time (i64), flags (pen down, starts).
constexpr size_t stroke_point_bytes = 7 * 4 + 8 + 1;
constexpr size_t timing_samples = 4096;  // the last this many writes and syncs, for the medians

void put_u32(std::string& s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
}
void put_i32(std::string& s, int32_t v) { put_u32(s, uint32_t(v)); }
void put_vec3(std::string& s, const vec3& v) {
  put_i32(s, v.x.raw);
  put_i32(s, v.y.raw);
  put_i32(s, v.z.raw);
}

uint32_t get_u32(const char* p) {
  const auto* b = reinterpret_cast<const unsigned char*>(p);
  return uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
}

// Reads a record's payload; any read past its end makes it malformed.
struct PayloadReader {
  const char* p;
  size_t left;
  bool ok = true;
  uint32_t u32() {
    if (left < 4) return ok = false, 0;
    const uint32_t v = get_u32(p);
    p += 4;
    left -= 4;
    return v;
  }
  fx fixed() { return fx::from_raw(int32_t(u32())); }
  uint8_t u8() {
    if (left < 1) return ok = false, 0;
    --left;
    return uint8_t(*p++);
  }
  std::string text(size_t n) {
    if (left < n) return ok = false, std::string();
    std::string s(p, n);
    p += n;
    left -= n;
    return s;
  }
  bool whole() const { return ok && left == 0; }
};

// The project's one CRC-32 (the .fvol files' too).
uint32_t crc_of(const char* data, size_t n) { return crc32(reinterpret_cast<const uint8_t*>(data), n); }

constexpr uint8_t scene_record = 1;  // the actions' records are typed by their kind (visit.hpp)
using Kind = VisitAction::Kind;

std::string record(Kind kind, const std::string& payload) { return encode_record(uint8_t(kind), payload); }

bool decode_scene(PayloadReader r, JournalScene& s) {
  s.size.width = int(r.u32());
  s.size.height = int(r.u32());
  s.view.yaw = r.fixed();
  s.view.pitch = r.fixed();
  const uint32_t n = r.u32();
  s.model = r.ok && n <= r.left ? r.text(n) : (r.ok = false, std::string());
  return r.whole() && s.size.width > 0 && s.size.height > 0;
}

vec3 read_vec3(PayloadReader& r) {
  const fx x = r.fixed(), y = r.fixed(), z = r.fixed();
  return {x, y, z};
}

bool decode_stroke(PayloadReader r, Stroke& s) {
  Brush& b = s.brush;
  b.style.color = r.u32();
  b.style.min_width = r.fixed();
  b.style.max_width = r.fixed();
  const uint8_t eraser = r.u8();
  b.step_noise = r.fixed();
  b.heading_noise = r.fixed();
  b.dash = r.fixed();
  b.gap = r.fixed();
  const uint8_t tone = r.u8(), tone_source = r.u8();
  s.seed = r.u32();
  const uint32_t n = r.u32();
  if (!r.ok || eraser > 1 || tone > uint8_t(ToneMode::threshold) || tone_source > uint8_t(ToneSource::light) ||
      n > r.left / stroke_point_bytes)
    return false;
  b.style.eraser = eraser == 1;
  b.tone = ToneMode(tone);
  b.tone_source = ToneSource(tone_source);
  s.points.resize(n);
  for (StrokePoint& p : s.points) {
    p.point = read_vec3(r);
    p.normal = read_vec3(r);
    p.pressure = r.fixed();
    const uint64_t low = r.u32(), high = r.u32();
    p.t_us = int64_t(low | high << 32);
    const uint8_t flags = r.u8();
    if (flags > 3) return false;
    p.pen_down = flags & 1;
    p.starts = flags & 2;
  }
  return r.whole();
}

bool decode_action(PayloadReader r, JournalAction& a) {
  switch (a.kind) {
    case Kind::stroke:
    case Kind::stamp: return decode_stroke(r, a.stroke);
    case Kind::model: a.model = r.u32(); break;
    case Kind::view:
      a.view.yaw = r.fixed();
      a.view.pitch = r.fixed();
      break;
    case Kind::clear:
    case Kind::undo:
    case Kind::redo:
    case Kind::idle_reset: break;
  }
  return r.whole();
}

// Reads one record at the front of `rest` into `c`; false with c.tail_problem set when it is
// not whole and sound.
bool read_record(const char* rest, size_t size, JournalContents& c, size_t& used) {
  if (size < record_head_bytes) return c.tail_problem = "a record's head cut short", false;
  const uint32_t length = get_u32(rest), crc = get_u32(rest + 4);
  if (length == 0 || length > max_record_bytes) return c.tail_problem = "a record of impossible length", false;
  if (length > size - record_head_bytes) return c.tail_problem = "a record cut short", false;
  const char* body = rest + record_head_bytes;
  if (crc_of(body, length) != crc) return c.tail_problem = "a record whose CRC does not match", false;
  const PayloadReader payload{body + 1, length - 1};
  const uint8_t type = uint8_t(body[0]);
  bool sound = false;
  if (type == scene_record) {
    JournalScene scene;
    sound = decode_scene(payload, scene);
    if (sound) {
      c.scenes.push_back(std::move(scene));
      c.actions.clear();  // the actions before belong to the picture of the scene before
    }
  } else if (c.scenes.empty()) {
    return c.tail_problem = "an action before the scene", false;
  } else if (type < uint8_t(Kind::stroke) || type > uint8_t(Kind::idle_reset)) {
    return c.tail_problem = "a record of unknown type " + std::to_string(type), false;
  } else {
    JournalAction a;
    a.kind = Kind(type);
    sound = decode_action(payload, a);
    if (sound) c.actions.push_back(std::move(a));
  }
  if (!sound) return c.tail_problem = "a malformed record of type " + std::to_string(type), false;
  used = record_head_bytes + length;
  return true;
}

void log_line(const std::string& path, const std::string& what) {
  std::fprintf(stderr, "furrow: journal: %s: %s\n", files::printable(path).c_str(), what.c_str());
}

// Renames a journal that is not to be trusted out of the way, keeping it for whoever wants to
// look; one log line says why.
bool set_aside(const std::string& path, const std::string& why, std::string& error) {
  std::string aside = path + ".old-" + std::to_string(std::time(nullptr));
  struct stat st {};
  for (int i = 2; lstat(aside.c_str(), &st) == 0; ++i) aside = path + ".old-" + std::to_string(std::time(nullptr)) + "-" + std::to_string(i);
  if (std::rename(path.c_str(), aside.c_str()) != 0) {
    error = files::error_text(path, "cannot set aside", errno);
    return false;
  }
  log_line(path, why + ": set aside as " + files::printable(aside) + "; starting anew");
  return true;
}

int64_t median(std::vector<int64_t> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

void keep_sample(std::vector<int64_t>& samples, uint64_t count, int64_t value) {
  if (samples.size() < timing_samples) samples.push_back(value);
  else samples[count % timing_samples] = value;
}

}  // namespace

std::string encode_record(uint8_t type, const std::string& payload) {
  std::string body(1, char(type));
  body += payload;
  std::string out;
  out.reserve(record_head_bytes + body.size());
  put_u32(out, uint32_t(body.size()));
  put_u32(out, crc_of(body.data(), body.size()));
  return out + body;
}

std::string journal_header() {
  std::string h(magic, sizeof magic);
  put_u32(h, journal_version);
  return h;
}

std::string encode_scene(const JournalScene& s) {
  std::string p;
  put_u32(p, uint32_t(s.size.width));
  put_u32(p, uint32_t(s.size.height));
  put_i32(p, s.view.yaw.raw);
  put_i32(p, s.view.pitch.raw);
  put_u32(p, uint32_t(s.model.size()));
  p += s.model;
  return encode_record(scene_record, p);
}

namespace {
std::string stroke_payload(const Stroke& s) {
  const Brush& b = s.brush;
  std::string p;
  p.reserve(40 + stroke_point_bytes * s.points.size());
  put_u32(p, b.style.color);
  put_i32(p, b.style.min_width.raw);
  put_i32(p, b.style.max_width.raw);
  p.push_back(b.style.eraser ? 1 : 0);
  put_i32(p, b.step_noise.raw);
  put_i32(p, b.heading_noise.raw);
  put_i32(p, b.dash.raw);
  put_i32(p, b.gap.raw);
  p.push_back(char(b.tone));
  p.push_back(char(b.tone_source));
  put_u32(p, s.seed);
  put_u32(p, uint32_t(s.points.size()));
  for (const StrokePoint& pt : s.points) {
    put_vec3(p, pt.point);
    put_vec3(p, pt.normal);
    put_i32(p, pt.pressure.raw);
    put_u32(p, uint32_t(uint64_t(pt.t_us)));
    put_u32(p, uint32_t(uint64_t(pt.t_us) >> 32));
    p.push_back(char((pt.pen_down ? 1 : 0) | (pt.starts ? 2 : 0)));
  }
  return p;
}
}  // namespace

std::string encode_stroke(const Stroke& s) { return record(Kind::stroke, stroke_payload(s)); }

std::string encode_clear() { return record(Kind::clear, ""); }

std::string encode_action(const VisitAction& a) {
  std::string p;
  switch (a.kind) {
    case Kind::stroke:
    case Kind::stamp: p = stroke_payload(a.stroke); break;
    case Kind::model: put_u32(p, a.model); break;
    case Kind::view:
      put_i32(p, a.view.yaw.raw);
      put_i32(p, a.view.pitch.raw);
      break;
    case Kind::clear:
    case Kind::undo:
    case Kind::redo:
    case Kind::idle_reset: break;
  }
  return record(a.kind, p);
}

JournalContents read_journal_text(const std::string& text) {
  JournalContents c;
  const std::string header = journal_header();
  if (text.size() < header_bytes) {
    // Empty, or a header cut short by a crash as the journal was made: nothing was in it yet.
    const bool ours = header.compare(0, text.size(), text) == 0;
    c.verdict = ours ? JournalContents::Verdict::empty : JournalContents::Verdict::not_a_journal;
    return c;
  }
  if (std::memcmp(text.data(), magic, sizeof magic) != 0) {
    c.verdict = JournalContents::Verdict::not_a_journal;
    return c;
  }
  c.version = get_u32(text.data() + sizeof magic);
  if (c.version != journal_version) {
    c.verdict = JournalContents::Verdict::other_version;
    return c;
  }
  size_t at = header_bytes;
  c.good_bytes = at;
  while (at < text.size()) {
    size_t used = 0;
    if (!read_record(text.data() + at, text.size() - at, c, used)) break;
    at += used;
    c.good_bytes = at;
  }
  return c;
}

std::unique_ptr<Journal> Journal::open(const std::string& path, const JournalScene& scene, std::string& error) {
  std::vector<JournalAction> restored;
  bool start_anew = true;
  struct stat st {};
  if (stat(path.c_str(), &st) == 0) {
    std::string text;
    if (!S_ISREG(st.st_mode)) {
      error = files::printable(path) + ": not a regular file";
      return nullptr;
    }
    if (!files::read_file(path, journal_max_bytes, text, error)) {
      if (st.st_size <= int64_t(journal_max_bytes) || !set_aside(path, "larger than " + std::to_string(journal_max_bytes >> 20) + " MiB", error))
        return nullptr;
    } else {
      JournalContents c = read_journal_text(text);
      using V = JournalContents::Verdict;
      if (c.verdict == V::empty) {
        log_line(path, "empty; starting anew");
      } else if (c.verdict == V::not_a_journal) {
        if (!set_aside(path, "not a Furrow journal", error)) return nullptr;
      } else if (c.verdict == V::other_version) {
        if (!set_aside(path, "version " + std::to_string(c.version) + ", not " + std::to_string(journal_version), error))
          return nullptr;
      } else if (c.scenes.empty() || !(c.scenes.back() == scene)) {
        if (!set_aside(path, c.scenes.empty() ? "no scene" : "drawn on another model, size or view", error)) return nullptr;
      } else {
        if (!c.tail_problem.empty()) {
          if (truncate(path.c_str(), off_t(c.good_bytes)) != 0) {
            error = files::error_text(path, "cannot cut its damaged tail", errno);
            return nullptr;
          }
          log_line(path, c.tail_problem + " at byte " + std::to_string(c.good_bytes) + ": cut, " +
                             std::to_string(text.size() - c.good_bytes) + " bytes dropped, " +
                             std::to_string(c.actions.size()) + " actions kept");
        }
        restored = std::move(c.actions);
        start_anew = false;
      }
    }
  }
  if (start_anew && !files::write_file_atomically(path, journal_header() + encode_scene(scene), error)) return nullptr;
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) {
    error = files::error_text(path, "cannot open", errno);
    return nullptr;
  }
  std::unique_ptr<Journal> j(new Journal(path, fd, scene));
  j->restored_ = std::move(restored);
  j->scene_ = scene;
  return j;
}

Journal::Journal(std::string path, int fd, JournalScene scene) : path_(std::move(path)), scene_(std::move(scene)), fd_(fd) {
  struct stat st {};
  size_ = fstat(fd_, &st) == 0 ? uint64_t(st.st_size) : 0;
  syncer_ = std::thread([this] { sync_loop(); });
}

Journal::~Journal() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  syncer_.join();
  close(fd_);
}

size_t Journal::replay(Visit& visit) {
  // Each stroke moves into the history: a full drawing is held once, not twice.
  for (JournalAction& a : restored_) visit.apply(std::move(a));
  actions_ = restored_.size();
  const size_t n = restored_.size();
  restored_ = {};
  return n;
}

size_t Journal::replay(Canvas& canvas) {
  Visit visit;
  const size_t n = replay(visit);
  visit.history().lay_ink(canvas);
  return n;
}

void Journal::append_stroke(const Stroke& stroke) { append(encode_stroke(stroke)); }
void Journal::append_clear() { append(encode_clear()); }
void Journal::append_action(const VisitAction& action) {
  if (action.kind == Kind::idle_reset) restart();
  else append(encode_action(action));
}

void Journal::append(const std::string& bytes) {
  const int64_t start = monotonic_us();
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += size_t(n);
  }
  if (done < bytes.size()) {
    const int err = done == 0 && errno ? errno : ENOSPC;
    // A record half written would end what a restart can read: the file goes back to its size.
    if (ftruncate(fd_, off_t(size_)) != 0) log_line(path_, std::string("cannot cut a half-written record: ") + std::strerror(errno));
    if (!write_failed_) log_line(path_, std::string("cannot write: ") + std::strerror(err) + " (the kiosk goes on)");
    write_failed_ = true;
    return;
  }
  if (write_failed_) log_line(path_, "writing again");
  write_failed_ = false;
  size_ += bytes.size();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++written_;
    keep_sample(write_us_, written_, monotonic_us() - start);
  }
  wake_.notify_one();
  counted();
}

void Journal::counted() {
  ++actions_;
  if (log_commits_) {
    std::printf("journal: %llu\n", static_cast<unsigned long long>(actions_));
    std::fflush(stdout);
  }
}

void Journal::sync_loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stopping_ || durable_ < written_; });
    if (durable_ >= written_) break;  // stopping, and everything is on the disk
    const uint64_t target = written_;
    const int fd = fd_;
    lock.unlock();
    const int64_t start = monotonic_us();
    const bool ok = fdatasync(fd) == 0;
    const int err = errno;
    const int64_t took = monotonic_us() - start;
    if (!ok) log_line(path_, std::string("cannot sync: ") + std::strerror(err));
    lock.lock();
    keep_sample(sync_us_, ++syncs_, took);
    sync_us_max_ = std::max(sync_us_max_, took);
    durable_ = target;
    synced_.notify_all();
  }
}

// Everything before an idle reset is gone from the picture: the journal starts again from its
// scene. Should the new file not be made, the reset is appended as a record instead (the restart
// applies it). A journal with nothing since its scene is left as it is: the gallery's save and
// the visitor's tools both ask at the same reset.
bool Journal::restart() {
  if (actions_ == 0) return true;
  flush();  // the syncing thread has nothing left to do with the old file
  std::string error;
  const std::string fresh = journal_header() + encode_scene(scene_);
  const int fd = files::write_file_atomically(path_, fresh, error) ? ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC) : -1;
  if (fd < 0) {
    log_line(path_, (error.empty() ? std::string("cannot open again: ") + std::strerror(errno) : error) + " (not compacted)");
    append(encode_action(VisitAction{Kind::idle_reset, {}, 0, {}}));
    return false;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    close(fd_);
    fd_ = fd;
  }
  size_ = fresh.size();
  actions_ = 0;
  write_failed_ = false;
  return true;
}

void Journal::flush() {
  std::unique_lock<std::mutex> lock(mutex_);
  synced_.wait(lock, [this] { return durable_ >= written_; });
}

JournalStats Journal::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  JournalStats s;
  s.records = written_;
  s.durable = durable_;
  s.syncs = syncs_;
  s.write_us_median = median(write_us_);
  s.sync_us_median = median(sync_us_);
  s.sync_us_max = sync_us_max_;
  return s;
}

void restore_journal(Journal& journal, Visit& visit) {
  const size_t n = journal.replay(visit);
  if (n > 0) log_line(journal.path(), std::to_string(n) + (n == 1 ? " action" : " actions") + " restored");
}

void print_journal_stats(const Journal& journal) {
  const JournalStats s = journal.stats();
  const auto u = [](uint64_t v) { return static_cast<unsigned long long>(v); };
  std::printf("stats: journal %llu records written, %llu on the disk by %llu fdatasync calls; median write %lld us "
              "(drawing thread), median fdatasync %lld us (max %lld, syncing thread)\n",
              u(s.records), u(s.durable), u(s.syncs), static_cast<long long>(s.write_us_median),
              static_cast<long long>(s.sync_us_median), static_cast<long long>(s.sync_us_max));
}

std::string default_journal_path() {
  const char* state = std::getenv("XDG_STATE_HOME");
  if (state && *state == '/') return std::string(state) + "/furrow/journal";
  const char* home = std::getenv("HOME");
  if (home && *home == '/') return std::string(home) + "/.local/state/furrow/journal";
  return "";
}

}  // namespace furrow::host
