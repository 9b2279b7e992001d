// libFuzzer: the hid-recorder importer on arbitrary text, on its own and with the tablets files
// (FURROW_TABLETS_DIR) and recorded string descriptors, so a known tablet's vendor mode is tried.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "hal/import/import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace furrow::hal;
  using namespace furrow::hal::import;
  static const tablets::Database db = [] {
    tablets::Database d;
    std::string e;
    (void)d.load_directory(tablets::default_directory(), e);
    return d;
  }();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Imported out;
  std::string error;
  (void)import_hid_recorder(text, out, error);
  (void)detect_format(text);
  ImportOptions o;
  o.tablets = &db;
  o.string_descriptors = tablets::parse_string_descriptors(
      "S 64 12 03 00 7D 20 4E 03 00 FF 07 A0 0F 08 00 00 00 00 00\n"
      "S C8 12 03 70 C6 00 06 7C 00 FF 1F D8 13 03 0C 10 00 01 00\n");
  (void)import_hid_recorder(text, out, error, o);
  return 0;
}
