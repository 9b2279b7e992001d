// The emulated board the firmware runs on: ARM's MPS2 with the AN500 FPGA image, a Cortex-M7
// (QEMU: -M mps2-an500). Only what the firmware uses: semihosting for its report and its exit
// status, and the CMSDK APB timer 0 as a clock.
#pragma once

#include <cstdint>

namespace furrow::board {

// Semihosting (ARM's debug channel, "bkpt 0xab"): QEMU prints the text on its standard output
// (-semihosting-config enable=on,target=native) and exit() ends QEMU with status 0 or 1.
void write(const char* text);
[[noreturn]] void exit(bool success);

// Timer 0 counts the 25 MHz peripheral clock. Under QEMU's -icount shift=0 every instruction
// takes 1 ns of the virtual clock, so one tick is exactly instructions_per_tick instructions.
inline constexpr uint32_t timer_hz = 25'000'000;
inline constexpr uint32_t instructions_per_tick = 1'000'000'000 / timer_hz;
void timer_start();
uint32_t ticks();  // since timer_start(), wrapping after 2^32 (171 s of board time)

// Text for the report without printf (newlib's pulls in kilobytes): "NAME VALUE" lines.
void write_number(uint64_t value);
void write_hex(uint64_t value);  // 16 lower-case digits

}  // namespace furrow::board
