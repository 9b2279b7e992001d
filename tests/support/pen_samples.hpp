// Pen samples written out by hand in the tests.
#pragma once

#include <cstdint>

#include "hal/hal.hpp"

namespace furrow_test {

// At time t (µs), device position (x, y), pressure p; out of proximity the tool is none.
inline furrow::hal::PenSample pen_sample(int64_t t, int32_t x, int32_t y, int32_t p, bool in_proximity, bool tip_down,
                                         furrow::hal::PenTool tool = furrow::hal::PenTool::pen) {
  furrow::hal::PenSample s;
  s.t_us = t;
  s.x = x;
  s.y = y;
  s.pressure = p;
  s.tool = in_proximity ? tool : furrow::hal::PenTool::none;
  s.in_proximity = in_proximity;
  s.tip_down = tip_down;
  return s;
}

}  // namespace furrow_test
