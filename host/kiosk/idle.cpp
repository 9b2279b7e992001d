#include "host/kiosk/idle.hpp"

namespace furrow::host {

IdleEvent IdleWatch::update(int64_t now_us, bool pen_near) {
  if (!started_) {
    started_ = true;
    last_near_us_ = now_us;
  }
  if (pen_near) {
    last_near_us_ = now_us;
    if (!idle_) return IdleEvent::none;
    idle_ = false;
    return IdleEvent::visitor_arrived;
  }
  if (idle_ || now_us - last_near_us_ < timeout_us_) return IdleEvent::none;
  idle_ = true;
  return IdleEvent::idle_reset;
}

}  // namespace furrow::host
