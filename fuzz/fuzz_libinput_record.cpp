// libFuzzer: the libinput-record importer on arbitrary text.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "hal/import/import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace furrow::hal::import;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Imported out;
  std::string error;
  (void)import_libinput_record(text, out, error);
  (void)detect_format(text);
  return 0;
}
