// Reset and fault handling of the firmware (Cortex-M7): the vector table, the start-up that
// copies .data from flash and clears .bss, and a RAM heap for newlib's malloc that refuses to
// grow once the firmware has started (everything is allocated before drawing begins).
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

#include "firmware/board.hpp"
#include "firmware/startup.hpp"

extern "C" {
extern uint32_t __data_start[], __data_end[], __data_load[], __bss_start[], __bss_end[];
extern uint8_t __heap_start[], __heap_end[], __stack_bottom[], __stack_top[];
extern void (*__init_array_start[])(), (*__init_array_end[])();
}

namespace furrow::firmware {
namespace {

constexpr uint32_t stack_paint = 0x5a5aa5a5u;
uint8_t* heap_top = __heap_start;
bool heap_frozen = false;

[[noreturn]] void fail(const char* what) {
  board::write("firmware: ");
  board::write(what);
  board::write("\n");
  board::exit(false);
}

}  // namespace

void freeze_heap() { heap_frozen = true; }

MemoryUse memory_use() {
  MemoryUse m;
  m.ram = size_t(__stack_top - reinterpret_cast<uint8_t*>(__data_start));
  m.data_bss = size_t(reinterpret_cast<uint8_t*>(__bss_end) - reinterpret_cast<uint8_t*>(__data_start));
  m.heap = size_t(heap_top - __heap_start);
  m.heap_room = size_t(__heap_end - __heap_start);
  const uint32_t* w = reinterpret_cast<const uint32_t*>(__stack_bottom);
  while (reinterpret_cast<const uint8_t*>(w) < __stack_top && *w == stack_paint) ++w;
  m.stack = size_t(__stack_top - reinterpret_cast<const uint8_t*>(w));
  m.stack_room = size_t(__stack_top - __stack_bottom);
  return m;
}

}  // namespace furrow::firmware

using namespace furrow;

extern "C" {

// newlib's malloc grows its arena here.
void* _sbrk(ptrdiff_t increment) {
  if (firmware::heap_frozen) firmware::fail("the heap was asked to grow after start");
  if (increment > __heap_end - firmware::heap_top) {
    errno = ENOMEM;
    return reinterpret_cast<void*>(-1);
  }
  uint8_t* old = firmware::heap_top;
  firmware::heap_top += increment;
  return old;
}

// Static objects with destructors (the core's builtin models) register them at start (ARM's
// EABI names the call __aeabi_atexit); the firmware never exits that way (it ends by
// semihosting), so they are not kept.
void* __dso_handle = &__dso_handle;
int __aeabi_atexit(void*, void (*)(void*), void*) { return 0; }

[[noreturn]] void _exit(int status) { board::exit(status == 0); }
int _kill(int, int) {
  errno = EINVAL;
  return -1;
}
int _getpid() { return 1; }
[[noreturn]] void __cxa_pure_virtual() { firmware::fail("pure virtual call"); }

[[noreturn]] void fault_handler() { firmware::fail("fault (hard, memory, bus or usage)"); }
[[noreturn]] void unused_handler() { firmware::fail("unexpected interrupt"); }

[[noreturn]] void reset_handler() {
  for (uint32_t *d = __data_start, *s = __data_load; d < __data_end;) *d++ = *s++;
  for (uint32_t* b = __bss_start; b < __bss_end;) *b++ = 0;
  // Paint the stack below this frame, so memory_use() can find how deep it went.
  uint8_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (uint32_t* w = reinterpret_cast<uint32_t*>(__stack_bottom); reinterpret_cast<uint8_t*>(w) < sp - 64;) *w++ = firmware::stack_paint;
  for (auto f = __init_array_start; f < __init_array_end; ++f) (*f)();
  board::exit(firmware::run());
}

// The Cortex-M vector table: the initial stack pointer, then the handlers.
__attribute__((section(".vectors"), used)) const void* const vector_table[16] = {
    __stack_top,    reinterpret_cast<const void*>(reset_handler),
    reinterpret_cast<const void*>(unused_handler),  // NMI
    reinterpret_cast<const void*>(fault_handler),   // hard fault
    reinterpret_cast<const void*>(fault_handler),   // memory management
    reinterpret_cast<const void*>(fault_handler),   // bus fault
    reinterpret_cast<const void*>(fault_handler),   // usage fault
    nullptr, nullptr, nullptr, nullptr,
    reinterpret_cast<const void*>(unused_handler),  // SVCall
    reinterpret_cast<const void*>(unused_handler),  // debug monitor
    nullptr,
    reinterpret_cast<const void*>(unused_handler),  // PendSV
    reinterpret_cast<const void*>(unused_handler),  // SysTick
};

}  // extern "C"

// What std::vector calls where a hosted build would throw (libstdc++'s library is not linked:
// cmake/toolchains/cortex-m7.cmake): a report instead of an exception.
namespace std {
[[noreturn]] void __throw_length_error(const char*) { firmware::fail("container length error"); }
}  // namespace std

// The firmware's own operator new: newlib's malloc, and a report instead of an exception.
void* operator new(size_t size) {
  void* p = std::malloc(size ? size : 1);
  if (!p) firmware::fail("out of memory");
  return p;
}
void* operator new[](size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
