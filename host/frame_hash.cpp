#include "host/frame_hash.hpp"

#include <cstdio>

#include "device/canvas/canvas.hpp"

namespace furrow::host {

uint64_t frame_hash(const uint32_t* pixels, int width, int height) {
  FrameHash h;
  h.add(pixels, size_t(width) * size_t(height));
  return h.value();
}

std::string hash_hex(uint64_t hash) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace furrow::host
