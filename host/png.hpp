// PNG output for frames: 0xAARRGGBB pixels, row-major, written through files::AtomicFile so a
// reader (or a crash) never sees a half-written picture and an error leaves nothing behind.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace furrow::host {

// How rows are filtered before compression (the PNG filter types, or the best of them per row
// by the sum of absolute differences).
enum class PngFilter { none, sub, up, paeth, adaptive };

// zlib's deflate strategies: its default matching, matches biased towards filtered data, or
// run lengths only (distance 1).
enum class PngStrategy { standard, filtered, rle };

// The defaults encode a 1080p frame in about 45-50 ms of CPU (docs/PERFORMANCE.md, "Writing PNG"):
// zlib's fastest level on Sub-filtered rows, the fastest of zlib's settings that is not much
// larger; files about 1.3x the size libpng's defaults write in 0.35 s.
struct PngSettings {
  int level = 1;  // zlib's compression level, 0..9
  PngFilter filter = PngFilter::sub;
  PngStrategy strategy = PngStrategy::standard;
};

// The encoder works a row at a time: the frame's rows are filtered one by one (the raw row above
// kept) and fed to zlib's deflate, whose output goes into IDAT chunks of this many bytes as it
// fills. Its working memory besides the file is three or four rows, one chunk and zlib's state
// (about 262 KiB; 343 KiB in all at 1920 wide), whatever the height.
inline constexpr size_t png_idat_bytes = size_t(64) * 1024;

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
