#include "host/calibration.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace furrow::host {
namespace {

struct Normalised {
  double u = 0, v = 0;
};

Normalised normalise(const calib::Area& a, int32_t x, int32_t y) {
  const double sx = double(a.x_max) - a.x_min, sy = double(a.y_max) - a.y_min;
  return {sx > 0 ? (double(x) - a.x_min) / sx : 0, sy > 0 ? (double(y) - a.y_min) / sy : 0};
}

// The least-squares fit of the used taps; false when they do not span the plane.
bool solve(const CalibrationScreen& screen, const std::vector<ScreenPoint>& targets, const std::vector<PenTap>& taps,
           std::array<double, 6>& m) {
  const Eigen::Index n = Eigen::Index(taps.size());
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd s(n), t(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const PenTap& tap = taps[size_t(i)];
    const Normalised p = normalise(screen.area, tap.x, tap.y);
    a.row(i) << p.u, p.v, 1.0;
    s(i) = targets[size_t(tap.target)].x / screen.width;
    t(i) = targets[size_t(tap.target)].y / screen.height;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 3) return false;
  const Eigen::Vector3d row0 = qr.solve(s), row1 = qr.solve(t);
  m = {row0(0), row0(1), row0(2), row1(0), row1(1), row1(2)};
  return true;
}

double distance_px(const ScreenPoint& a, const ScreenPoint& b) { return std::hypot(a.x - b.x, a.y - b.y); }

void measure(const CalibrationScreen& screen, const std::vector<ScreenPoint>& targets, const std::vector<PenTap>& taps,
             CalibrationFit& fit) {
  fit.residual_px.clear();
  double sum_px = 0, sum_mm = 0;
  const double mm_x = screen.width_mm / screen.width, mm_y = screen.height_mm / screen.height;
  for (const PenTap& tap : taps) {
    const ScreenPoint at = apply_calibration(fit.matrix, screen, tap.x, tap.y);
    const ScreenPoint& want = targets[size_t(tap.target)];
    const double px = distance_px(at, want);
    fit.residual_px.push_back(px);
    sum_px += px * px;
    sum_mm += std::pow((at.x - want.x) * mm_x, 2) + std::pow((at.y - want.y) * mm_y, 2);
  }
  fit.rms_px = std::sqrt(sum_px / double(taps.size()));
  fit.rms_mm = std::sqrt(sum_mm / double(taps.size()));
  fit.max_px = *std::max_element(fit.residual_px.begin(), fit.residual_px.end());
}

}  // namespace

std::vector<ScreenPoint> calibration_targets(int n, int width, int height) {
  static constexpr double spots[9][2] = {{0.1, 0.1}, {0.9, 0.1}, {0.9, 0.9}, {0.1, 0.9}, {0.5, 0.5},
                                         {0.5, 0.1}, {0.5, 0.9}, {0.1, 0.5}, {0.9, 0.5}};
  n = std::clamp(n, min_calibration_targets, max_calibration_targets);
  std::vector<ScreenPoint> out;
  for (int i = 0; i < n; ++i) out.push_back({std::round(spots[i][0] * width) + 0.5, std::round(spots[i][1] * height) + 0.5});
  return out;
}

ScreenPoint apply_calibration(const std::array<double, 6>& m, const CalibrationScreen& screen, int32_t x, int32_t y) {
  const Normalised p = normalise(screen.area, x, y);
  return {(m[0] * p.u + m[1] * p.v + m[2]) * screen.width, (m[3] * p.u + m[4] * p.v + m[5]) * screen.height};
}

CalibrationFit fit_calibration(const CalibrationScreen& screen, const std::vector<ScreenPoint>& targets,
                               const std::vector<PenTap>& taps) {
  CalibrationFit fit;
  if (taps.size() < 3 || !solve(screen, targets, taps, fit.matrix)) return fit;
  fit.ok = true;
  measure(screen, targets, taps, fit);
  if (fit.max_px <= calibration_outlier_px) return fit;
  // A mis-tap: the taps without which the others agree. An affine fit of few taps can bend to
  // one bad tap as well as to another (four corners and the centre cannot tell a corner from
  // the opposite one), so every such tap is asked again; with none, the worst.
  for (size_t i = 0; i < taps.size() && taps.size() > 3; ++i) {
    std::vector<PenTap> others = taps;
    others.erase(others.begin() + long(i));
    CalibrationFit without;
    if (!solve(screen, targets, others, without.matrix)) continue;
    measure(screen, targets, others, without);
    if (without.max_px <= calibration_outlier_px) fit.rejected.push_back(taps[i].target);
  }
  if (fit.rejected.empty()) {
    const size_t worst = size_t(std::max_element(fit.residual_px.begin(), fit.residual_px.end()) - fit.residual_px.begin());
    fit.rejected.push_back(taps[worst].target);
  }
  return fit;
}

bool run_calibration(const CalibrationScreen& screen, int targets, const std::function<bool(int, PenTap&)>& ask,
                     CalibrationFit& fit, std::string& error) {
  const std::vector<ScreenPoint> spots = calibration_targets(targets, screen.width, screen.height);
  std::vector<PenTap> taps(spots.size());
  std::vector<int> wanted;
  for (int i = 0; i < int(spots.size()); ++i) wanted.push_back(i);
  for (int round = 0; round <= calibration_rounds; ++round) {
    for (int target : wanted) {
      PenTap tap;
      if (!ask(target, tap)) return false;
      tap.target = target;
      taps[size_t(target)] = tap;
    }
    fit = fit_calibration(screen, spots, taps);
    if (!fit.ok) {
      error = "the taps lie on a line: tap each target where it is shown";
      return false;
    }
    if (fit.rejected.empty()) return true;
    wanted = fit.rejected;
  }
  error = "the taps on " + std::to_string(fit.rejected.size()) + " targets stay far from the others after " +
          std::to_string(calibration_rounds) + " retries";
  return false;
}

std::string matrix_text(const std::array<double, 6>& m) {
  std::string out;
  char buf[32];
  for (double v : m) {
    std::snprintf(buf, sizeof buf, "%s%.6f", out.empty() ? "" : " ", v);
    out += buf;
  }
  return out;
}

bool read_tap_session(const std::string& text, const std::string& name, TapSession& out, std::string& error) {
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool header = false, screen = false, area = false;
  out = {};
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    std::string word, extra;
    f >> word;
    bool good = true;
    if (!header) {
      int version = 0;
      good = word == "furrow-taps" && (f >> version) && version == 1;
      header = good;
    } else if (word == "screen") {
      good = (f >> out.screen.width >> out.screen.height >> out.screen.width_mm >> out.screen.height_mm) &&
             out.screen.width > 0 && out.screen.height > 0 && out.screen.width <= 32767 && out.screen.height <= 32767 &&
             out.screen.width_mm >= 0 && out.screen.height_mm >= 0;
      screen = good;
    } else if (word == "area") {
      calib::Area& a = out.screen.area;
      good = (f >> a.x_min >> a.y_min >> a.x_max >> a.y_max) && a.x_max > a.x_min && a.y_max > a.y_min;
      area = good;
    } else if (word == "targets") {
      good = (f >> out.targets) && out.targets >= min_calibration_targets && out.targets <= max_calibration_targets;
    } else if (word == "tap") {
      PenTap t;
      good = (f >> t.target >> t.x >> t.y) && t.target >= 0 && t.target < out.targets;
      if (good) out.taps.push_back(t);
    } else {
      good = false;
    }
    if (!good || (f >> extra)) {
      error = name + ":" + std::to_string(number) + ": not a line of a tap session: " + line.substr(0, 60);
      return false;
    }
  }
  if (!header || !screen || !area) {
    error = name + ": not a tap session (it needs the furrow-taps 1 header, a screen and an area line)";
    return false;
  }
  return true;
}

std::string tap_session_text(const TapSession& s) {
  std::ostringstream o;
  o << "furrow-taps 1\n"
    << "screen " << s.screen.width << ' ' << s.screen.height << ' ' << s.screen.width_mm << ' ' << s.screen.height_mm << '\n'
    << "area " << s.screen.area.x_min << ' ' << s.screen.area.y_min << ' ' << s.screen.area.x_max << ' '
    << s.screen.area.y_max << '\n'
    << "targets " << s.targets << '\n';
  for (const PenTap& t : s.taps) o << "tap " << t.target << ' ' << t.x << ' ' << t.y << '\n';
  return o.str();
}

bool replay_tap_session(const TapSession& session, const std::string& name, CalibrationFit& fit, std::string& error) {
  size_t next = 0;
  const auto ask = [&](int target, PenTap& tap) {
    if (next >= session.taps.size()) {
      error = name + ": the session ends before target " + std::to_string(target) + " was tapped";
      return false;
    }
    tap = session.taps[next++];
    if (tap.target != target) {
      error = name + ": tap " + std::to_string(next) + " is on target " + std::to_string(tap.target) +
              ", where target " + std::to_string(target) + " was asked";
      return false;
    }
    return true;
  };
  if (!run_calibration(session.screen, session.targets, ask, fit, error)) {
    if (error.rfind(name, 0) != 0) error = name + ": " + error;
    return false;
  }
  return true;
}

}  // namespace furrow::host
