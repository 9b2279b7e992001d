// The visitors' gallery: at each idle reset, what the visitor left is saved in a folder of its
// own (docs/KIOSK.md, "The visitors' gallery"):
//   GALLERY/2026-12-21_183502/picture.png   the frame as it was before the reset
//                             strokes.svg   the strokes in millimetres, one group per colour
//                             input.fpen    the visitor's pen samples (replays to the picture),
//                                           moved in from the spool they were written to
//                             session.txt   when, how many strokes, the frame's size
// A session folder is written as a temporary folder (.tmp-NAME-XXXXXX) and renamed into place:
// it appears whole or not at all. A quota (the newest N sessions, the newest that fit in M
// megabytes) drops the oldest. A folder that cannot be written, or a full disk, costs one log
// line: the kiosk goes on. The drawing thread only copies the frame and writes the SVG's text;
// the PNG is encoded and the files written and synced on the gallery's own thread.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "device/canvas/canvas.hpp"
#include "hal/replay/replay.hpp"
#include "host/kiosk/orbit.hpp"

namespace furrow::host {

inline constexpr int64_t default_gallery_keep_sessions = 1000;
inline constexpr int64_t default_gallery_max_mb = 2048;

inline constexpr const char* session_picture_file = "picture.png";
inline constexpr const char* session_strokes_file = "strokes.svg";
inline constexpr const char* session_input_file = "input.fpen";
inline constexpr const char* session_info_file = "session.txt";

struct GalleryQuota {
  int64_t keep_sessions = default_gallery_keep_sessions;
  int64_t max_bytes = default_gallery_max_mb << 20;
};

// What a visitor leaves: the frame (as the canvas shows it), the strokes in force, the input.
struct VisitWork {
  const Canvas& canvas;
  StrokeList strokes;
  // A closed recording the gallery takes: moved into the session (renamed, or copied across
  // file systems), removed when the save fails. "": the session has no input.fpen.
  std::string input_file;
  double dpi;      // of the screen: the SVG's millimetres
  int64_t when_s;  // seconds since the epoch
};

class Gallery {
 public:
  Gallery(std::string folder, GalleryQuota quota);
  // Writes the saves handed over before it goes.
  ~Gallery();
  Gallery(const Gallery&) = delete;
  Gallery& operator=(const Gallery&) = delete;

  // Takes what the session needs (the frame encoded as PNG, the SVG's text, the input's file) and hands
  // it to the gallery's thread, which writes it, then drops the oldest past the quota. A save
  // that fails costs one log line and leaves nothing half-written. The PNG is made here, on the
  // drawing thread, at the idle reset when nobody draws: a copy of the frame for the other
  // thread would hold 4 bytes a pixel more at the kiosk's peak.
  void save(VisitWork work);
  // Until every save handed over is written (or has failed).
  void wait();
  const std::string& folder() const { return folder_; }

 private:
  struct Session {
    std::vector<uint8_t> png;  // empty: the picture could not be encoded (said already)
    int width = 0, height = 0;
    std::string svg, info;
    std::string input_file;
    int64_t when_s = 0;
    size_t strokes = 0;
    int64_t handover_us = 0, handover_cpu_us = 0;  // what taking it cost the drawing thread
  };
  void write_loop();
  bool write(const Session& s) const;
  bool write_files(const Session& s, const std::string& temp, std::string& error) const;
  void keep_to_quota() const;

  std::string folder_;
  GalleryQuota quota_;
  std::mutex mutex_;
  std::condition_variable wake_, written_;
  std::deque<Session> queue_;
  bool busy_ = false, stopping_ = false;
  std::thread writer_;
};

struct GallerySession {
  std::string name, path;
  int64_t when_s = 0;
  int64_t strokes = 0;
  int width = 0, height = 0;
  uint64_t bytes = 0;  // of its files
};

// The sessions in `folder`, oldest first. False with `error` naming the folder, or the first
// session folder that is not whole (its session.txt missing or malformed, its picture missing).
bool read_gallery(const std::string& folder, std::vector<GallerySession>& out, std::string& error);

// A file or folder name for something saved at `when_s` (local time, YYYY-MM-DD_HHMMSS) that is
// not yet taken in `folder` (a -2, -3... suffix when it is), with `extension` ("" or ".fpen").
std::string unused_name(const std::string& folder, int64_t when_s, const std::string& extension);

// The state folder's gallery/, next to the journal ("" when there is no state folder).
std::string default_gallery_folder();

}  // namespace furrow::host
