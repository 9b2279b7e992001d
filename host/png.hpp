// PNG output for frames: 0xAARRGGBB pixels, row-major, written through files::AtomicFile so a
// reader (or a crash) never sees a half-written picture and an error leaves nothing behind.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace furrow::host {

// Opaque frames are stored as 8-bit RGB, others as 8-bit RGBA. On failure returns false and
// sets `error` to "PATH: problem".
bool write_png(const std::string& path, const uint32_t* pixels, int width, int height, std::string& error);
// The PNG file's bytes, for outputs committed together with others (`name` is for errors).
bool encode_png(const uint32_t* pixels, int width, int height, std::vector<uint8_t>& out, const std::string& name,
                std::string& error);

}  // namespace furrow::host
