// The firmware: draws the scene (scene.hpp) on a banded canvas, so RAM holds one band of 16
// rows rather than a frame, hashes the rows of each band as it is finished, and reports over
// semihosting: the frame's hash, the instructions each part took and the memory used.
#include "device/canvas/canvas.hpp"
#include "firmware/board.hpp"
#include "firmware/scene.hpp"
#include "firmware/startup.hpp"

using namespace furrow;
using namespace furrow::firmware;

namespace {

void report(const char* name, uint64_t value) {
  board::write(name);
  board::write(" ");
  board::write_number(value);
  board::write("\n");
}

uint64_t instructions(uint32_t from, uint32_t to) { return uint64_t(to - from) * board::instructions_per_tick; }

}  // namespace

bool furrow::firmware::run() {
  board::timer_start();
  const uint32_t t0 = board::ticks();
  // Every allocation of the run happens here: the band's buffers and the room for ink steps.
  Canvas canvas(scene_field(), scene_camera(scene_width, scene_height), scene_limits(scene_band_rows));
  freeze_heap();
  const uint32_t t1 = board::ticks();
  draw_scene(canvas);
  const uint32_t t2 = board::ticks();
  const int bands_before_frame = canvas.bands_rendered();
  const uint64_t hash = finish_frame(canvas);
  const uint32_t t3 = board::ticks();

  board::write("firmware-scene ");
  board::write_hex(hash);
  board::write("\n");
  report("width", uint64_t(canvas.width()));
  report("height", uint64_t(canvas.height()));
  report("band_rows", uint64_t(canvas.band_rows()));
  report("bands_rendered_for_strokes_and_motifs", uint64_t(bands_before_frame));
  report("bands_rendered_for_the_frame", uint64_t(canvas.bands_rendered() - bands_before_frame));
  report("ink_steps", uint64_t(canvas.ink_steps()));
  report("ink_steps_dropped", uint64_t(canvas.ink_steps_dropped()));
  // Instructions under QEMU's -icount shift=0 (else timer ticks times 40).
  report("instructions_setup", instructions(t0, t1));
  report("instructions_strokes_and_motifs", instructions(t1, t2));
  report("instructions_bands", instructions(t2, t3));
  report("instructions_frame", instructions(t0, t3));
  const MemoryUse m = memory_use();
  report("ram_bytes", m.ram);
  report("ram_static_bytes", m.data_bss);
  report("ram_heap_used_bytes", m.heap);
  report("ram_heap_room_bytes", m.heap_room);
  report("ram_stack_peak_bytes", m.stack);
  report("ram_stack_room_bytes", m.stack_room);
  return canvas.ink_steps_dropped() == 0;
}
