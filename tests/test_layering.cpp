// The include rules of docs/ARCHITECTURE.md, checked on the source tree: data flows one way
// (hal -> gesture -> core -> display), the core includes only the core and no header that
// reaches the operating system, and nothing below host/ includes host/.
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
}

namespace {

namespace fs = std::filesystem;

// Which top-level folders each module's sources may include (its own always). The harnesses
// (tests/, bench/, fuzz/) may include anything.
const std::map<std::string, std::set<std::string>> allowed = {
    {"device", {}},
    {"files", {}},
    {"calib", {"device"}},
    {"hal", {"calib", "files"}},
    {"gesture", {"hal", "calib", "device"}},
    {"scan", {"device", "files"}},
    {"tools", {"hal", "device", "files"}},
    {"host", {"device", "files", "hal", "calib", "gesture", "scan"}},
    {"firmware", {"device"}},
    {"portable", {"device", "firmware", "files", "hal", "calib", "gesture", "host"}},
};

// Standard headers that reach the operating system, a clock, threads or floating point: none of
// them belongs in the portable core. <algorithm> brings <cstdlib>'s inline float functions,
// which the 32-bit ARM compiler cannot build with the float ban (fixed.hpp has imin, imax and
// iclamp instead).
const std::set<std::string> not_in_core = {
    "cstdio", "stdio.h", "iostream", "fstream", "sstream", "thread", "mutex", "atomic", "chrono", "filesystem",
    "cmath", "math.h", "random", "unistd.h", "fcntl.h", "ctime", "time.h", "csignal", "signal.h", "cstdlib",
    "algorithm"};

struct Include {
  std::string file, target;
  bool quoted;
};

std::vector<Include> includes_of(const fs::path& file) {
  std::vector<Include> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    const size_t at = line.find("#include");
    if (at != 0) continue;
    const size_t open = line.find_first_of("\"<", at);
    if (open == std::string::npos) continue;
    const size_t close = line.find(line[open] == '"' ? '"' : '>', open + 1);
    if (close == std::string::npos) continue;
    out.push_back({file.string(), line.substr(open + 1, close - open - 1), line[open] == '"'});
  }
  return out;
}

std::vector<fs::path> sources_in(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".cpp" || ext == ".hpp" || ext == ".h" || ext == ".c")) files.push_back(e.path());
  }
  return files;
}

void modules_include_only_what_they_may(void**) {
  const fs::path root = FURROW_SOURCE_DIR;
  int checked = 0, problems = 0;
  for (const auto& [module, others] : allowed) {
    assert_true(fs::is_directory(root / module));
    for (const fs::path& file : sources_in(root / module)) {
      for (const Include& inc : includes_of(file)) {
        if (!inc.quoted) continue;
        ++checked;
        const std::string folder = inc.target.substr(0, inc.target.find('/'));
        if (folder == module || others.count(folder)) continue;
        print_error("%s includes \"%s\": %s may not include %s/\n", inc.file.c_str(), inc.target.c_str(), module.c_str(),
                    folder.c_str());
        ++problems;
      }
    }
  }
  assert_true(checked > 100);
  assert_int_equal(problems, 0);
}

void the_core_includes_nothing_of_the_os(void**) {
  int problems = 0, checked = 0;
  for (const fs::path& file : sources_in(fs::path(FURROW_SOURCE_DIR) / "device")) {
    for (const Include& inc : includes_of(file)) {
      if (inc.quoted) continue;
      ++checked;
      if (!not_in_core.count(inc.target) && inc.target.find("sys/") != 0) continue;
      print_error("%s includes <%s>: the core makes no OS calls\n", inc.file.c_str(), inc.target.c_str());
      ++problems;
    }
  }
  assert_true(checked > 10);
  assert_int_equal(problems, 0);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(modules_include_only_what_they_may),
      cmocka_unit_test(the_core_includes_nothing_of_the_os),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
