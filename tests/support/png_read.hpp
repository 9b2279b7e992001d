// PNG files read back with libpng's simplified API, as 0xAARRGGBB pixels (for the tests that
// check what was written or shown). Include before cmocka (it reports failures with fail_msg).
#pragma once

#include <png.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace furrow_test {

struct DecodedPng {
  int width = 0, height = 0;
  bool has_alpha = false;
  std::vector<uint32_t> argb;
  std::string error;  // empty when read
};

// The picture `image` was opened on (`begun` says whether that worked); `name` is for errors.
inline DecodedPng finish_png_read(png_image& image, bool begun, const std::string& name) {
  DecodedPng d;
  if (!begun) {
    d.error = name + ": " + image.message;
    return d;
  }
  d.width = int(image.width);
  d.height = int(image.height);
  d.has_alpha = (image.format & PNG_FORMAT_FLAG_ALPHA) != 0;
  image.format = PNG_FORMAT_RGBA;
  std::vector<uint8_t> rgba(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, rgba.data(), 0, nullptr)) {
    d.error = name + ": " + image.message;
    return d;
  }
  d.argb.reserve(rgba.size() / 4);
  for (size_t i = 0; i + 3 < rgba.size(); i += 4)
    d.argb.push_back(uint32_t(rgba[i + 3]) << 24 | uint32_t(rgba[i]) << 16 | uint32_t(rgba[i + 1]) << 8 | rgba[i + 2]);
  return d;
}

inline DecodedPng read_png(const std::string& path) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  return finish_png_read(image, png_image_begin_read_from_file(&image, path.c_str()) != 0, path);
}

// A PNG file's bytes in memory.
inline DecodedPng read_png_bytes(const std::vector<uint8_t>& bytes, const std::string& name = "memory") {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  return finish_png_read(image, png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()) != 0, name);
}

}  // namespace furrow_test
