#include "host/kiosk/orbit.hpp"

namespace furrow::host {

ViewAngles OrbitDrag::turned(ViewAngles start, int width, int dx, int dy) {
  const int w = width < 1 ? 1 : width;
  // 180 degrees across the screen: a drag of the whole width shows the object's back. The
  // surface under the pen follows it: a drag to the right moves the eye to the left (yaw
  // down), a drag downwards raises the eye. Drags are clamped to two screens, so the ratio
  // cannot leave fx's range.
  auto degrees = [w](int d) {
    const int64_t c = d > 2 * w ? 2 * w : (d < -2 * w ? -2 * w : d);
    return fx::ratio(180 * c, w);
  };
  fx yaw = start.yaw - degrees(dx);
  fx pitch = start.pitch + degrees(dy);
  const fx full = fx::from_int(360), half = fx::from_int(180);
  while (yaw >= half) yaw -= full;
  while (yaw < -half) yaw += full;
  const fx limit = fx::from_int(orbit_max_pitch);
  if (pitch > limit) pitch = limit;
  if (pitch < -limit) pitch = -limit;
  return {yaw, pitch};
}

void OrbitDrag::begin(ViewAngles start, int width, int x, int y) {
  start_ = view_ = start;
  width_ = width;
  x0_ = x;
  y0_ = y;
  active_ = true;
}

ViewAngles OrbitDrag::drag(int x, int y) {
  if (active_) view_ = turned(start_, width_, x - x0_, y - y0_);
  return view_;
}

ViewAngles OrbitDrag::end(int x, int y) {
  drag(x, y);
  active_ = false;
  return view_;
}

}  // namespace furrow::host
