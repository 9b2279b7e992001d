#include "firmware/board.hpp"

namespace furrow::board {
namespace {

constexpr int sys_write0 = 0x04;
constexpr int sys_exit = 0x18;
constexpr uint32_t exit_ok = 0x20026;     // ADP_Stopped_ApplicationExit
constexpr uint32_t exit_error = 0x20023;  // ADP_Stopped_RunTimeErrorUnknown

int semihost(int op, const void* arg) {
  int result;
  asm volatile("mov r0, %1\n\tmov r1, %2\n\tbkpt 0xab\n\tmov %0, r0"
               : "=r"(result)
               : "r"(op), "r"(arg)
               : "r0", "r1", "memory");
  return result;
}

// CMSDK APB timer 0 (MPS2 AN500): a 32-bit down-counter.
struct Timer {
  volatile uint32_t ctrl, value, reload, intstatus;
};
Timer& timer0() { return *reinterpret_cast<Timer*>(0x40000000u); }

}  // namespace

void write(const char* text) { semihost(sys_write0, text); }

void exit(bool success) {
  // On AArch32 the reason itself is the argument; QEMU exits 0 for an application exit, else 1.
  semihost(sys_exit, reinterpret_cast<const void*>(uintptr_t(success ? exit_ok : exit_error)));
  for (;;) {
  }
}

void timer_start() {
  Timer& t = timer0();
  t.ctrl = 0;
  t.reload = 0xffffffffu;
  t.value = 0xffffffffu;
  t.ctrl = 1;
}

uint32_t ticks() { return 0xffffffffu - timer0().value; }

void write_number(uint64_t value) {
  char text[21];
  int i = 20;
  text[i] = '\0';
  do {
    text[--i] = char('0' + value % 10);
    value /= 10;
  } while (value != 0);
  write(text + i);
}

void write_hex(uint64_t value) {
  char text[17];
  for (int i = 15; i >= 0; --i, value >>= 4) text[i] = "0123456789abcdef"[value & 15];
  text[16] = '\0';
  write(text);
}

}  // namespace furrow::board
