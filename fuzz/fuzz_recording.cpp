// libFuzzer: the .fpen reader on arbitrary text, whole and a line at a time from a file; both
// must agree on whether the text is a recording and on its samples.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "hal/replay/replay.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace furrow::hal;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Recording whole;
  std::string error;
  const bool ok = parse_recording(text, whole, error);
  static const std::string path = [] {
    char name[] = "/tmp/fuzz-recording-XXXXXX";
    const int fd = mkstemp(name);
    if (fd >= 0) close(fd);
    return std::string(name);
  }();
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  PenDeviceInfo info;
  uint64_t samples = 0;
  std::string streamed_error;
  const bool streamed = validate_recording_file(path, info, samples, streamed_error);
  if (streamed != ok || (ok && (samples != whole.samples.size() || !(info == whole.info)))) std::abort();
  return 0;
}
