#include "host/png.hpp"

#include <fcntl.h>
#include <png.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

namespace furrow::host {

namespace {

std::string folder_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string system_error(const std::string& path, const char* what) {
  return path + ": " + what + ": " + std::strerror(errno);
}

}  // namespace

bool check_output_path(const std::string& path, std::string& error) {
  if (path.empty()) {
    error = "output path is empty";
    return false;
  }
  struct stat st {};
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    error = path + ": is a folder, not a file";
    return false;
  }
  const std::string folder = folder_of(path);
  if (stat(folder.c_str(), &st) != 0) {
    error = system_error(path, "cannot write into its folder");
    return false;
  }
  if (!S_ISDIR(st.st_mode)) {
    error = path + ": " + folder + " is not a folder";
    return false;
  }
  if (access(folder.c_str(), W_OK | X_OK) != 0) {
    error = system_error(path, "cannot write into its folder");
    return false;
  }
  return true;
}

bool write_png(const std::string& path, const uint32_t* pixels, int width, int height, std::string& error) {
  if (width <= 0 || height <= 0 || !pixels) {
    error = path + ": nothing to write (empty image)";
    return false;
  }
  const size_t count = size_t(width) * size_t(height);
  bool opaque = true;
  for (size_t i = 0; i < count && opaque; ++i) opaque = (pixels[i] >> 24) == 0xffu;
  const int channels = opaque ? 3 : 4;
  std::vector<uint8_t> bytes(count * size_t(channels));
  for (size_t i = 0; i < count; ++i) {
    const uint32_t p = pixels[i];
    uint8_t* o = &bytes[i * size_t(channels)];
    o[0] = uint8_t(p >> 16);
    o[1] = uint8_t(p >> 8);
    o[2] = uint8_t(p);
    if (!opaque) o[3] = uint8_t(p >> 24);
  }

  std::string tmp = path + ".tmp-XXXXXX";
  const int fd = mkstemp(tmp.data());
  if (fd < 0) {
    error = system_error(path, "cannot create");
    return false;
  }
  const mode_t mask = umask(0);
  umask(mask);
  fchmod(fd, 0666 & ~mask);

  std::FILE* file = fdopen(fd, "wb");
  if (!file) {
    error = system_error(path, "cannot create");
    close(fd);
    unlink(tmp.c_str());
    return false;
  }
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  image.width = png_uint_32(width);
  image.height = png_uint_32(height);
  image.format = opaque ? PNG_FORMAT_RGB : PNG_FORMAT_RGBA;
  const bool encoded = png_image_write_to_stdio(&image, file, 0, bytes.data(), 0, nullptr) != 0;
  const std::string encode_problem = encoded ? "" : image.message;
  png_image_free(&image);
  const bool flushed = encoded && std::fflush(file) == 0 && fsync(fileno(file)) == 0;
  const int flush_errno = errno;
  const bool closed = std::fclose(file) == 0;
  if (!encoded || !flushed || !closed) {
    errno = flush_errno;
    error = !encoded ? path + ": PNG encoding failed: " + encode_problem : system_error(path, "write failed");
    unlink(tmp.c_str());
    return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    error = system_error(path, "cannot replace");
    unlink(tmp.c_str());
    return false;
  }
  // Make the rename itself durable: a power cut right after must not bring back the old file.
  const int dir = open(folder_of(path).c_str(), O_RDONLY | O_DIRECTORY);
  if (dir >= 0) {
    fsync(dir);
    close(dir);
  }
  return true;
}

}  // namespace furrow::host
