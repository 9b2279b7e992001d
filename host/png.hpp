// PNG output for frames: 0xAARRGGBB pixels, row-major.
//
// The file is written to a temporary file beside `path`, flushed to disk and renamed over
// `path`, so a reader (or a crash) never sees a half-written picture and an error leaves
// nothing behind.
#pragma once

#include <cstdint>
#include <string>

namespace furrow::host {

// Opaque frames are stored as 8-bit RGB, others as 8-bit RGBA. On failure returns false and
// sets `error` to "PATH: problem".
bool write_png(const std::string& path, const uint32_t* pixels, int width, int height, std::string& error);

// Fails early, before any long work, when `path` could not be created: its folder is missing or
// not writable, or `path` names a folder. Returns false and sets `error` as write_png does.
bool check_output_path(const std::string& path, std::string& error);

}  // namespace furrow::host
