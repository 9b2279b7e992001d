#include "host/platform.hpp"

#include <chrono>
#include <csignal>

namespace furrow::host {

namespace {
volatile std::sig_atomic_t quit_flag = 0;
void on_quit_signal(int) { quit_flag = 1; }
}  // namespace

void install_quit_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_quit_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool quit_requested() { return quit_flag != 0; }

int64_t monotonic_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace furrow::host
