#include "host/values.hpp"

#include <cstdio>

#include "host/commands.hpp"

namespace furrow::host {

namespace {

bool parse_int(std::string_view text, int& out) {
  if (text.empty() || text.size() > 6) return false;
  int v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  out = v;
  return true;
}

}  // namespace

std::string single_quoted(std::string_view text) {
  std::string q(1, '\'');
  q.append(text);
  q.push_back('\'');
  return q;
}

void usage_error(const std::string& message) { throw CommandError(message, 2); }

bool parse_decimal(std::string_view text, fx& out) {
  size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) negative = text[i++] == '-';
  int64_t mantissa = 0, scale = 1;
  int int_digits = 0, frac_digits = 0;
  while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
    if (++int_digits > 4) return false;
    mantissa = mantissa * 10 + (text[i++] - '0');
  }
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
      if (++frac_digits > 6) return false;
      mantissa = mantissa * 10 + (text[i++] - '0');
      scale *= 10;
    }
  }
  if (i != text.size() || int_digits + frac_digits == 0) return false;
  out = fx::ratio(negative ? -mantissa : mantissa, scale);
  return true;
}

fx parse_decimal_option(std::string_view text, std::string_view what) {
  fx v;
  if (!parse_decimal(text, v)) usage_error(std::string(what) + ": not a decimal number: " + single_quoted(text));
  return v;
}

Size parse_size(std::string_view text, std::string_view what) {
  const auto refuse = [&](const std::string& problem) { usage_error(std::string(what) + " " + single_quoted(text) + ": " + problem); };
  const size_t x = text.find_first_of("xX");
  Size s;
  if (x == std::string_view::npos || !parse_int(text.substr(0, x), s.width) || !parse_int(text.substr(x + 1), s.height))
    refuse("expected WIDTHxHEIGHT in pixels, e.g. 1280x800");
  if (s.width < min_side || s.height < min_side || s.width > max_side || s.height > max_side)
    refuse("each side must be " + std::to_string(min_side) + " to " + std::to_string(max_side) + " pixels");
  if (int64_t(s.width) * s.height > max_pixels) refuse("more than " + std::to_string(max_pixels) + " pixels");
  return s;
}

ViewAngles parse_view(std::string_view text, std::string_view what) {
  const auto refuse = [&](const std::string& problem) { usage_error(std::string(what) + " " + single_quoted(text) + ": " + problem); };
  const size_t comma = text.find(',');
  ViewAngles v;
  if (comma == std::string_view::npos || !parse_decimal(text.substr(0, comma), v.yaw) ||
      !parse_decimal(text.substr(comma + 1), v.pitch))
    refuse("expected YAW,PITCH in degrees, e.g. 30,20");
  if (fabs(v.yaw) > fx::from_int(max_abs_yaw)) refuse("yaw must be within +-" + std::to_string(max_abs_yaw) + " degrees");
  if (fabs(v.pitch) > fx::from_int(max_abs_pitch))
    refuse("pitch must be within +-" + std::to_string(max_abs_pitch) + " degrees");
  return v;
}

std::string format_size(Size size) { return std::to_string(size.width) + "x" + std::to_string(size.height); }

std::string format_decimal(fx v) {
  if (v == fx::from_int(v.to_int_floor())) return std::to_string(v.to_int_floor());
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", double(v));
  std::string s = text;
  while (s.back() == '0') s.pop_back();
  return s;
}

std::string format_view(ViewAngles view) { return format_decimal(view.yaw) + "," + format_decimal(view.pitch); }

uint32_t parse_color(std::string_view text, std::string_view what) {
  const std::string_view hex = !text.empty() && text[0] == '#' ? text.substr(1) : text;
  uint32_t rgb = 0;
  bool ok = hex.size() == 6;
  for (char c : hex) {
    const int d = (c >= '0' && c <= '9') ? c - '0' : (c >= 'a' && c <= 'f') ? c - 'a' + 10 : (c >= 'A' && c <= 'F') ? c - 'A' + 10 : -1;
    ok = ok && d >= 0;
    rgb = rgb * 16 + uint32_t(d < 0 ? 0 : d);
  }
  if (!ok) usage_error(std::string(what) + ": expected RRGGBB, got " + single_quoted(text));
  return 0xff000000u | rgb;
}

fx degrees_to_radians(fx degrees) { return degrees * fx_pi / 180; }

}  // namespace furrow::host
