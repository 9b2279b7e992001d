#include "host/kiosk/gallery.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <sstream>

#include "files/files.hpp"
#include "host/kiosk/journal.hpp"
#include "host/platform.hpp"
#include "host/png.hpp"
#include "host/svg.hpp"

namespace furrow::host {

namespace fs = std::filesystem;

namespace {

constexpr const char* info_magic = "furrow-session 1";
constexpr const char* temp_prefix = ".tmp-";
constexpr uint64_t max_info_bytes = 4096;

// Beside the wall-clock time: on a busy machine the two differ by the time the thread waited.
int64_t thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return int64_t(t.tv_sec) * 1'000'000 + t.tv_nsec / 1000;
}

void log_line(const std::string& what) { std::fprintf(stderr, "furrow: gallery: %s\n", what.c_str()); }

std::string info_text(const VisitWork& w) {
  return std::string(info_magic) + "\nwhen " + std::to_string(w.when_s) + "\nstrokes " + std::to_string(w.strokes.size()) +
         "\nsize " + std::to_string(w.canvas.width()) + "x" + std::to_string(w.canvas.height()) + "\n";
}

bool parse_number(std::string_view text, int64_t& out) {
  const auto r = std::from_chars(text.data(), text.data() + text.size(), out);
  return !text.empty() && r.ec == std::errc() && r.ptr == text.data() + text.size();
}

// session.txt: the magic line, then "when S", "strokes N" and "size WxH", in that order.
bool parse_info(const std::string& text, GallerySession& s) {
  std::istringstream in(text);
  std::string line, key, value;
  if (!std::getline(in, line) || line != info_magic) return false;
  int64_t width = 0, height = 0;
  for (const char* expected : {"when", "strokes", "size"}) {
    if (!std::getline(in, line)) return false;
    const size_t space = line.find(' ');
    if (space == std::string::npos || line.substr(0, space) != expected) return false;
    value = line.substr(space + 1);
    if (key = expected; key == "when" && !parse_number(value, s.when_s)) return false;
    if (key == "strokes" && (!parse_number(value, s.strokes) || s.strokes < 0)) return false;
    if (key == "size") {
      const size_t x = value.find('x');
      if (x == std::string::npos || !parse_number(value.substr(0, x), width) || !parse_number(value.substr(x + 1), height) ||
          width < 1 || height < 1 || width > 1 << 15 || height > 1 << 15)
        return false;
    }
  }
  s.width = int(width);
  s.height = int(height);
  return !std::getline(in, line);
}

uint64_t bytes_of(const fs::path& folder) {
  uint64_t n = 0;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec))
    if (e.is_regular_file(ec)) n += e.file_size(ec);
  return n;
}

// The folders that are sessions (not a temporary one being written), oldest first: names sort
// by the time they tell.
std::vector<std::string> session_names(const std::string& folder, std::error_code& ec) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    std::error_code dir_ec;
    if (name.rfind(temp_prefix, 0) != 0 && name[0] != '.' && e.is_directory(dir_ec)) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

// What a crash in the middle of a save left behind.
void remove_temporaries(const std::string& folder) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec))
    if (e.path().filename().string().rfind(temp_prefix, 0) == 0) fs::remove_all(e.path(), ec);
}

bool sync_folder(const std::string& folder, std::string& error) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  const bool ok = fd >= 0 && fsync(fd) == 0;
  if (!ok) error = files::error_text(folder, "cannot sync", errno);
  if (fd >= 0) close(fd);
  return ok;
}

std::string local_stamp(int64_t when_s) {
  const time_t t = time_t(when_s);
  struct tm tm {};
  localtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d_%H%M%S", &tm);
  return text;
}

}  // namespace

std::string unused_name(const std::string& folder, int64_t when_s, const std::string& extension) {
  const std::string stamp = local_stamp(when_s);
  std::string name = stamp + extension;
  struct stat st {};
  for (int i = 2; lstat((folder + "/" + name).c_str(), &st) == 0; ++i) name = stamp + "-" + std::to_string(i) + extension;
  return name;
}

Gallery::Gallery(std::string folder, GalleryQuota quota) : folder_(std::move(folder)), quota_(quota) {
  writer_ = std::thread([this] { write_loop(); });
}

Gallery::~Gallery() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  writer_.join();
}

void Gallery::save(VisitWork w) {
  const int64_t start = monotonic_us(), cpu_start = thread_cpu_us();
  Session s;
  const Canvas& c = w.canvas;
  s.width = c.width();
  s.height = c.height();
  std::string error;
  if (!encode_png(c.framebuffer(), s.width, s.height, s.png, session_picture_file, error)) {
    log_line(error + " (the kiosk goes on)");
    if (!w.input_file.empty()) ::unlink(w.input_file.c_str());
    return;
  }
  s.svg = strokes_svg(c, w.strokes, w.dpi);
  s.info = info_text(w);
  s.input_file = std::move(w.input_file);
  s.when_s = w.when_s;
  s.strokes = w.strokes.size();
  s.handover_us = monotonic_us() - start;
  s.handover_cpu_us = thread_cpu_us() - cpu_start;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(std::move(s));
  }
  wake_.notify_one();
}

void Gallery::wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  written_.wait(lock, [this] { return queue_.empty() && !busy_; });
}

void Gallery::write_loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) break;  // stopping, and everything is written
    const Session s = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    // A session not saved takes its input with it: no visitor's samples stay behind unlisted.
    if (!write(s) && !s.input_file.empty()) ::unlink(s.input_file.c_str());
    lock.lock();
    busy_ = false;
    written_.notify_all();
  }
}

bool Gallery::write_files(const Session& s, const std::string& temp, std::string& error) const {
  const std::string picture = temp + "/" + session_picture_file;
  return files::write_file_atomically(picture, std::string_view(reinterpret_cast<const char*>(s.png.data()), s.png.size()),
                                      error) &&
         files::write_file_atomically(temp + "/" + session_strokes_file, s.svg, error) &&
         (s.input_file.empty() || files::move_file(s.input_file, temp + "/" + session_input_file, error)) &&
         files::write_file_atomically(temp + "/" + session_info_file, s.info, error);
}

bool Gallery::write(const Session& s) const {
  const int64_t start = monotonic_us();
  std::string error;
  if (!files::make_folders(folder_, 0700, error)) {
    log_line(error + " (the kiosk goes on)");
    return false;
  }
  remove_temporaries(folder_);
  const std::string name = unused_name(folder_, s.when_s, "");
  std::string temp = folder_ + "/" + temp_prefix + name + "-XXXXXX";
  if (!mkdtemp(temp.data())) {
    log_line(files::error_text(folder_, "cannot make a session folder", errno) + " (the kiosk goes on)");
    return false;
  }
  const std::string final_path = folder_ + "/" + name;
  bool ok = write_files(s, temp, error);
  if (ok && std::rename(temp.c_str(), final_path.c_str()) != 0) {
    error = files::error_text(final_path, "cannot rename into place", errno);
    ok = false;
  }
  if (!ok) {
    std::error_code ec;
    fs::remove_all(temp, ec);
    log_line(error + " (the kiosk goes on)");
    return false;
  }
  if (!sync_folder(folder_, error)) log_line(error);
  keep_to_quota();
  log_line("saved " + files::printable(final_path) + " (" + std::to_string(s.strokes) + " strokes, " +
           std::to_string(bytes_of(final_path) >> 10) + " KiB, " + std::to_string((monotonic_us() - start) / 1000) +
           " ms on the gallery's thread, " + std::to_string(s.handover_us / 1000) + " ms on the drawing thread, " + std::to_string(s.handover_cpu_us / 1000) +
           " ms of its CPU time)");
  return true;
}

// The oldest go first; the newest session always stays.
void Gallery::keep_to_quota() const {
  std::error_code ec;
  const std::vector<std::string> names = session_names(folder_, ec);
  if (ec) return;
  std::vector<uint64_t> sizes;
  uint64_t total = 0;
  for (const std::string& n : names) total += sizes.emplace_back(bytes_of(folder_ + "/" + n));
  size_t kept = names.size();
  for (size_t i = 0; i + 1 < names.size(); ++i) {
    if (int64_t(kept) <= quota_.keep_sessions && total <= uint64_t(quota_.max_bytes)) break;
    fs::remove_all(folder_ + "/" + names[i], ec);
    if (ec) {
      log_line(files::printable(folder_ + "/" + names[i]) + ": cannot remove: " + ec.message());
      return;
    }
    total -= sizes[i];
    --kept;
  }
}

bool read_gallery(const std::string& folder, std::vector<GallerySession>& out, std::string& error) {
  struct stat st {};
  if (stat(folder.c_str(), &st) != 0) return error = files::error_text(folder, "no gallery", errno), false;
  if (!S_ISDIR(st.st_mode)) return error = files::printable(folder) + ": not a folder", false;
  std::error_code ec;
  const std::vector<std::string> names = session_names(folder, ec);
  if (ec) return error = files::printable(folder) + ": cannot read: " + ec.message(), false;
  out.clear();
  for (const std::string& name : names) {
    GallerySession s;
    s.name = name;
    s.path = folder + "/" + name;
    std::string text;
    if (!files::read_file(s.path + "/" + session_info_file, max_info_bytes, text, error)) return false;
    if (!parse_info(text, s))
      return error = files::printable(s.path + "/" + session_info_file) + ": not a gallery session's description", false;
    if (stat((s.path + "/" + session_picture_file).c_str(), &st) != 0)
      return error = files::error_text(s.path + "/" + session_picture_file, "missing", errno), false;
    s.bytes = bytes_of(s.path);
    out.push_back(std::move(s));
  }
  return true;
}

std::string default_gallery_folder() {
  const std::string journal = default_journal_path();
  return journal.empty() ? "" : files::folder_of(journal) + "/gallery";
}

}  // namespace furrow::host
