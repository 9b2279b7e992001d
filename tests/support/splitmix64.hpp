// Deterministic random inputs for the tests and the benchmarks: the SplitMix64 generator gives
// the same numbers on every machine and compiler (the std distributions are
// implementation-defined).
#pragma once

#include <cstdint>

namespace furrow_test {

struct SplitMix64 {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // In [lo, hi), from the top 53 bits.
  double uniform(double lo, double hi) { return lo + (hi - lo) * double(next() >> 11) * 0x1.0p-53; }
};

}  // namespace furrow_test
