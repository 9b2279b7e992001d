// PNG output for frames: 0xAARRGGBB pixels, row-major, written through files::AtomicFile so a
// reader (or a crash) never sees a half-written picture and an error leaves nothing behind.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace furrow::host {

// How rows are filtered before compression (the PNG filter types, or the best of them per row
// by the sum of absolute differences).
enum class PngFilter { none, sub, up, paeth, adaptive };

// The defaults encode a 1080p frame in about 25-30 ms (docs/PERFORMANCE.md): libdeflate's
// fastest level on Sub-filtered rows, files about 1.12x the size libpng's defaults wrote in 0.7 s.
struct PngSettings {
  int level = 1;  // libdeflate's compression level, 0..12
  PngFilter filter = PngFilter::sub;
};

// Opaque frames are stored as 8-bit RGB, others as 8-bit RGBA. On failure returns false and
// sets `error` to "PATH: problem".
bool write_png(const std::string& path, const uint32_t* pixels, int width, int height, std::string& error);
// The PNG file's bytes, for outputs committed together with others (`name` is for errors).
bool encode_png(const uint32_t* pixels, int width, int height, std::vector<uint8_t>& out, const std::string& name,
                std::string& error, const PngSettings& settings = {});

// Reads a PNG (any kind libpng reads) as 0xAARRGGBB pixels, refusing pictures larger than
// `max_pixels`; false with `error` "PATH: problem".
bool read_png(const std::string& path, std::vector<uint32_t>& pixels, int& width, int& height, std::string& error,
              int64_t max_pixels = int64_t(8192) * 8192);

}  // namespace furrow::host
