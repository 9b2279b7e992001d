// The core's fixed point as doubles and back, for tests and benchmarks that check or drive the
// core with values worked out in double (1 raw unit = 1/65536; to the nearest raw unit).
#pragma once

#include <cmath>
#include <cstdint>

#include "device/fixed/fixed.hpp"

namespace furrow_test {

inline double to_d(furrow::fx v) { return v.raw / 65536.0; }
inline furrow::fx to_fx(double v) { return furrow::fx::from_raw(int32_t(std::lround(v * 65536.0))); }

}  // namespace furrow_test
