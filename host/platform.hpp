// The small platform pieces every long-running subcommand needs: a clean stop on SIGINT and
// SIGTERM, and the monotonic clock.
#pragma once

#include <cstdint>

namespace furrow::host {

// SIGINT / SIGTERM set a flag instead of killing the process, so loops can stop cleanly.
void install_quit_signal_handlers();
bool quit_requested();

// Microseconds on the monotonic clock.
int64_t monotonic_us();

}  // namespace furrow::host
