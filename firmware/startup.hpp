// What the start-up code (startup.cpp) tells the firmware about its memory.
#pragma once

#include <cstddef>

namespace furrow::firmware {

// The firmware itself (main.cpp), called by the reset handler once memory is set up; true when
// the run succeeded (the board's exit status).
bool run();

// From now on the heap may not grow: a later allocation stops the firmware with a report.
void freeze_heap();

struct MemoryUse {
  size_t ram;         // all of it: data, bss, heap and stack (the linker script's RAM region)
  size_t data_bss;    // static data
  size_t heap;        // allocated from the heap (newlib's arena, all of it at start)
  size_t heap_room;   // the heap's size
  size_t stack;       // the deepest the stack went so far
  size_t stack_room;  // the stack's size
};
MemoryUse memory_use();

}  // namespace furrow::firmware
