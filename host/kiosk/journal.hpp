// The journal: every action a visitor commits (a finished stroke or stamp, undo, redo, clear,
// another model, a turn released, the idle reset; host/kiosk/visit.hpp) is appended to a file in the state folder before the kiosk goes on, so a restart after a crash,
// a kill or a power cut shows the same picture. A stroke still being drawn may be lost; a
// finished one never.
//
// Format (little-endian): the header "FURROWJ\n" and a u32 version, then records, each
//   u32 length (of what follows the CRC), u32 CRC-32 (of the same bytes), u8 type, payload.
// The first record is the scene (the models listed, size, view) the actions were drawn on, then
// one record per action, its type the action's kind. A restart applies them in order to the
// visitor's histories, so undo and redo go on as before the crash.
// write() happens on the drawing thread (a copy into the page cache: no crash of the process
// loses it); fdatasync, which waits for the disk, happens on a thread of its own.
//
// On open, a torn or corrupt tail (a record cut short by a power cut, a bad CRC) is cut off with
// one log line; a journal of another version or another scene, or not a journal at all, is
// renamed aside (PATH.old-SECONDS) and a new one started: never trusted, never destroyed.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "device/canvas/canvas.hpp"
#include "device/stroke/stroke.hpp"
#include "host/kiosk/visit.hpp"
#include "host/stroke_feeder.hpp"
#include "host/values.hpp"

namespace furrow::host {

// 2: a stroke is its brush, noise seed and skeleton (the turtle's walk), drawn again as walked.
// 3: every committed action: stamps (their skeletons), undo, redo, model, view, idle reset.
inline constexpr uint32_t journal_version = 3;
// A journal is compacted at each idle reset; one larger than this is not read, but set aside.
inline constexpr uint64_t journal_max_bytes = 256ull << 20;

// What the actions were drawn on: a journal of another scene does not belong on this canvas.
struct JournalScene {
  std::string model;
  Size size;
  ViewAngles view;
  friend bool operator==(const JournalScene&, const JournalScene&) = default;
};

// One action as read back.
using JournalAction = VisitAction;

// The bytes of a record, and the reading of a whole journal's text, for the Journal below and
// for tests that make damaged journals.
std::string journal_header();
std::string encode_record(uint8_t type, const std::string& payload);
std::string encode_scene(const JournalScene& scene);
std::string encode_stroke(const Stroke& stroke);
std::string encode_clear();
std::string encode_action(const VisitAction& action);

struct JournalContents {
  enum class Verdict { ok, empty, not_a_journal, other_version } verdict = Verdict::ok;
  uint32_t version = 0;
  std::vector<JournalScene> scenes;    // in order; the last one is the canvas's
  std::vector<JournalAction> actions;  // after the last scene
  uint64_t good_bytes = 0;             // the header and the records that read whole
  std::string tail_problem;            // why reading stopped before the end, or ""
};
JournalContents read_journal_text(const std::string& text);

struct JournalStats {
  uint64_t records = 0, durable = 0, syncs = 0;  // records written this run, on the disk, fdatasync calls
  int64_t write_us_median = 0, sync_us_median = 0, sync_us_max = 0;
};

class Journal {
 public:
  // The journal at `path` for this scene: read (its actions kept for replay()), repaired or set
  // aside as the header says, and opened for appending; missing, it is created. False with a
  // one-line `error` when it can be neither read nor written (the kiosk then runs without).
  static std::unique_ptr<Journal> open(const std::string& path, const JournalScene& scene, std::string& error);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // Applies the actions read by open() to the visit (bookkeeping only: the caller lays the ink).
  size_t replay(Visit& visit);
  // The same for a single model's drawing, laid on the canvas (whose background is rendered).
  size_t replay(Canvas& canvas);
  size_t actions_read() const { return restored_.size(); }

  // Appends, then hands the fdatasync to the syncing thread. A failed write is logged once (a
  // full disk never stops the kiosk) and tried again with the next action. The idle reset
  // compacts instead: the journal is replaced (atomically) by its scene alone.
  void append_stroke(const Stroke& stroke);
  void append_clear();
  void append_action(const VisitAction& action);
  // Prints "journal: N" on standard output after each action is written (for tests that kill
  // the kiosk: what it had committed).
  void log_commits() { log_commits_ = true; }

  // Compaction at an idle reset: the journal starts over with only its scene, written beside it
  // and renamed over it, so a crash leaves the old journal or the new one, never a torn one.
  // False after one log line when it could not (the reset is then appended as a record).
  bool restart();
  size_t actions() const { return actions_; }

  // Waits for the syncing thread to catch up (at exit).
  void flush();
  JournalStats stats() const;
  const std::string& path() const { return path_; }

 private:
  Journal(std::string path, int fd, JournalScene scene);
  void append(const std::string& record);
  void counted();
  void sync_loop();

  std::string path_;
  JournalScene scene_;
  int fd_ = -1;  // swapped by restart() under the mutex
  uint64_t size_ = 0;     // of the file: a failed write is cut back to it
  uint64_t actions_ = 0;  // in the journal: replayed and appended
  std::vector<JournalAction> restored_;
  bool log_commits_ = false;
  bool write_failed_ = false;
  mutable std::mutex mutex_;
  std::condition_variable wake_, synced_;
  uint64_t written_ = 0, durable_ = 0, syncs_ = 0;
  bool stopping_ = false;
  std::vector<int64_t> write_us_, sync_us_;
  int64_t sync_us_max_ = 0;
  std::thread syncer_;
};

// Replays the journal into the visit, saying how many actions came back.
void restore_journal(Journal& journal, Visit& visit);
// The journal's line of --stats: records written and what writing and syncing them cost.
void print_journal_stats(const Journal& journal);

// $XDG_STATE_HOME/furrow/journal, else ~/.local/state/furrow/journal ("" when neither is set).
std::string default_journal_path();

}  // namespace furrow::host
