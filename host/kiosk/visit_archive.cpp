#include "host/kiosk/visit_archive.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <ctime>

#include "files/files.hpp"

namespace furrow::host {

namespace {

void log_line(const std::string& what) { std::fprintf(stderr, "furrow: visit input: %s\n", what.c_str()); }

bool is_file(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// A spool whose writer is gone: nobody holds the lock its writer takes (a closed spool holds none).
bool is_abandoned(const std::string& path, time_t& modified) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return false;
  struct stat st {};
  const bool abandoned = fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && flock(fd, LOCK_EX | LOCK_NB) == 0;
  modified = st.st_mtime;
  close(fd);
  return abandoned;
}

std::vector<std::string> spools_in(const std::string& folder) {
  std::vector<std::string> paths;
  if (DIR* dir = opendir(folder.c_str())) {
    while (const dirent* e = readdir(dir))
      if (std::string_view(e->d_name).rfind(visit_spool_prefix, 0) == 0) paths.push_back(folder + "/" + e->d_name);
    closedir(dir);
  }
  return paths;
}

void remove_spool(const std::string& path) {
  if (!path.empty()) unlink(path.c_str());
}

enum class Salvaged : uint8_t { kept, unreadable, not_written };

// Every sample up to the end, or up to a line a power cut left half-written: what is kept always
// parses. `note`: why it stopped short, or the error.
Salvaged salvage(const std::string& spool, const std::string& kept, int64_t& samples, std::string& note) {
  hal::RecordingReader reader;
  if (!reader.open(spool, note)) return Salvaged::unreadable;
  hal::RecordingWriter writer;
  if (!writer.open(kept, reader.info(), note, hal::RecordingWriter::OnFailure::write_nothing)) return Salvaged::not_written;
  hal::PenSample s{};
  while (reader.next(s) && writer.write(s)) {
  }
  samples = writer.samples_written();
  if (!writer.close(note)) return Salvaged::not_written;
  note = reader.error();
  return Salvaged::kept;
}

std::vector<std::string> spool_folders(const VisitArchiveSetup& setup) {
  std::vector<std::string> folders;
  if (setup.gallery) folders.push_back(setup.gallery->folder());
  if (!setup.record_folder.empty()) folders.push_back(setup.record_folder);
  return folders;
}

}  // namespace

void VisitRecorder::start(const hal::PenDeviceInfo& info) {
  started_ = true;
  std::string first_error;
  for (const std::string& folder : folders_) {
    std::string error;
    const std::string path = folder + "/" + visit_spool_prefix + std::to_string(getpid()) + "-" + std::to_string(++visits_) + ".fpen";
    if (files::make_folders(folder, 0700, error) && writer_.open(path, info, error)) {
      spool_ = path;
      return;
    }
    if (first_error.empty()) first_error = error;
  }
  failed_ = true;
  log_line(first_error + " (this visitor's input is not kept; the kiosk goes on)");
}

void VisitRecorder::sample(const hal::PenDeviceInfo& info, const hal::PenSample& s) {
  if (folders_.empty()) return;
  if (!started_) {
    if (!s.in_proximity) return;
    start(info);
  }
  if (failed_ || full_) return;
  if (writer_.samples_written() >= int64_t(max_visit_samples)) {
    log_line("visit longer than " + std::to_string(max_visit_samples) + " samples: the rest is not recorded");
    full_ = true;
    return;
  }
  if (!writer_.write(s)) {
    log_line(writer_.error() + " (the samples before it are kept; the kiosk goes on)");
    failed_ = true;
  }
}

std::string VisitRecorder::take() {
  std::string closed;
  if (writer_.is_open()) {
    std::string error;
    // After a failed write close() keeps the samples before it, and says so again.
    if (!writer_.close(error) && !failed_) log_line(error);
    if (is_file(spool_)) closed = spool_;
  }
  spool_.clear();
  started_ = full_ = failed_ = false;
  return closed;
}

void recover_visit_spools(const std::vector<std::string>& folders, const std::string& record_folder) {
  for (const std::string& folder : folders) {
    for (const std::string& spool : spools_in(folder)) {
      time_t modified = 0;
      if (!is_abandoned(spool, modified)) continue;
      const std::string what = "the input of a visit the kiosk did not close, " + files::printable(spool);
      if (record_folder.empty()) {
        log_line("removed " + what + " (no --record-sessions folder to keep it in)");
        remove_spool(spool);
        continue;
      }
      const std::string kept = record_folder + "/" + unused_name(record_folder, int64_t(modified), ".fpen");
      std::string note;
      int64_t samples = 0;
      switch (salvage(spool, kept, samples, note)) {
        case Salvaged::kept:
          log_line("kept " + what + ", as " + files::printable(kept) + " (" + std::to_string(samples) + " samples" +
                   (note.empty() ? "" : "; cut at " + note) + ")");
          remove_spool(spool);
          break;
        case Salvaged::unreadable:
          log_line("removed " + what + ": " + note);
          remove_spool(spool);
          break;
        case Salvaged::not_written:
          log_line(note + " (" + what + " is left where it is; the kiosk goes on)");
          break;
      }
    }
  }
}

VisitArchive::VisitArchive(const Canvas& canvas, std::function<StrokeList()> strokes, VisitArchiveSetup setup)
    : canvas_(canvas), strokes_(std::move(strokes)), setup_(std::move(setup)), recorder_(spool_folders(setup_)) {
  recover_visit_spools(spool_folders(setup_), setup_.record_folder);
}

void VisitArchive::record(const std::string& input, int64_t when_s, bool gallery_takes_it) {
  if (input.empty()) return;
  if (setup_.record_folder.empty()) {
    if (!gallery_takes_it) remove_spool(input);
    return;
  }
  std::string error;
  const std::string path = setup_.record_folder + "/" + unused_name(setup_.record_folder, when_s, ".fpen");
  const bool ok = gallery_takes_it ? files::copy_file_atomically(input, path, error) : files::move_file(input, path, error);
  if (!ok) std::fprintf(stderr, "furrow: record-sessions: %s (the kiosk goes on)\n", error.c_str());
  if (!ok && !gallery_takes_it) remove_spool(input);
}

void VisitArchive::idle_reset() {
  const std::string input = recorder_.take();
  const int64_t now = int64_t(std::time(nullptr));
  const StrokeList strokes = strokes_();
  const bool to_gallery = setup_.gallery && !strokes.empty();
  record(input, now, to_gallery);
  if (to_gallery) setup_.gallery->save(VisitWork{canvas_, strokes, input, setup_.dpi, now});
  if (setup_.journal) setup_.journal->restart();
}

void VisitArchive::finish() { record(recorder_.take(), int64_t(std::time(nullptr)), false); }

}  // namespace furrow::host
