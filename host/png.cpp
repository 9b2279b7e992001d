#include "host/png.hpp"

#include <png.h>

#include <libdeflate.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "files/files.hpp"

namespace furrow::host {

namespace {

// The frame's rows as PNG scanlines (a filter byte, then RGB or RGBA bytes), unfiltered.
std::vector<uint8_t> scanlines(const uint32_t* pixels, int width, int height, int channels) {
  const size_t stride = 1 + size_t(width) * size_t(channels);
  std::vector<uint8_t> out(stride * size_t(height));
  for (int y = 0; y < height; ++y) {
    uint8_t* o = &out[stride * size_t(y)];
    *o++ = 0;
    const uint32_t* row = pixels + size_t(y) * size_t(width);
    for (int x = 0; x < width; ++x, o += channels) {
      const uint32_t p = row[x];
      o[0] = uint8_t(p >> 16);
      o[1] = uint8_t(p >> 8);
      o[2] = uint8_t(p);
      if (channels == 4) o[3] = uint8_t(p >> 24);
    }
  }
  return out;
}

uint8_t paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return uint8_t(pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
}

// One row filtered with `type` (1 sub, 2 up, 4 paeth) from its raw bytes and the raw row above
// (zeros for the first row).
void filter_row(int type, const uint8_t* raw, const uint8_t* above, size_t n, int bpp, uint8_t* out) {
  for (size_t i = 0; i < n; ++i) {
    const int a = i >= size_t(bpp) ? raw[i - size_t(bpp)] : 0, b = above[i];
    const int c = i >= size_t(bpp) ? above[i - size_t(bpp)] : 0;
    const int predicted = type == 1 ? a : type == 2 ? b : type == 4 ? paeth(a, b, c) : 0;
    out[i] = uint8_t(raw[i] - predicted);
  }
}

unsigned cost(const uint8_t* row, size_t n) {
  unsigned sum = 0;
  for (size_t i = 0; i < n; ++i) sum += unsigned(row[i] < 128 ? row[i] : 256 - row[i]);
  return sum;
}

// Filters every scanline in place, last row first so each row still sees the raw row above.
void filter_scanlines(std::vector<uint8_t>& lines, int height, size_t stride, int bpp, PngFilter filter) {
  if (filter == PngFilter::none) return;
  const size_t n = stride - 1;
  std::vector<uint8_t> zeros(n, 0), raw(n), trial(n), best(n);
  for (int y = height - 1; y >= 0; --y) {
    uint8_t* line = &lines[stride * size_t(y)];
    const uint8_t* above = y > 0 ? &lines[stride * size_t(y - 1)] + 1 : zeros.data();
    std::memcpy(raw.data(), line + 1, n);
    int type = filter == PngFilter::sub ? 1 : filter == PngFilter::up ? 2 : 4;
    if (filter == PngFilter::adaptive) {
      unsigned least = cost(raw.data(), n);
      type = 0;
      best = raw;
      for (int t : {1, 2, 4}) {
        filter_row(t, raw.data(), above, n, bpp, trial.data());
        const unsigned c = cost(trial.data(), n);
        if (c < least) least = c, type = t, best.swap(trial);
      }
      std::memcpy(line + 1, best.data(), n);
    } else {
      filter_row(type, raw.data(), above, n, bpp, line + 1);
    }
    line[0] = uint8_t(type);
  }
}

void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  const uint8_t b[4] = {uint8_t(v >> 24), uint8_t(v >> 16), uint8_t(v >> 8), uint8_t(v)};
  out.insert(out.end(), b, b + 4);
}

void put_chunk(std::vector<uint8_t>& out, const char type[4], const uint8_t* data, size_t n) {
  put_u32(out, uint32_t(n));
  const size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data, data + n);
  put_u32(out, uint32_t(libdeflate_crc32(0, &out[start], n + 4)));
}

struct CompressorDeleter {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

}  // namespace

bool encode_png(const uint32_t* pixels, int width, int height, std::vector<uint8_t>& encoded, const std::string& path,
                std::string& error, const PngSettings& settings) {
  if (width <= 0 || height <= 0 || !pixels) {
    error = path + ": nothing to write (empty image)";
    return false;
  }
  const size_t count = size_t(width) * size_t(height);
  bool opaque = true;
  for (size_t i = 0; i < count && opaque; ++i) opaque = (pixels[i] >> 24) == 0xffu;
  const int channels = opaque ? 3 : 4;
  std::vector<uint8_t> lines = scanlines(pixels, width, height, channels);
  filter_scanlines(lines, height, lines.size() / size_t(height), channels, settings.filter);

  std::unique_ptr<libdeflate_compressor, CompressorDeleter> compressor(libdeflate_alloc_compressor(settings.level));
  if (!compressor) {
    error = path + ": PNG encoding failed: no compressor for level " + std::to_string(settings.level);
    return false;
  }
  // Left uninitialised: the bound is about the input's size, and only the pages the compressed
  // stream is written to become resident.
  const size_t bound = libdeflate_zlib_compress_bound(compressor.get(), lines.size());
  const std::unique_ptr<uint8_t[]> zlib(new uint8_t[bound]);
  const size_t zlib_size = libdeflate_zlib_compress(compressor.get(), lines.data(), lines.size(), zlib.get(), bound);
  if (zlib_size == 0) {
    error = path + ": PNG encoding failed: compression";
    return false;
  }
  // The scanlines (3 or 4 bytes a pixel) go before the file is put together, and the file is
  // sized once: a kiosk's snapshot at 1080p would otherwise hold three copies at its peak.
  std::vector<uint8_t>().swap(lines);

  static constexpr uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  static constexpr size_t idat_max = size_t(1) << 24;  // chunks stay far below PNG's 2^31 limit
  const size_t chunks = (zlib_size + idat_max - 1) / idat_max;
  encoded.clear();
  encoded.reserve(8 + (12 + 13) + chunks * 12 + zlib_size + 12);
  encoded.assign(signature, signature + 8);
  std::vector<uint8_t> header;
  put_u32(header, uint32_t(width));
  put_u32(header, uint32_t(height));
  const uint8_t depth_and_type[5] = {8, uint8_t(opaque ? 2 : 6), 0, 0, 0};  // 8 bits, RGB or RGBA, deflate, no interlace
  header.insert(header.end(), depth_and_type, depth_and_type + 5);
  put_chunk(encoded, "IHDR", header.data(), header.size());
  for (size_t at = 0; at < zlib_size; at += idat_max)
    put_chunk(encoded, "IDAT", zlib.get() + at, std::min(idat_max, zlib_size - at));
  put_chunk(encoded, "IEND", nullptr, 0);
  return true;
}

bool write_png(const std::string& path, const uint32_t* pixels, int width, int height, std::string& error) {
  std::vector<uint8_t> encoded;
  return encode_png(pixels, width, height, encoded, path, error) &&
         files::write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(encoded.data()), encoded.size()),
                                      error);
}

bool read_png(const std::string& path, std::vector<uint32_t>& pixels, int& width, int& height, std::string& error,
              int64_t max_pixels) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str()))
    return error = files::printable(path) + ": not a readable PNG: " + image.message, false;
  if (int64_t(image.width) * image.height > max_pixels) {
    png_image_free(&image);
    return error = files::printable(path) + ": picture too large", false;
  }
  image.format = PNG_FORMAT_BGRA;  // the bytes of 0xAARRGGBB on a little-endian machine
  pixels.assign(size_t(image.width) * image.height, 0);
  if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) {
    png_image_free(&image);
    return error = files::printable(path) + ": not a readable PNG: " + image.message, false;
  }
  width = int(image.width);
  height = int(image.height);
  return true;
}

}  // namespace furrow::host
