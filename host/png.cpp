#include "host/png.hpp"

#include <png.h>

#include <cstring>
#include <vector>

#include "files/files.hpp"

namespace furrow::host {

bool encode_png(const uint32_t* pixels, int width, int height, std::vector<uint8_t>& encoded, const std::string& path,
                std::string& error) {
  if (width <= 0 || height <= 0 || !pixels) {
    error = path + ": nothing to write (empty image)";
    return false;
  }
  const size_t count = size_t(width) * size_t(height);
  bool opaque = true;
  for (size_t i = 0; i < count && opaque; ++i) opaque = (pixels[i] >> 24) == 0xffu;
  const int channels = opaque ? 3 : 4;
  std::vector<uint8_t> bytes(count * size_t(channels));
  for (size_t i = 0; i < count; ++i) {
    const uint32_t p = pixels[i];
    uint8_t* o = &bytes[i * size_t(channels)];
    o[0] = uint8_t(p >> 16);
    o[1] = uint8_t(p >> 8);
    o[2] = uint8_t(p);
    if (!opaque) o[3] = uint8_t(p >> 24);
  }

  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  image.width = png_uint_32(width);
  image.height = png_uint_32(height);
  image.format = opaque ? PNG_FORMAT_RGB : PNG_FORMAT_RGBA;
  // First the size, then the encoding into memory: the file then gets one write.
  png_alloc_size_t size = 0;
  encoded.clear();
  bool ok = png_image_write_to_memory(&image, nullptr, &size, 0, bytes.data(), 0, nullptr) != 0;
  if (ok) {
    encoded.resize(size);
    ok = png_image_write_to_memory(&image, encoded.data(), &size, 0, bytes.data(), 0, nullptr) != 0;
  }
  if (!ok) {
    error = path + ": PNG encoding failed: " + image.message;
    png_image_free(&image);
    return false;
  }
  png_image_free(&image);
  encoded.resize(size);
  return true;
}

bool write_png(const std::string& path, const uint32_t* pixels, int width, int height, std::string& error) {
  std::vector<uint8_t> encoded;
  return encode_png(pixels, width, height, encoded, path, error) &&
         files::write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(encoded.data()), encoded.size()),
                                      error);
}

}  // namespace furrow::host
