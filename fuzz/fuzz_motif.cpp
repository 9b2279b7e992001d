// libFuzzer: the motif reader (polyline or L-system text) on arbitrary text, then what the
// painter asks of an accepted motif: its check at a few orders and its walk.
#include <cstddef>
#include <cstdint>
#include <string>

#include "host/commands.hpp"
#include "host/motif_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace furrow;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const host::Motif motif = host::parse_motif_text("fuzz", text);
    for (int order = 0; order <= 4; ++order) {
      try {
        host::check_motif_order(motif, order);
      } catch (const host::CommandError&) {
        continue;
      }
      if (motif.is_polyline()) break;
      LSystemWalker walker(motif.lsystem, order);
      TurtleCommand c;
      for (int n = 0; n < 100000 && walker.next(c); ++n) {
      }
    }
  } catch (const host::CommandError&) {
  }
  return 0;
}
