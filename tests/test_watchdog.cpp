// The kiosk under systemd's eye, without systemd: the test binds its own unix datagram socket,
// points NOTIFY_SOCKET at it and reads what the kiosk says. READY=1 comes once the first frame
// is on screen and before any ping; WATCHDOG=1 comes at half of WATCHDOG_USEC while the loop
// turns; STATUS= tells the strokes and the frame rate; a loop made to hang (the test-only
// --stall-after-turns) stops the pings.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <string>
#include <vector>

#include "tests/support/files.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

#include "tests/support/cli.hpp"

namespace {

using furrow_test::contains;

constexpr int watchdog_usec = 200'000;  // pings due every 100 ms

// A unix datagram socket the kiosk's sd_notify() writes to.
struct NotifySocket {
  int fd = -1;
  std::string path;
  NotifySocket() {
    // A socket of its own for each test: a kiosk left running by a failed test cannot talk into the next.
    static int sockets = 0;
    path = furrow_test::group_dir() + "/notify-" + std::to_string(++sockets);
    unlink(path.c_str());
    fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (fd < 0 || path.size() >= sizeof(addr.sun_path)) fail_msg("cannot make a socket at %s", path.c_str());
    std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
    if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) fail_msg("bind %s: %s", path.c_str(), strerror(errno));
  }
  ~NotifySocket() {
    close(fd);
    unlink(path.c_str());
  }
  // The next message, or "" when none came within `timeout_ms`.
  std::string receive(int timeout_ms) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return "";
    char buffer[4096];
    const ssize_t n = recv(fd, buffer, sizeof buffer, 0);
    return n > 0 ? std::string(buffer, size_t(n)) : "";
  }
};

using Clock = std::chrono::steady_clock;

int64_t ms_since(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t).count();
}

furrow_test::StartedProgram start_kiosk(const NotifySocket& s, const std::vector<std::string>& extra, bool watchdog = true) {
  std::vector<std::string> argv{furrow_test::furrow_binary, "kiosk", "--demo", "--model", "builtin:sphere", "--size", "160x120"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  furrow_test::EnvChanges env = furrow_test::headless;
  env["NOTIFY_SOCKET"] = s.path;
  env["WATCHDOG_PID"] = std::nullopt;
  if (watchdog) env["WATCHDOG_USEC"] = std::to_string(watchdog_usec);
  else env["WATCHDOG_USEC"] = std::nullopt;
  furrow_test::StartedProgram p = furrow_test::start_program(argv, env);
  if (p.pid < 0) fail_msg("%s", p.start_error.c_str());
  return p;
}

// Messages until one contains `wanted` (returned), failing after `timeout_ms`; pings before it
// are counted in `pings`.
std::string wait_for(NotifySocket& s, const std::string& wanted, int timeout_ms, int* pings = nullptr) {
  const Clock::time_point start = Clock::now();
  while (ms_since(start) < timeout_ms) {
    const std::string m = s.receive(50);
    if (contains(m, wanted)) return m;
    if (pings && contains(m, "WATCHDOG=1")) ++*pings;
  }
  fail_msg("no %s within %d ms", wanted.c_str(), timeout_ms);
  return "";
}

void expect_clean_stop(furrow_test::StartedProgram& p) {
  const furrow_test::RunResult r = furrow_test::finish_program(p, SIGTERM, 30);
  if (r.status != 0) fail_msg("kiosk ended with %d: %s", r.status, r.err.c_str());
}

void ready_first_then_pings_at_half_the_interval(void**) {
  NotifySocket s;
  furrow_test::StartedProgram p = start_kiosk(s, {});
  int early_pings = 0;
  wait_for(s, "READY=1", 60'000, &early_pings);
  assert_int_equal(early_pings, 0);
  // 3 s at one ping per 100 ms: about 30; the bounds allow for a loaded machine, not for a
  // kiosk that pings every turn (thousands) or never. A status comes every 2 s.
  int pings = 0;
  bool status_seen = false;
  const Clock::time_point start = Clock::now();
  while (ms_since(start) < 3000) {
    const std::string m = s.receive(20);
    if (contains(m, "WATCHDOG=1")) ++pings;
    if (contains(m, "STATUS=") && contains(m, " strokes today, ") && contains(m, " frames/s")) status_seen = true;
  }
  expect_clean_stop(p);
  if (pings < 12 || pings > 45) fail_msg("%d pings in 3 s, expected about 30", pings);
  assert_true(status_seen);
}

void a_stalled_loop_stops_the_pings(void**) {
  NotifySocket s;
  furrow_test::StartedProgram p = start_kiosk(s, {"--stall-after-turns", "40"});
  wait_for(s, "READY=1", 60'000);
  wait_for(s, "STATUS=stalled", 30'000);
  // Ten ping intervals of silence.
  int pings = 0;
  const Clock::time_point start = Clock::now();
  while (ms_since(start) < 1000)
    if (contains(s.receive(20), "WATCHDOG=1")) ++pings;
  expect_clean_stop(p);  // a quit signal still ends the test's stall
  assert_int_equal(pings, 0);
}

void without_a_watchdog_only_ready_and_status(void**) {
  NotifySocket s;
  furrow_test::StartedProgram p = start_kiosk(s, {}, false);
  wait_for(s, "READY=1", 60'000);
  int pings = 0;
  wait_for(s, "STATUS=", 5000, &pings);
  expect_clean_stop(p);
  assert_int_equal(pings, 0);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(ready_first_then_pings_at_half_the_interval),
      cmocka_unit_test(a_stalled_loop_stops_the_pings),
      cmocka_unit_test(without_a_watchdog_only_ready_and_status),
  };
  return cmocka_run_group_tests(tests, furrow_test::make_group_dir, furrow_test::remove_group_dir);
}
