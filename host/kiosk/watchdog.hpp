// The kiosk watched by systemd (Type=notify, sd_notify(3)): READY=1 once the first frame is on
// screen, WATCHDOG=1 from the main loop while its turns go on (a loop stuck anywhere stops the
// pings, and systemd restarts the kiosk after WatchdogSec), STATUS= with the day's strokes and
// the frame rate. Without NOTIFY_SOCKET (not started by systemd) it does nothing.
#pragma once

#include <cstdint>

namespace furrow::host {

class Watchdog {
 public:
  // stall_after_turns > 0: a test of the watchdog; after that many turns the loop stops (as a
  // hung one would) until SIGINT or SIGTERM.
  explicit Watchdog(uint64_t stall_after_turns = 0);

  // The first frame is on screen.
  void ready();
  // One turn of the main loop is done; `strokes`: the visitors' strokes so far.
  void turn(uint64_t strokes);

  // Pings are due this often (half of WATCHDOG_USEC); 0 when systemd watches nothing.
  int64_t ping_interval_us() const { return ping_interval_us_; }

 private:
  void send_status(int64_t now, uint64_t strokes);
  void stall();

  bool notifying_ = false;
  int64_t ping_interval_us_ = 0;
  int64_t next_ping_us_ = 0, next_status_us_ = 0;
  uint64_t turns_ = 0, stall_after_turns_ = 0;
  // The frame rate over the last status interval; strokes since local midnight.
  int64_t rate_since_us_ = 0;
  uint64_t rate_turns_ = 0;
  int day_ = -1;
  uint64_t strokes_at_day_start_ = 0;
};

}  // namespace furrow::host
