// Writing a frame as PNG: the encoder furrow uses (host/png.hpp: rows filtered one at a time
// and streamed through zlib's deflate) side by side with libpng's simplified API at its defaults (what furrow used
// before), on 1920x1080 frames of the demo on the seashell and of the head. With --grid, the
// encoder at other levels, filters and strategies, and libpng's full API with other zlib levels, filters and
// strategies. Times are the thread's CPU time (steady on a shared machine) and wall time;
// sizes are the encoded bytes, against libpng's defaults.
//
//   build/bin/bench_png [--size WxH] [--repeat N] [--grid]
#include <png.h>
#include <zlib.h>

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "host/png.hpp"
#include "tests/support/demo_frame.hpp"

using namespace furrow;
using namespace furrow::host;

namespace {

double thread_cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) / 1e6;
}

using furrow_test::Frame;

// libpng's simplified API at its defaults, encoded once into a buffer of the largest size the
// image can take: what furrow wrote with before.
bool simplified(const Frame& f, std::vector<uint8_t>& out) {
  std::vector<uint8_t> rgb(size_t(f.width) * f.height * 3);
  for (size_t i = 0; i < f.pixels.size(); ++i) {
    rgb[i * 3] = uint8_t(f.pixels[i] >> 16);
    rgb[i * 3 + 1] = uint8_t(f.pixels[i] >> 8);
    rgb[i * 3 + 2] = uint8_t(f.pixels[i]);
  }
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  image.width = png_uint_32(f.width);
  image.height = png_uint_32(f.height);
  image.format = PNG_FORMAT_RGB;
  out.resize(PNG_IMAGE_PNG_SIZE_MAX(image));
  png_alloc_size_t size = out.size();
  const bool ok = png_image_write_to_memory(&image, out.data(), &size, 0, rgb.data(), 0, nullptr) != 0;
  png_image_free(&image);
  out.resize(size);
  return ok;
}

struct Variant {
  int level, filters, strategy;
};

void append(png_structp png, png_bytep data, size_t n) {
  auto* out = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}
void no_flush(png_structp) {}

// libpng's full API with the given zlib level, row filters and strategy.
bool full(const Frame& f, const Variant& v, std::vector<uint8_t>& out) {
  out.clear();
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &out, append, no_flush);
  png_set_IHDR(png, info, png_uint_32(f.width), png_uint_32(f.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, v.level);
  png_set_compression_strategy(png, v.strategy);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, v.filters);
  png_write_info(png, info);
  png_set_bgr(png);
  png_set_filler(png, 0, PNG_FILLER_AFTER);
  for (int y = 0; y < f.height; ++y)
    png_write_row(png, reinterpret_cast<png_const_bytep>(f.pixels.data() + size_t(y) * f.width));
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

double wall_ms() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) / 1e6;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <typename Encode>
void measure(const char* name, int repeat, size_t baseline, Encode encode) {
  std::vector<double> cpu, wall;
  std::vector<uint8_t> out;
  for (int r = 0; r < repeat; ++r) {
    const double c0 = thread_cpu_ms(), w0 = wall_ms();
    if (!encode(out)) {
      std::printf("%-48s failed\n", name);
      return;
    }
    cpu.push_back(thread_cpu_ms() - c0);
    wall.push_back(wall_ms() - w0);
  }
  std::printf("%-48s %8.1f ms %8.1f ms %10zu bytes %6.2fx\n", name, median(cpu), median(wall), out.size(),
              baseline ? double(out.size()) / double(baseline) : 1.0);
}

const char* png_filter_name(PngFilter f) {
  switch (f) {
    case PngFilter::none: return "none";
    case PngFilter::sub: return "sub";
    case PngFilter::up: return "up";
    case PngFilter::paeth: return "paeth";
    case PngFilter::adaptive: return "adaptive";
  }
  return "?";
}

const char* png_strategy_name(PngStrategy s) {
  switch (s) {
    case PngStrategy::standard: return "default";
    case PngStrategy::filtered: return "filtered";
    case PngStrategy::rle: return "rle";
  }
  return "?";
}

const char* filter_name(int f) {
  switch (f) {
    case PNG_FILTER_NONE: return "none";
    case PNG_FILTER_SUB: return "sub";
    case PNG_FILTER_UP: return "up";
    case PNG_FILTER_PAETH: return "paeth";
    case PNG_ALL_FILTERS: return "all";
  }
  return "?";
}

}  // namespace

int main(int argc, char** argv) {
  Size size{1920, 1080};
  int repeat = 5;
  bool grid = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--size" && i + 1 < argc) std::sscanf(argv[++i], "%dx%d", &size.width, &size.height);
    else if (a == "--repeat" && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--grid") grid = true;
    else {
      std::fprintf(stderr, "usage: bench_png [--size WxH] [--repeat N] [--grid]\n");
      return 2;
    }
  }
  const Frame frames[] = {furrow_test::demo_frame("builtin:seashell", true, size), furrow_test::demo_frame("builtin:head", false, size)};
  std::printf("PNG encoding of %dx%d frames, median of %d\n%-48s %11s %11s %16s %7s\n", size.width, size.height, repeat, "",
              "thread CPU", "wall", "size", "ratio");
  for (const Frame& f : frames) {
    std::printf("\n%s\n", f.name.c_str());
    std::vector<uint8_t> base;
    simplified(f, base);
    measure("libpng simplified API, defaults (before)", repeat, base.size(), [&](std::vector<uint8_t>& o) { return simplified(f, o); });
    measure("furrow encode_png (now)", repeat, base.size(), [&](std::vector<uint8_t>& o) {
      std::string e;
      return encode_png(f.pixels.data(), f.width, f.height, o, "bench", e);
    });
    if (!grid) continue;
    for (int level : {0, 1, 2, 3, 4, 6, 9})
      for (PngFilter filter : {PngFilter::none, PngFilter::sub, PngFilter::up, PngFilter::paeth, PngFilter::adaptive})
        for (PngStrategy strategy : {PngStrategy::standard, PngStrategy::filtered, PngStrategy::rle}) {
          char name[64];
          std::snprintf(name, sizeof name, "encode_png: zlib %d, filter %s, %s", level, png_filter_name(filter),
                        png_strategy_name(strategy));
          measure(name, repeat, base.size(), [&](std::vector<uint8_t>& o) {
            std::string e;
            return encode_png(f.pixels.data(), f.width, f.height, o, "bench", e, PngSettings{level, filter, strategy});
          });
        }
    for (int level : {1, 3, 6})
      for (int filters : {PNG_FILTER_NONE, PNG_FILTER_SUB, PNG_FILTER_PAETH, PNG_ALL_FILTERS})
        for (int strategy : {Z_DEFAULT_STRATEGY, Z_RLE}) {
          char name[64];
          std::snprintf(name, sizeof name, "libpng: zlib %d, filter %s, %s", level, filter_name(filters),
                        strategy == Z_RLE ? "rle" : "default");
          measure(name, repeat, base.size(), [&](std::vector<uint8_t>& o) { return full(f, Variant{level, filters, strategy}, o); });
        }
  }
  return 0;
}
