#include "host/frame_hash.hpp"

#include <cstdio>

namespace furrow::host {

uint64_t frame_hash(const uint32_t* pixels, int width, int height) {
  uint64_t h = 0xcbf29ce484222325ull;
  const size_t n = size_t(width) * size_t(height);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t p = pixels[i];
    for (int b = 0; b < 4; ++b) {
      h ^= (p >> (8 * b)) & 0xffu;
      h *= 0x100000001b3ull;
    }
  }
  return h;
}

std::string hash_hex(uint64_t hash) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace furrow::host
