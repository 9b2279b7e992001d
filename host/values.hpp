// Values given as text on the command line (and in settings): image sizes, views, decimals,
// colours. Each limit is defined here once.
//
// Nothing that reaches the core is parsed through floating point: decimals are converted to fx
// exactly (round to nearest), so the same text gives the same pixels on every machine.
// Malformed values throw CommandError with exit code 2, like a wrong flag.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "device/fixed/fixed.hpp"

namespace furrow::host {

struct Size {
  int width = 0, height = 0;
  friend bool operator==(const Size&, const Size&) = default;
};

struct ViewAngles {
  fx yaw, pitch;  // degrees
  friend bool operator==(const ViewAngles&, const ViewAngles&) = default;
};

inline constexpr Size default_size{1280, 800};
inline constexpr ViewAngles default_view{fx::from_int(30), fx::from_int(20)};

inline constexpr int min_side = 16;
inline constexpr int max_side = 8192;
inline constexpr int64_t max_pixels = int64_t(7680) * 4320;
inline constexpr int max_abs_pitch = 89;  // at +-90 the orbit camera has no up direction
inline constexpr int max_abs_yaw = 360;

// "WxH", both sides in [min_side, max_side], at most max_pixels. `what` names the option in
// errors ("--size").
Size parse_size(std::string_view text, std::string_view what = "--size");
// "YAW,PITCH" in degrees, decimals allowed ("-12.5,30").
ViewAngles parse_view(std::string_view text, std::string_view what = "--view");
std::string format_size(Size size);       // "1280x800"
std::string format_view(ViewAngles view);  // "30,20"
// A decimal number ("-12.25", "+3", "7.") to the nearest fx, at most 4 integer digits and 6
// decimals. Returns false on anything else.
bool parse_decimal(std::string_view text, fx& out);
// The same, as a usage error naming `what` when the text is not such a number.
fx parse_decimal_option(std::string_view text, std::string_view what);
// An fx as the shortest decimal that reads back to it within 1e-4 ("0.12", "-3").
std::string format_decimal(fx v);
fx degrees_to_radians(fx degrees);
// "RRGGBB" or "#RRGGBB" to an opaque 0xAARRGGBB.
uint32_t parse_color(std::string_view text, std::string_view what);

// 'text' in single quotes, for messages.
std::string single_quoted(std::string_view text);
// A malformed option value: thrown as a usage error (exit status 2).
[[noreturn]] void usage_error(const std::string& message);

}  // namespace furrow::host
