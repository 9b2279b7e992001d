// Helpers shared by the importers (private to hal/import).
#pragma once

#include <charconv>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <span>
#include <vector>

#include "hal/evdev/evdev.hpp"
#include "hal/hid/hid.hpp"
#include "hal/tablets/tablets.hpp"

namespace furrow::hal::import::text {

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Splits on runs of spaces and tabs.
inline std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    const size_t start = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
  return out;
}

// Walks a text line by line, counting lines from 1.
class Lines {
 public:
  explicit Lines(std::string_view t) : text_(t) {}
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const size_t end = text_.find('\n', pos_);
    const size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = stop + 1;
    ++number_;
    return true;
  }
  int number() const { return number_; }
 private:
  std::string_view text_;
  size_t pos_ = 0;
  int number_ = 0;
};

template <typename T>
bool parse_int(std::string_view s, T& out, int base = 10) {
  if (s.empty()) return false;
  bool negative = false;
  if (s.front() == '+' || s.front() == '-') {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  if (base == 16 && s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) s.remove_prefix(2);
  if (s.empty()) return false;
  uint64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, base);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return false;
  if (negative) {
    if (v > uint64_t(INT64_MAX) + 1) return false;
    const int64_t n = v == uint64_t(INT64_MAX) + 1 ? INT64_MIN : -int64_t(v);
    if constexpr (std::is_signed_v<T>) {
      if (n < int64_t(std::numeric_limits<T>::min())) return false;
      out = T(n);
      return true;
    } else {
      if (v != 0) return false;
      out = 0;
      return true;
    }
  }
  if (v > uint64_t(std::numeric_limits<T>::max())) return false;
  out = T(v);
  return true;
}

// "SEC.FRACTION" (up to 9 fractional digits) to microseconds.
inline bool parse_time_us(std::string_view s, int64_t& out) {
  const size_t dot = s.find('.');
  std::string_view sec = s.substr(0, dot);
  std::string_view frac = dot == std::string_view::npos ? std::string_view{} : s.substr(dot + 1);
  int64_t whole = 0;
  if (!parse_int(sec, whole) || whole < 0 || whole > int64_t(1) << 40) return false;
  if (frac.size() > 9) return false;
  int64_t us = 0;
  int digits = 0;
  for (char c : frac) {
    if (c < '0' || c > '9') return false;
    if (digits < 6) us = us * 10 + (c - '0');
    ++digits;
  }
  for (int d = digits; d < 6; ++d) us *= 10;
  out = whole * 1000000 + us;
  return true;
}

}  // namespace furrow::hal::import::text

namespace furrow::hal::import {
struct Imported;
struct ImportOptions;
namespace detail {
// Runs evdev events through the tablet state machine (the same one the live backend uses).
// Quirks come from `tablets` when it knows the device.
bool run_evdev_frames(const evdev::DeviceDescription& d, std::span<const evdev::InputEvent> events, Imported& out,
                      std::string& error, const tablets::Database* tablets);
// The reports a recorded HID device sent: its descriptor's, through the first of a known tablet's
// modes that can be made ready (from the recorded string descriptors, else the tablet's facts)
// and whose reports the recording holds (`ids_seen`: first bytes of its reports). `note` says
// which mode, if any. False with `error` ("report descriptor: ...") when a descriptor is broken.
bool recorded_tablet_reports(std::span<const uint8_t> descriptor, uint16_t vendor, uint16_t product,
                             const std::vector<uint32_t>& ids_seen, const ImportOptions& options, hid::TabletReports& out,
                             std::string& note, std::string& error);
}  // namespace detail
}  // namespace furrow::hal::import
