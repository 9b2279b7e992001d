// Between visitors: the kiosk watches the pen's proximity on the loop's clock. After
// idle_timeout without the pen near the tablet the visitor is taken to have left: one
// idle_reset is reported (the work is saved, the object and view reset, the journal compacts),
// and the kiosk is idle (attract mode) until the pen comes near again, which is reported as
// visitor_arrived in the same frame (attract mode stops, the canvas is clean).
#pragma once

#include <cstdint>

namespace furrow::host {

inline constexpr int default_idle_timeout_s = 90;
inline constexpr int max_idle_timeout_s = 24 * 3600;

enum class IdleEvent : uint8_t {
  none,
  idle_reset,       // the visitor left: save, reset, start attracting
  visitor_arrived,  // the pen came near while idle: stop attracting
};

// What hears the kiosk's idle events (the journal compacts and the gallery is saved on
// idle_reset). Called from the loop's thread; idle_reset before the reset, while the canvas
// still shows the visitor's work.
class IdleListener {
 public:
  virtual ~IdleListener() = default;
  virtual void idle_reset() = 0;
  virtual void visitor_arrived() {}
};

class IdleWatch {
 public:
  explicit IdleWatch(int64_t timeout_us = int64_t(default_idle_timeout_s) * 1'000'000) : timeout_us_(timeout_us) {}

  // Called once a frame with the loop's clock (monotonic, or the replay's simulated clock) and
  // whether the pen is in proximity now.
  IdleEvent update(int64_t now_us, bool pen_near);

  bool idle() const { return idle_; }
  int64_t timeout_us() const { return timeout_us_; }
  // When the pen was last near (or when the watch started).
  int64_t last_near_us() const { return last_near_us_; }

 private:
  int64_t timeout_us_;
  int64_t last_near_us_ = 0;
  bool started_ = false;
  bool idle_ = false;
};

}  // namespace furrow::host
