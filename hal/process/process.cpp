#include "hal/process/process.hpp"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <string>
#include <vector>

namespace furrow::hal::process {
namespace {

bool parse_double(std::string_view s, double& out) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out);
}

bool parse_list(std::string_view s, double* v, int n) {
  for (int i = 0; i < n; ++i) {
    const size_t comma = s.find(',');
    if ((comma == std::string_view::npos) != (i == n - 1)) return false;
    if (!parse_double(s.substr(0, comma), v[i])) return false;
    if (comma != std::string_view::npos) s.remove_prefix(comma + 1);
  }
  return true;
}

double bezier(double a, double b, double t) {
  const double u = 1 - t;
  return 3 * u * u * t * a + 3 * u * t * t * b + t * t * t;
}

calib::Rotation turn_half(calib::Rotation r) {
  switch (r) {
    case calib::Rotation::none: return calib::Rotation::half;
    case calib::Rotation::cw90: return calib::Rotation::ccw90;
    case calib::Rotation::half: return calib::Rotation::none;
    case calib::Rotation::ccw90: return calib::Rotation::cw90;
  }
  return r;
}

// A decimal ("12", "0.007", ".5") to millionths, exactly; at most 6 places and 9 integer digits.
bool parse_millionths(std::string_view s, int64_t& out) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  int64_t whole = 0, fraction = 0;
  int whole_digits = 0, places = 0;
  size_t i = 0;
  for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i, ++whole_digits) whole = whole * 10 + (s[i] - '0');
  if (i < s.size() && s[i] == '.') {
    for (++i; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i, ++places) {
      if (places == 6) return false;
      fraction = fraction * 10 + (s[i] - '0');
    }
  }
  if (i != s.size() || whole_digits + places == 0 || whole_digits > 9) return false;
  for (int p = places; p < 6; ++p) fraction *= 10;
  out = whole * 1000000 + fraction;
  return true;
}

class ProcessedSource final : public PenSource {
 public:
  ProcessedSource(std::unique_ptr<PenSource> inner, const ProcessOptions& o)
      : inner_(std::move(inner)), options_(o), processor_(inner_->info(), o), area_(inner_->info(), o.area) {}
  const PenDeviceInfo& info() const override { return area_.info(); }
  const std::string& error() const override { return inner_->error(); }
  int poll_fd() const override { return inner_->poll_fd(); }
  int64_t next_due_us() const override { return inner_->next_due_us(); }
  PenFilters filters() const override {
    PenFilters f = inner_->filters();
    f.merge(options_.filters);
    return f;
  }
  SourceState read(std::vector<PenSample>& out, int64_t now_us) override {
    raw_.clear();
    const SourceState st = inner_->read(raw_, now_us);
    // A backend that reconnected to another tablet has other ranges: start over.
    if (!(inner_->info() == info_)) {
      info_ = inner_->info();
      processor_ = PenProcessor(info_, options_);
      area_ = AreaMap(info_, options_.area);
    }
    const size_t first = out.size();
    for (const PenSample& s : raw_) processor_.feed(s, now_us, out);
    if (raw_.empty()) processor_.tick(now_us, out);
    for (size_t i = first; i < out.size(); ++i) out[i] = area_.apply(out[i]);
    return st;
  }

 private:
  std::unique_ptr<PenSource> inner_;
  ProcessOptions options_;
  PenDeviceInfo info_ = inner_->info();
  PenProcessor processor_;
  AreaMap area_;
  std::vector<PenSample> raw_;
};

}  // namespace

double PressureCurve::apply(double p) const {
  p = std::clamp(p, 0.0, 1.0);
  switch (kind) {
    case Kind::linear: return p;
    case Kind::gamma: return std::pow(p, gamma);
    case Kind::bezier: {
      // x(t) rises monotonically for control points inside the unit square: bisect for t.
      double lo = 0, hi = 1;
      for (int i = 0; i < 40; ++i) {
        const double mid = (lo + hi) / 2;
        (bezier(x1, x2, mid) < p ? lo : hi) = mid;
      }
      return std::clamp(bezier(y1, y2, (lo + hi) / 2), 0.0, 1.0);
    }
  }
  return p;
}

bool PressureCurve::parse(std::string_view text, PressureCurve& out, std::string& error) {
  out = PressureCurve{};
  if (text == "linear" || text.empty()) return true;
  if (text.substr(0, 6) == "gamma:") {
    double g = 0;
    if (!parse_double(text.substr(6), g) || g < 0.1 || g > 10)
      return error = "pressure curve '" + std::string(text) + "': gamma must be a number in 0.1..10", false;
    out.kind = Kind::gamma;
    out.gamma = g;
    return true;
  }
  if (text.substr(0, 7) == "bezier:") {
    double v[4];
    if (!parse_list(text.substr(7), v, 4) || std::any_of(v, v + 4, [](double d) { return d < 0 || d > 100; }))
      return error = "pressure curve '" + std::string(text) + "': bezier needs X1,Y1,X2,Y2 in 0..100", false;
    out.kind = Kind::bezier;
    out.x1 = v[0] / 100;
    out.y1 = v[1] / 100;
    out.x2 = v[2] / 100;
    out.y2 = v[3] / 100;
    return true;
  }
  // xf86-input-wacom's own spelling: four numbers separated by blanks.
  std::vector<std::string_view> words;
  for (size_t i = 0; i < text.size();) {
    const size_t start = text.find_first_not_of(" \t", i);
    if (start == std::string_view::npos) break;
    const size_t end = std::min(text.find_first_of(" \t", start), text.size());
    words.push_back(text.substr(start, end - start));
    i = end;
  }
  if (words.size() == 4 && text.find(':') == std::string_view::npos) {
    const std::string joined = "bezier:" + std::string(words[0]) + "," + std::string(words[1]) + "," +
                               std::string(words[2]) + "," + std::string(words[3]);
    std::string e;
    if (parse(joined, out, e)) return true;
    return error = "pressure curve '" + std::string(text) + "': expected four numbers X1 Y1 X2 Y2 in 0..100", false;
  }
  return error = "pressure curve '" + std::string(text) + "': expected linear, gamma:G, bezier:X1,Y1,X2,Y2 or X1 Y1 X2 Y2",
         false;
}

bool parse_one_euro(std::string_view text, OneEuroSetting& out, std::string& error) {
  const auto fail = [&] {
    error = "filter '" + std::string(text) +
            "': expected off or MIN_CUTOFF,BETA[,D_CUTOFF] (cutoffs in (0, 1000] Hz, beta in [0, 1000], up to 6 decimals)";
    return false;
  };
  if (text == "off") {
    out = OneEuroSetting{};
    return true;
  }
  int64_t v[3] = {0, 0, 1000000};
  int n = 0;
  for (size_t start = 0; start <= text.size() && n < 4; ++n) {
    const size_t comma = std::min(text.find(',', start), text.size());
    if (n == 3 || !parse_millionths(text.substr(start, comma - start), v[n])) return fail();
    start = comma + 1;
  }
  constexpr int64_t top = 1000 * int64_t(1000000);
  if (n < 2 || v[0] <= 0 || v[0] > top || v[1] > top || v[2] <= 0 || v[2] > top) return fail();
  out = OneEuroSetting{true, v[0], v[1], v[2]};
  return true;
}

PenProcessor::PenProcessor(const PenDeviceInfo& info, const ProcessOptions& options) : info_(info), options_(options) {
  has_pressure_ = info.pressure.max > info.pressure.min;
  if (has_pressure_) {
    const double range = double(info.pressure.max) - info.pressure.min;
    auto threshold = [&](double f) {
      if (f <= 0) return info.pressure.min;
      return std::max(info.pressure.min + 1, int32_t(std::lround(info.pressure.min + f * range)));
    };
    on_ = threshold(options.tip_on);
    off_ = std::min(threshold(options.tip_off), on_);
  }
}

int32_t PenProcessor::curve(int32_t raw) const {
  if (!has_pressure_ || options_.curve.kind == PressureCurve::Kind::linear) return raw;
  const double range = double(info_.pressure.max) - info_.pressure.min;
  const double p = options_.curve.apply((double(raw) - info_.pressure.min) / range);
  return int32_t(std::lround(info_.pressure.min + p * range));
}

void PenProcessor::feed(const PenSample& in, int64_t now_us, std::vector<PenSample>& out) {
  PenSample s = in;
  const bool thresholds = has_pressure_ && options_.tip_on > 0;
  if (!in.in_proximity || !in.tip_down) tip_ = false;
  else if (!thresholds) tip_ = true;
  else tip_ = in.pressure >= (tip_ ? off_ : on_);
  s.tip_down = tip_;
  s.pressure = curve(std::clamp(in.pressure, info_.pressure.min, std::max(info_.pressure.min, info_.pressure.max)));
  // Samples never go back in time, whatever the device's clock did.
  if (have_last_ && s.t_us < last_.t_us) s.t_us = last_.t_us;
  last_ = s;
  have_last_ = true;
  last_now_us_ = now_us;
  out.push_back(s);
}

void PenProcessor::tick(int64_t now_us, std::vector<PenSample>& out) {
  if (!have_last_) return;
  const int64_t silent = now_us - last_now_us_;
  const int64_t t = last_.t_us + std::max<int64_t>(silent, 0);
  if (last_.tip_down && options_.stuck_tip_timeout_us > 0 && silent >= options_.stuck_tip_timeout_us) {
    PenSample s = last_;
    s.tip_down = false;
    s.pressure = info_.pressure.min;
    s.t_us = t;
    tip_ = false;
    last_ = s;
    out.push_back(s);
  }
  if (last_.in_proximity && options_.proximity_timeout_us > 0 && silent >= options_.proximity_timeout_us) {
    PenSample s = last_;
    s.tip_down = false;
    s.in_proximity = false;
    s.tool = PenTool::none;
    s.buttons = 0;
    s.pressure = info_.pressure.min;
    s.t_us = t;
    tip_ = false;
    last_ = s;
    out.push_back(s);
  }
}

std::unique_ptr<PenSource> make_processed_source(std::unique_ptr<PenSource> inner, const ProcessOptions& options) {
  if (!inner) return nullptr;
  return std::make_unique<ProcessedSource>(std::move(inner), options);
}

bool ActiveArea::parse(std::string_view text, ActiveArea& out, std::string& error) {
  double v[4];
  if (!parse_list(text, v, 4) || std::any_of(v, v + 4, [](double d) { return d < 0 || d > 1; }) || v[2] <= v[0] ||
      v[3] <= v[1])
    return error = "active area '" + std::string(text) + "': expected LEFT,TOP,RIGHT,BOTTOM fractions with left < right, top < bottom",
           false;
  out.left = v[0];
  out.top = v[1];
  out.right = v[2];
  out.bottom = v[3];
  return true;
}

bool ActiveArea::parse_rotation(std::string_view text, calib::Rotation& out, std::string& error) {
  if (text == "0") out = calib::Rotation::none;
  else if (text == "90") out = calib::Rotation::cw90;
  else if (text == "180") out = calib::Rotation::half;
  else if (text == "270") out = calib::Rotation::ccw90;
  else return error = "rotation '" + std::string(text) + "': expected 0, 90, 180 or 270 (degrees clockwise)", false;
  return true;
}

AreaMap::AreaMap(const PenDeviceInfo& device, const ActiveArea& area)
    : area_(tablet_area(device, area)),
      rotation_(effective_rotation(area)),
      identity_(area.whole_tablet_unturned()),
      pressure_min_(device.pressure.min),
      info_(device) {
  if (identity_) return;
  const AxisRange x{area_.x_min, area_.x_max, device.x.resolution};
  const AxisRange y{area_.y_min, area_.y_max, device.y.resolution};
  const auto neg = [](int32_t v) { return v == INT32_MIN ? INT32_MAX : -v; };
  const auto negated = [&](const AxisRange& r) { return AxisRange{neg(r.max), neg(r.min), r.resolution}; };
  switch (rotation_) {
    case calib::Rotation::none: info_.x = x; info_.y = y; break;
    case calib::Rotation::cw90:
      info_.x = y; info_.y = x;
      info_.tilt_x = negated(device.tilt_y); info_.tilt_y = device.tilt_x;
      break;
    case calib::Rotation::half:
      info_.x = x; info_.y = y;
      info_.tilt_x = negated(device.tilt_x); info_.tilt_y = negated(device.tilt_y);
      break;
    case calib::Rotation::ccw90:
      info_.x = y; info_.y = x;
      info_.tilt_x = device.tilt_y; info_.tilt_y = negated(device.tilt_x);
      break;
  }
}

PenSample AreaMap::apply(const PenSample& in) const {
  if (identity_) return in;
  PenSample s = in;
  const int32_t x = std::clamp(in.x, area_.x_min, area_.x_max);
  const int32_t y = std::clamp(in.y, area_.y_min, area_.y_max);
  if (x != in.x || y != in.y) {
    s.tip_down = false;
    s.pressure = pressure_min_;
  }
  // Mirroring about the area's centre: min + max - v stays inside the area, in int64 on the way.
  const auto mirror = [](int32_t v, int32_t lo, int32_t hi) { return int32_t(int64_t(lo) + hi - v); };
  const auto neg = [](int32_t v) { return v == INT32_MIN ? INT32_MAX : -v; };
  switch (rotation_) {
    case calib::Rotation::none: s.x = x; s.y = y; break;
    case calib::Rotation::cw90:
      s.x = mirror(y, area_.y_min, area_.y_max); s.y = x;
      s.tilt_x = neg(in.tilt_y); s.tilt_y = in.tilt_x;
      break;
    case calib::Rotation::half:
      s.x = mirror(x, area_.x_min, area_.x_max); s.y = mirror(y, area_.y_min, area_.y_max);
      s.tilt_x = neg(in.tilt_x); s.tilt_y = neg(in.tilt_y);
      break;
    case calib::Rotation::ccw90:
      s.x = y; s.y = mirror(x, area_.x_min, area_.x_max);
      s.tilt_x = in.tilt_y; s.tilt_y = neg(in.tilt_x);
      break;
  }
  return s;
}

calib::Area tablet_area(const PenDeviceInfo& info, const ActiveArea& a) {
  auto at = [](const AxisRange& r, double f) {
    return int32_t(std::lround(double(r.min) + f * (double(r.max) - r.min)));
  };
  // Left-handed: the tablet is turned round, so the area the visitor sees at the top left is
  // the device's bottom right.
  double l = a.left, t = a.top, r = a.right, b = a.bottom;
  if (a.left_handed) {
    l = 1 - a.right;
    r = 1 - a.left;
    t = 1 - a.bottom;
    b = 1 - a.top;
  }
  calib::Area out;
  out.x_min = at(info.x, l);
  out.x_max = at(info.x, r);
  out.y_min = at(info.y, t);
  out.y_max = at(info.y, b);
  return out;
}

calib::Rotation effective_rotation(const ActiveArea& a) { return a.left_handed ? turn_half(a.rotation) : a.rotation; }

}  // namespace furrow::hal::process
