// The furrow program run by the command-line tests, and the checks they share. Uses cmocka's
// fail_msg: include it after <cmocka.h>.
#pragma once

#include <string>
#include <vector>

#include "tests/support/run.hpp"

namespace furrow_test {

inline const std::string furrow_binary = std::string(FURROW_BINARY_DIR) + "/bin/furrow";

// Headless by default: no test may need a display.
inline const EnvChanges headless{{"SDL_VIDEODRIVER", "dummy"}};

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Runs furrow with `args`; a hang (past `timeout_s`) or a program that cannot start fails the test.
inline RunResult run_furrow(const std::vector<std::string>& args, const EnvChanges& env = headless, int timeout_s = 120) {
  std::vector<std::string> argv{furrow_binary};
  argv.insert(argv.end(), args.begin(), args.end());
  const RunResult r = run_program(argv, env, timeout_s);
  if (r.status < 0 || r.timed_out) fail_msg("furrow %s: %s", args.empty() ? "" : args[0].c_str(), r.err.c_str());
  return r;
}

// A failure: non-zero status (`status` when given) and exactly one line "furrow: ..." on stderr
// naming `names`.
inline void expect_one_line_error(const RunResult& r, const std::string& names, int status = 0) {
  if (r.status == 0) fail_msg("expected failure, got status 0; stderr: %s", r.err.c_str());
  if (status && r.status != status) fail_msg("status %d, expected %d; stderr: %s", r.status, status, r.err.c_str());
  if (r.status >= 128) fail_msg("killed by signal %d; stderr: %s", r.status - 128, r.err.c_str());
  if (r.err.compare(0, 8, "furrow: ") != 0) fail_msg("stderr does not start with 'furrow: ': %s", r.err.c_str());
  if (r.err.empty() || r.err.back() != '\n' || r.err.find('\n') != r.err.size() - 1)
    fail_msg("stderr is not one line: [%s]", r.err.c_str());
  if (!names.empty() && !contains(r.err, names)) fail_msg("stderr does not name '%s': %s", names.c_str(), r.err.c_str());
}

// The 16 hex digits after "hash: ".
inline std::string hash_line(const std::string& out) {
  const size_t at = out.find("hash: ");
  if (at == std::string::npos || out.size() < at + 22) fail_msg("no hash in: %s", out.c_str());
  const std::string h = out.substr(at + 6, 16);
  for (char c : h)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) fail_msg("not a hash: %s", h.c_str());
  if (out[at + 22] != '\n') fail_msg("hash line has more: %s", out.c_str());
  return h;
}

}  // namespace furrow_test
