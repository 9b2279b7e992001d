// PNG encoding of real frames, a row at a time: a 1920x1080 frame of the seashell with the demo
// drawn comes back from libpng pixel for pixel (as RGB, and as RGBA with its alpha varied), its
// compressed stream spread over several full IDAT chunks, the same bytes on every encoding; and
// the memory the encoder holds besides its output (rows, zlib's state, one chunk) is well under
// 1 MiB and the same for a frame 8 times as tall, which a whole-image scanline buffer is not.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "host/png.hpp"
#include "tests/support/demo_frame.hpp"
#include "tests/support/png_read.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::host;

// Every operator new of this program counts its bytes while `counting` is set: the bytes live
// and the most that were live at once. Each block carries its size in front of it.
namespace {
bool counting = false;
size_t live_bytes = 0, peak_bytes = 0;
constexpr size_t block_header = 16;  // keeps the blocks as aligned as malloc's

void* counted_alloc(size_t n) {
  auto* p = static_cast<unsigned char*>(std::malloc(n + block_header));
  if (!p) return nullptr;
  std::memcpy(p, &n, sizeof n);
  if (counting) {
    live_bytes += n;
    if (live_bytes > peak_bytes) peak_bytes = live_bytes;
  }
  return p + block_header;
}

void counted_free(void* q) {
  if (!q) return;
  auto* p = static_cast<unsigned char*>(q) - block_header;
  size_t n;
  std::memcpy(&n, p, sizeof n);
  if (counting) live_bytes -= std::min(n, live_bytes);
  std::free(p);
}
}  // namespace

void* operator new(size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n) { return ::operator new(n); }
void* operator new(size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void* operator new[](size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void operator delete(void* p) noexcept { counted_free(p); }
void operator delete[](void* p) noexcept { counted_free(p); }
void operator delete(void* p, size_t) noexcept { counted_free(p); }
void operator delete[](void* p, size_t) noexcept { counted_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { counted_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { counted_free(p); }

namespace {

const furrow_test::Frame& frame() {
  static const furrow_test::Frame f = furrow_test::demo_frame("builtin:seashell", true, {1920, 1080});
  return f;
}

std::vector<uint8_t> encode(const std::vector<uint32_t>& px, int w, int h, const PngSettings& settings = {}) {
  std::vector<uint8_t> bytes;
  std::string error;
  if (!encode_png(px.data(), w, h, bytes, "frame", error, settings)) fail_msg("encode: %s", error.c_str());
  return bytes;
}

uint32_t be32(const uint8_t* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }

// The file's chunks in order (type and data length), checking that they fill the file exactly.
std::vector<std::pair<std::string, size_t>> chunks(const std::vector<uint8_t>& png) {
  static const uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  assert_true(png.size() >= 8);
  assert_memory_equal(png.data(), signature, 8);
  std::vector<std::pair<std::string, size_t>> out;
  for (size_t at = 8; at < png.size();) {
    assert_true(at + 12 <= png.size());
    const size_t n = be32(&png[at]);
    assert_true(at + 12 + n <= png.size());
    out.emplace_back(std::string(reinterpret_cast<const char*>(&png[at + 4]), 4), n);
    at += 12 + n;
  }
  return out;
}

// libpng's decoding of `png`, checked to be a w x h picture.
furrow_test::DecodedPng decode(const std::vector<uint8_t>& png, int w, int h) {
  furrow_test::DecodedPng d = furrow_test::read_png_bytes(png, "frame");
  if (!d.error.empty()) fail_msg("%s", d.error.c_str());
  assert_int_equal(d.width, w);
  assert_int_equal(d.height, h);
  return d;
}

// `px` encoded at the defaults: decoded pixel for pixel, with alpha exactly when asked, its
// IDAT chunks all full but the last and more than one, and the same bytes a second time.
void expect_stream_round_trip(const std::vector<uint32_t>& px, int w, int h, bool want_alpha) {
  const std::vector<uint8_t> png = encode(px, w, h);
  const auto list = chunks(png);
  assert_true(list.size() >= 4);
  assert_string_equal(list.front().first.c_str(), "IHDR");
  assert_string_equal(list.back().first.c_str(), "IEND");
  size_t idats = 0;
  for (size_t i = 1; i + 1 < list.size(); ++i) {
    assert_string_equal(list[i].first.c_str(), "IDAT");
    if (i + 2 < list.size()) assert_int_equal(list[i].second, png_idat_bytes);
    assert_true(list[i].second > 0 && list[i].second <= png_idat_bytes);
    ++idats;
  }
  assert_true(idats >= 2);
  const furrow_test::DecodedPng back = decode(png, w, h);
  assert_int_equal(back.has_alpha, want_alpha);
  assert_memory_equal(back.argb.data(), px.data(), px.size() * 4);
  assert_true(encode(px, w, h) == png);
}

void real_frame_rgb(void**) {
  const furrow_test::Frame& f = frame();
  expect_stream_round_trip(f.pixels, f.width, f.height, false);
}

// The same frame made translucent, the alpha changing across it (from its own green channel and
// position), so that the fourth channel's bytes and filters are exercised on real content.
void real_frame_rgba(void**) {
  const furrow_test::Frame& f = frame();
  std::vector<uint32_t> px = f.pixels;
  for (size_t i = 0; i < px.size(); ++i) {
    const uint32_t a = ((px[i] >> 8) ^ uint32_t(i % size_t(f.width)) ^ uint32_t(i / size_t(f.width) * 3)) & 0xffu;
    px[i] = (px[i] & 0xffffffu) | a << 24;
  }
  expect_stream_round_trip(px, f.width, f.height, true);
}

// Every filter on the real frame, at a slower level and with run lengths only: decoded exactly.
void real_frame_every_setting(void**) {
  const furrow_test::Frame& f = frame();
  for (PngFilter filter : {PngFilter::none, PngFilter::sub, PngFilter::up, PngFilter::paeth, PngFilter::adaptive})
    for (const PngSettings s : {PngSettings{6, filter, PngStrategy::filtered}, PngSettings{1, filter, PngStrategy::rle}}) {
      const furrow_test::DecodedPng back = decode(encode(f.pixels, f.width, f.height, s), f.width, f.height);
      assert_false(back.has_alpha);
      assert_memory_equal(back.argb.data(), f.pixels.data(), f.pixels.size() * 4);
    }
}

// The most the encoder holds at once besides the file it returns (whose capacity is taken off),
// for a w x h picture and the given filter.
size_t working_bytes(const std::vector<uint32_t>& px, int w, int h, PngFilter filter) {
  std::vector<uint8_t> bytes;
  std::string error;
  live_bytes = peak_bytes = 0;
  counting = true;
  const bool ok = encode_png(px.data(), w, h, bytes, "frame", error, PngSettings{1, filter});
  counting = false;
  assert_true(ok);
  assert_true(peak_bytes >= bytes.capacity());
  return peak_bytes - bytes.capacity();
}

// A frame 8 times as tall (the real frame stacked 8 times, 1920x8640) needs exactly the working
// memory the frame needs, and that is well under 1 MiB: rows, one chunk and zlib's state.
void working_memory_does_not_grow_with_height(void**) {
  const furrow_test::Frame& f = frame();
  std::vector<uint32_t> tall;
  for (int i = 0; i < 8; ++i) tall.insert(tall.end(), f.pixels.begin(), f.pixels.end());
  for (PngFilter filter : {PngFilter::sub, PngFilter::adaptive}) {
    const size_t one = working_bytes(f.pixels, f.width, f.height, filter);
    const size_t eight = working_bytes(tall, f.width, 8 * f.height, filter);
    print_message("working memory, 1920x1080: %zu bytes; 1920x8640: %zu bytes\n", one, eight);
    assert_int_equal(one, eight);
    assert_true(one < size_t(512) * 1024);
    // At least one chunk and the rows: the count sees the encoder's buffers at all.
    assert_true(one > png_idat_bytes + 3 * size_t(f.width) * 3);
  }
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(real_frame_rgb),
      cmocka_unit_test(real_frame_rgba),
      cmocka_unit_test(real_frame_every_setting),
      cmocka_unit_test(working_memory_does_not_grow_with_height),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
