// Running a program as a user would, for the command-line tests: standard input from /dev/null,
// standard output and error captured, environment changes on top of the test's own, and a hang
// ended after a time limit (two minutes unless given) instead of holding up the run; or started
// in the background, to be signalled and waited for.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/files.hpp"

extern char** environ;

namespace furrow_test {

struct RunResult {
  int status = -1;  // exit status, 128 + signal, or -1 when the program could not be started
  bool timed_out = false;
  std::string out, err;
};

// Environment changes for the child: a value sets, nullopt removes.
using EnvChanges = std::map<std::string, std::optional<std::string>>;

// The words of a command line written as one string, split at spaces (no quoting).
inline std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && line[i] == ' ') ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

inline std::vector<std::string> environment_with(const EnvChanges& env) {
  std::vector<std::string> out;
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    if (env.count(entry.substr(0, entry.find('='))) == 0) out.push_back(entry);
  }
  for (const auto& [name, value] : env)
    if (value) out.push_back(name + "=" + *value);
  return out;
}

// A program started and not yet waited for: its output goes to files in `dir`.
struct StartedProgram {
  pid_t pid = -1;
  std::string dir, name;
  std::string start_error;  // when it could not be started
};

// Starts argv[0] (a path) with the arguments after it, in the background.
inline StartedProgram start_program(std::vector<std::string> argv, const EnvChanges& env = {}) {
  StartedProgram p;
  p.name = argv[0];
  p.dir = make_temp_dir("run");
  const std::string out_path = p.dir + "/stdout", err_path = p.dir + "/stderr";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> args;
  for (std::string& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  std::vector<std::string> env_s = environment_with(env);
  std::vector<char*> envp;
  for (std::string& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);
  const int rc = posix_spawn(&p.pid, args[0], &actions, nullptr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    p.pid = -1;
    p.start_error = "cannot start " + argv[0] + ": " + std::strerror(rc);
  }
  return p;
}

// What a started program wrote so far to its standard output.
inline std::string output_so_far(const StartedProgram& p) { return read_file(p.dir + "/stdout"); }

// Sends `signal` (0: none) and waits for the program to end, killing it after `timeout_s`.
inline RunResult finish_program(StartedProgram& p, int signal = 0, int timeout_s = 120) {
  RunResult r;
  if (p.pid < 0) {
    r.err = p.start_error;
    remove_tree(p.dir);
    return r;
  }
  if (signal) kill(p.pid, signal);
  int wstatus = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  while (waitpid(p.pid, &wstatus, WNOHANG) != p.pid) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(p.pid, SIGKILL);
      waitpid(p.pid, &wstatus, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  p.pid = -1;
  r.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
  r.out = read_file(p.dir + "/stdout");
  r.err = read_file(p.dir + "/stderr");
  if (r.timed_out) r.err += p.name + ": did not finish in " + std::to_string(timeout_s) + " s\n";
  remove_tree(p.dir);
  return r;
}

// Runs argv[0] (a path) with the arguments after it.
inline RunResult run_program(std::vector<std::string> argv, const EnvChanges& env = {}, int timeout_s = 120) {
  StartedProgram p = start_program(std::move(argv), env);
  return finish_program(p, 0, timeout_s);
}

}  // namespace furrow_test
