#include "host/kiosk/watchdog.hpp"

#include <systemd/sd-daemon.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <thread>

#include "host/platform.hpp"

namespace furrow::host {

namespace {
// STATUS= at most this often: `systemctl status` shows it; more would only be traffic.
constexpr int64_t status_interval_us = 2'000'000;

int local_day_of_year() {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  return local.tm_year * 400 + local.tm_yday;
}
}  // namespace

Watchdog::Watchdog(uint64_t stall_after_turns) : stall_after_turns_(stall_after_turns) {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  notifying_ = socket && *socket;
  uint64_t usec = 0;
  if (notifying_ && sd_watchdog_enabled(0, &usec) > 0 && usec > 0) ping_interval_us_ = int64_t(usec / 2);
}

void Watchdog::ready() {
  if (!notifying_) return;
  const int64_t now = monotonic_us();
  sd_notify(0, "READY=1\nSTATUS=drawing");
  next_ping_us_ = now;
  day_ = local_day_of_year();
  next_status_us_ = now + status_interval_us;
  rate_since_us_ = now;
}

void Watchdog::turn(uint64_t strokes) {
  ++turns_;
  if (stall_after_turns_ && turns_ == stall_after_turns_) stall();
  if (!notifying_) return;
  const int64_t now = monotonic_us();
  if (ping_interval_us_ > 0 && now >= next_ping_us_) {
    sd_notify(0, "WATCHDOG=1");
    next_ping_us_ = now + ping_interval_us_;
  }
  if (now >= next_status_us_) send_status(now, strokes);
}

void Watchdog::send_status(int64_t now, uint64_t strokes) {
  const int day = local_day_of_year();
  if (day != day_) {
    day_ = day;
    strokes_at_day_start_ = strokes;
  }
  const double seconds = double(now - rate_since_us_) / 1e6;
  const double fps = seconds > 0 ? double(turns_ - rate_turns_) / seconds : 0.0;
  sd_notifyf(0, "STATUS=%llu strokes today, %.0f frames/s", static_cast<unsigned long long>(strokes - strokes_at_day_start_),
             fps);
  rate_since_us_ = now;
  rate_turns_ = turns_;
  next_status_us_ = now + status_interval_us;
}

void Watchdog::stall() {
  if (notifying_) sd_notify(0, "STATUS=stalled (test)");
  std::fprintf(stderr, "furrow: kiosk: stalled after %llu turns (test)\n", static_cast<unsigned long long>(turns_));
  while (!quit_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

}  // namespace furrow::host
