// The picture's fingerprint, printed by `furrow render` and pinned by the golden tests.
#pragma once

#include <cstdint>
#include <string>

namespace furrow::host {

// FNV-1a 64 over the pixels as little-endian 32-bit 0xAARRGGBB values, row-major.
uint64_t frame_hash(const uint32_t* pixels, int width, int height);
std::string hash_hex(uint64_t hash);  // 16 lower-case hex digits

}  // namespace furrow::host
