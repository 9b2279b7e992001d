#include "host/png.hpp"

#include <png.h>

#include <zlib.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

#include "files/files.hpp"

namespace furrow::host {

namespace {

bool opaque_frame(const uint32_t* pixels, size_t count) {
  for (size_t i = 0; i < count; ++i)
    if ((pixels[i] >> 24) != 0xffu) return false;
  return true;
}

// One row of the frame as PNG bytes (RGB or RGBA), unfiltered.
void raw_row(const uint32_t* row, int width, int channels, uint8_t* out) {
  for (int x = 0; x < width; ++x, out += channels) {
    const uint32_t p = row[x];
    out[0] = uint8_t(p >> 16);
    out[1] = uint8_t(p >> 8);
    out[2] = uint8_t(p);
    if (channels == 4) out[3] = uint8_t(p >> 24);
  }
}

uint8_t paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return uint8_t(pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
}

// One row filtered with `type` (0 none, 1 sub, 2 up, 4 paeth) from its raw bytes and the raw
// row above (zeros for the first row). One loop per type: the type is not decided per byte.
void filter_row(int type, const uint8_t* raw, const uint8_t* above, size_t n, int bpp, uint8_t* out) {
  const size_t b = size_t(bpp);  // the first pixel has nothing on its left: Sub keeps it, Paeth predicts `above`
  switch (type) {
    case 1:
      std::memcpy(out, raw, b);
      for (size_t i = b; i < n; ++i) out[i] = uint8_t(raw[i] - raw[i - b]);
      return;
    case 2:
      for (size_t i = 0; i < n; ++i) out[i] = uint8_t(raw[i] - above[i]);
      return;
    case 4:
      for (size_t i = 0; i < b; ++i) out[i] = uint8_t(raw[i] - above[i]);
      for (size_t i = b; i < n; ++i) out[i] = uint8_t(raw[i] - paeth(raw[i - b], above[i], above[i - b]));
      return;
    default: std::memcpy(out, raw, n);
  }
}

unsigned cost(const uint8_t* row, size_t n) {
  unsigned sum = 0;
  for (size_t i = 0; i < n; ++i) sum += unsigned(row[i] < 128 ? row[i] : 256 - row[i]);
  return sum;
}

// The frame's scanlines one at a time: the raw row and the raw row above, and the filtered
// scanline (filter byte first): three rows of memory, four with the adaptive filter's trial.
class Scanlines {
 public:
  Scanlines(const uint32_t* pixels, int width, int channels, PngFilter filter)
      : pixels_(pixels), width_(width), channels_(channels), n_(size_t(width) * size_t(channels)), filter_(filter),
        memory_(n_ * (filter == PngFilter::adaptive ? 4 : 3) + 1, 0) {}

  // Scanline `y` (called for y = 0, 1, ...), valid until the next call: 1 + width * channels bytes.
  const uint8_t* row(int y) {
    uint8_t* raw = memory_.data() + (y % 2) * n_;
    const uint8_t* above = memory_.data() + ((y + 1) % 2) * n_;  // zeros before the first row
    uint8_t* line = memory_.data() + 2 * n_;
    raw_row(pixels_ + size_t(y) * size_t(width_), width_, channels_, raw);
    line[0] = uint8_t(filter_ == PngFilter::none ? 0 : filter_ == PngFilter::sub ? 1 : filter_ == PngFilter::up ? 2 : 4);
    if (filter_ != PngFilter::adaptive) {
      filter_row(line[0], raw, above, n_, channels_, line + 1);
      return line;
    }
    uint8_t* trial = line + 1 + n_;
    std::memcpy(line + 1, raw, n_);
    unsigned least = cost(raw, n_);
    line[0] = 0;
    for (int t : {1, 2, 4}) {
      filter_row(t, raw, above, n_, channels_, trial);
      const unsigned c = cost(trial, n_);
      if (c < least) least = c, line[0] = uint8_t(t), std::memcpy(line + 1, trial, n_);
    }
    return line;
  }

 private:
  const uint32_t* pixels_;
  int width_, channels_;
  size_t n_;
  PngFilter filter_;
  std::vector<uint8_t> memory_;
};

void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  const uint8_t b[4] = {uint8_t(v >> 24), uint8_t(v >> 16), uint8_t(v >> 8), uint8_t(v)};
  out.insert(out.end(), b, b + 4);
}

void put_chunk(std::vector<uint8_t>& out, const char type[4], const uint8_t* data, size_t n) {
  put_u32(out, uint32_t(n));
  const size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data, data + n);
  put_u32(out, uint32_t(crc32(0, &out[start], uInt(n + 4))));
}

// zlib's state comes from operator new like the encoder's other buffers (so one count covers
// all of them), zeroed so that nothing but the input can reach the output.
voidpf zlib_alloc(voidpf, uInt items, uInt size) {
  void* p = ::operator new(size_t(items) * size, std::nothrow);
  if (p) std::memset(p, 0, size_t(items) * size);
  return p;
}
void zlib_free(voidpf, voidpf p) { ::operator delete(p); }

// A zlib stream whose output becomes IDAT chunks of png_idat_bytes as it fills.
class IdatStream {
 public:
  explicit IdatStream(std::vector<uint8_t>& out) : out_(out) {
    z_.zalloc = zlib_alloc;
    z_.zfree = zlib_free;
  }
  ~IdatStream() {
    if (open_) deflateEnd(&z_);
  }
  IdatStream(const IdatStream&) = delete;
  IdatStream& operator=(const IdatStream&) = delete;

  bool open(const PngSettings& s) {
    const int strategy = s.strategy == PngStrategy::rle ? Z_RLE : s.strategy == PngStrategy::filtered ? Z_FILTERED : Z_DEFAULT_STRATEGY;
    open_ = deflateInit2(&z_, s.level, Z_DEFLATED, 15, 8, strategy) == Z_OK;
    if (open_) chunk_.resize(png_idat_bytes);
    return open_;
  }
  // Room in the output for all the chunks `raw` bytes of scanlines can become, reserved and not
  // filled: only the pages written to become resident (frame-sized blocks are mapped on their
  // own), and nothing is copied as the file grows.
  void reserve(size_t raw) {
    const size_t stream = deflateBound(&z_, uLong(raw));
    out_.reserve(out_.size() + stream + (stream / png_idat_bytes + 1) * 12 + 12);  // + chunk framing, IEND
  }
  bool write(const uint8_t* data, size_t n) { return deflate_all(data, n, Z_NO_FLUSH) == Z_OK; }
  bool finish() {
    if (deflate_all(nullptr, 0, Z_FINISH) != Z_STREAM_END) return false;
    emit();
    return true;
  }

 private:
  int deflate_all(const uint8_t* data, size_t n, int flush) {
    z_.next_in = const_cast<Bytef*>(data);
    z_.avail_in = uInt(n);
    for (;;) {
      if (z_.avail_out == 0) emit();
      const int r = deflate(&z_, flush);
      if (r == Z_STREAM_END || (r != Z_OK && r != Z_BUF_ERROR)) return r;
      // Room left over: deflate has taken all the input (and, finishing, should have ended).
      if (z_.avail_out != 0) return flush == Z_NO_FLUSH && z_.avail_in == 0 ? Z_OK : Z_DATA_ERROR;
    }
  }
  // The bytes deflate wrote since the last chunk, as one IDAT chunk; the chunk buffer made free.
  void emit() {
    const size_t used = png_idat_bytes - (z_.next_out ? z_.avail_out : png_idat_bytes);
    if (used) put_chunk(out_, "IDAT", chunk_.data(), used);
    z_.next_out = chunk_.data();
    z_.avail_out = uInt(png_idat_bytes);
  }

  std::vector<uint8_t>& out_;
  z_stream z_{};
  std::vector<uint8_t> chunk_;
  bool open_ = false;
};

void put_header(std::vector<uint8_t>& out, int width, int height, bool opaque) {
  static constexpr uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  out.assign(signature, signature + 8);
  std::vector<uint8_t> header;
  put_u32(header, uint32_t(width));
  put_u32(header, uint32_t(height));
  const uint8_t depth_and_type[5] = {8, uint8_t(opaque ? 2 : 6), 0, 0, 0};  // 8 bits, RGB or RGBA, deflate, no interlace
  header.insert(header.end(), depth_and_type, depth_and_type + 5);
  put_chunk(out, "IHDR", header.data(), header.size());
}

}  // namespace

bool encode_png(const uint32_t* pixels, int width, int height, std::vector<uint8_t>& encoded, const std::string& path,
                std::string& error, const PngSettings& settings) {
  if (width <= 0 || height <= 0 || !pixels) {
    error = path + ": nothing to write (empty image)";
    return false;
  }
  const bool opaque = opaque_frame(pixels, size_t(width) * size_t(height));
  const int channels = opaque ? 3 : 4;
  const size_t stride = 1 + size_t(width) * size_t(channels);
  IdatStream idat(encoded);
  if (!idat.open(settings)) {
    error = path + ": PNG encoding failed: no compressor for level " + std::to_string(settings.level);
    return false;
  }
  put_header(encoded, width, height, opaque);
  idat.reserve(stride * size_t(height));
  Scanlines lines(pixels, width, channels, settings.filter);
  bool compressed = true;
  for (int y = 0; y < height && compressed; ++y) compressed = idat.write(lines.row(y), stride);
  if (!compressed || !idat.finish()) return error = path + ": PNG encoding failed: compression", false;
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
