// furrow-png-diff: how far two pictures of the same size are apart, pixel by pixel.
//
//   furrow-png-diff A.png B.png [--diff OUT.png]
//
// Prints the pixels whose largest channel difference (R, G, B or A) is above one level and above
// zero, and the largest difference; --diff writes a picture of the differences (black where equal,
// brighter where farther apart, times 8). Used to state how much a change moved a picture
// (docs/PERFORMANCE.md, the golden re-pins). Exit 0 when both were read, 2 on a usage error, 1
// when a file cannot be read or the sizes differ.
#include <png.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

struct Picture {
  png_uint_32 width = 0, height = 0;
  std::vector<png_byte> rgba;
};

bool read_picture(const char* path, Picture& out) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path)) {
    std::fprintf(stderr, "furrow-png-diff: %s: %s\n", path, image.message);
    return false;
  }
  image.format = PNG_FORMAT_RGBA;
  out.width = image.width;
  out.height = image.height;
  out.rgba.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.rgba.data(), 0, nullptr)) {
    std::fprintf(stderr, "furrow-png-diff: %s: %s\n", path, image.message);
    png_image_free(&image);
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const char* paths[2] = {nullptr, nullptr};
  const char* diff_path = nullptr;
  int given = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--diff") == 0 && i + 1 < argc) diff_path = argv[++i];
    else if (given < 2 && argv[i][0] != '-') paths[given++] = argv[i];
    else given = 3;
  }
  if (given != 2) {
    std::fprintf(stderr, "usage: furrow-png-diff A.png B.png [--diff OUT.png]\n");
    return 2;
  }
  Picture a, b;
  if (!read_picture(paths[0], a) || !read_picture(paths[1], b)) return 1;
  if (a.width != b.width || a.height != b.height) {
    std::fprintf(stderr, "furrow-png-diff: %s is %ux%u, %s is %ux%u\n", paths[0], unsigned(a.width), unsigned(a.height),
                 paths[1], unsigned(b.width), unsigned(b.height));
    return 1;
  }
  const size_t pixels = size_t(a.width) * a.height;
  size_t over_one = 0, differing = 0;
  int largest = 0;
  std::vector<png_byte> diff(pixels * 3, 0);
  for (size_t i = 0; i < pixels; ++i) {
    int d = 0;
    for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(int(a.rgba[i * 4 + c]) - int(b.rgba[i * 4 + c])));
    differing += d > 0;
    over_one += d > 1;
    largest = std::max(largest, d);
    std::fill_n(&diff[i * 3], 3, png_byte(std::min(255, d * 8)));
  }
  std::printf("%ux%u: %zu pixels differ, %zu by more than one level (%.3f%%), largest difference %d\n",
              unsigned(a.width), unsigned(a.height), differing, over_one, 100.0 * double(over_one) / double(pixels),
              largest);
  if (diff_path) {
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    image.width = a.width;
    image.height = a.height;
    image.format = PNG_FORMAT_RGB;
    if (!png_image_write_to_file(&image, diff_path, 0, diff.data(), 0, nullptr)) {
      std::fprintf(stderr, "furrow-png-diff: %s: %s\n", diff_path, image.message);
      return 1;
    }
  }
  return 0;
}
