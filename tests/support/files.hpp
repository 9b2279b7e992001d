// Temporary folders and whole-file reads and writes for the tests and benchmarks. Plain
// functions with no cmocka in them, so any test can include this before or after cmocka.
#pragma once

#include <dirent.h>
#include <errno.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace furrow_test {

// A new folder /tmp/furrow-TAG-XXXXXX. No test can go on without one, so failing to make it
// ends the test program (a failed test) with the reason.
inline std::string make_temp_dir(const char* tag) {
  std::string pattern = std::string("/tmp/furrow-") + tag + "-XXXXXX";
  if (!mkdtemp(pattern.data())) {
    std::fprintf(stderr, "cannot make a folder like %s: %s\n", pattern.c_str(), std::strerror(errno));
    std::exit(1);
  }
  return pattern;
}

// The names in a folder, without "." and "..".
inline std::vector<std::string> dir_entries(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d))
      if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) names.push_back(e->d_name);
    closedir(d);
  }
  return names;
}

// The paths of the files in a folder whose names end in `suffix`, sorted.
inline std::vector<std::string> files_with_suffix(const std::string& dir, const std::string& suffix) {
  std::vector<std::string> out;
  for (const std::string& n : dir_entries(dir))
    if (n.size() >= suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
      out.push_back(dir + "/" + n);
  std::sort(out.begin(), out.end());
  return out;
}

inline void remove_tree(const std::string& dir) {
  for (const std::string& n : dir_entries(dir)) {
    const std::string p = dir + "/" + n;
    struct stat st {};
    if (lstat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) remove_tree(p);
    else unlink(p.c_str());
  }
  rmdir(dir.c_str());
}

// One temporary folder for a whole CMocka group: make_group_dir is the group's setup (or called
// from it), remove_group_dir its teardown, and group_dir() the folder's path.
inline std::string& group_dir() {
  static std::string dir;
  return dir;
}
inline int make_group_dir(void**) {
  group_dir() = make_temp_dir(program_invocation_short_name);
  return 0;
}
inline int remove_group_dir(void**) {
  remove_tree(group_dir());
  return 0;
}

// A whole file; false when it cannot be opened.
inline bool read_file(const std::string& path, std::string& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  std::stringstream ss;
  ss << f.rdbuf();
  out = ss.str();
  return true;
}
// A whole file, or "" when it cannot be opened.
inline std::string read_file(const std::string& path) {
  std::string text;
  read_file(path, text);
  return text;
}
inline std::vector<uint8_t> read_bytes(const std::string& path) {
  const std::string s = read_file(path);
  return std::vector<uint8_t>(s.begin(), s.end());
}

inline void write_bytes(const std::string& path, const void* data, size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return;
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
}
inline void write_text(const std::string& path, const std::string& text) { write_bytes(path, text.data(), text.size()); }
inline void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  write_bytes(path, bytes.data(), bytes.size());
}

}  // namespace furrow_test
