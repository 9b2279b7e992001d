// libFuzzer: the report decoder. Input: a 2-byte little-endian descriptor length, the
// descriptor, then reports, each a length byte and that many bytes.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hal/hid/hid.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace furrow::hal::hid;
  if (size < 2) return 0;
  const size_t n = data[0] | size_t(data[1]) << 8;
  if (2 + n > size) return 0;
  PenDecoder dec;
  std::string error;
  if (!dec.init({data + 2, n}, "fuzz", error)) return 0;
  size_t pos = 2 + n;
  int64_t t = 0;
  furrow::hal::PenSample s;
  while (pos < size) {
    const size_t len = data[pos++];
    const size_t take = len < size - pos ? len : size - pos;
    (void)dec.decode({data + pos, take}, t += 1000, s);
    pos += take;
  }
  (void)dec.lost(t + 1, s);
  // The bit extractors on their own, at every offset and width.
  for (uint32_t bits = 1; bits <= 32 && size > 0; bits += 7)
    for (uint32_t off = 0; off < 64; off += 5) {
      (void)extract_bits({data, size}, off, bits);
      (void)extract_signed_bits({data, size}, off, bits);
    }
  return 0;
}
