// The 1€ filter on real pen recordings: jitter (RMS second difference while hovering or moving
// slowly) and lag at drawing speed, side by side for the raw stream, the 1€ filter and a plain
// exponential filter tuned to the same jitter reduction (tests/support/pen_metrics.hpp says how).
//
//   build/bin/bench_gesture [--filter MIN,BETA[,DCUT]] [--grid]
//
// Recordings: shared/data/evemu/*.events and shared/data/digimend/*/pen_coords.hidrec. Each
// recording's filter is its tablet's (data/tablets, by the USB ids in the file), else the
// default; --filter replaces both. --grid prints, for a grid of parameters, the worst jitter
// reduction and the worst lag over all recordings (how the defaults were chosen). A figure needs
// at least min_measured_samples samples of its kind; with fewer it is printed as "-".
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/pen_metrics.hpp"
#include "hal/input/input.hpp"
#include "hal/process/process.hpp"
#include "hal/tablets/tablets.hpp"

using namespace furrow;
namespace fs = std::filesystem;

namespace {

// Fewer samples of a kind than this (slow ones for jitter, fast ones for lag) measure nothing:
// the figure is printed as "-" and left out of the grid's worst cases.
constexpr int min_measured_samples = 20;

struct Input {
  std::string name;
  hal::Recording recording;
  hal::PenFilters tablet;  // what its tablets file asks for
};

// The "I: bus vendor product" line evemu and hid-recorder files carry.
bool usb_ids(const std::string& path, uint16_t& vendor, uint16_t& product) {
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("I: ", 0) != 0) continue;
    std::istringstream in(line.substr(3));
    std::string bus, v, p;
    in >> bus >> v >> p;
    vendor = uint16_t(std::stoul(v, nullptr, 16));
    product = uint16_t(std::stoul(p, nullptr, 16));
    return true;
  }
  return false;
}

std::vector<Input> load_inputs(const hal::tablets::Database& db) {
  const std::string data = FURROW_SHARED_DATA;
  std::vector<std::string> paths;
  for (const auto& e : fs::directory_iterator(data + "/evemu"))
    if (e.path().extension() == ".events") paths.push_back(e.path().string());
  for (const auto& e : fs::directory_iterator(data + "/digimend"))
    if (fs::exists(e.path() / "pen_coords.hidrec")) paths.push_back((e.path() / "pen_coords.hidrec").string());
  std::sort(paths.begin(), paths.end());
  std::vector<Input> out;
  for (const std::string& p : paths) {
    Input in;
    std::string error;
    if (!hal::input::load_foreign_recording(p, in.recording, error)) {
      std::fprintf(stderr, "bench_gesture: skipped %s\n", error.c_str());
      continue;
    }
    const auto in_range = [](const hal::PenSample& s) { return s.in_proximity; };
    if (std::count_if(in.recording.samples.begin(), in.recording.samples.end(), in_range) < 50) {
      std::fprintf(stderr, "bench_gesture: skipped %s: fewer than 50 samples in proximity\n", p.c_str());
      continue;
    }
    const fs::path path(p);
    in.name = path.extension() == ".hidrec" ? path.parent_path().filename().string() : path.stem().string();
    uint16_t v = 0, pr = 0;
    if (usb_ids(p, v, pr))
      if (const hal::tablets::Tablet* t = db.find(v, pr)) in.tablet = t->quirks.filters;
    out.push_back(std::move(in));
  }
  return out;
}

gesture::GestureFilters position_only(const gesture::OneEuroParams& p) {
  gesture::GestureFilters f = gesture::GestureFilters::none();
  f.position = p;
  return f;
}

void print_table(const std::vector<Input>& inputs, const hal::OneEuroSetting* forced) {
  std::printf("%-34s %6s %6s %6s | %9s | %9s %6s %7s | %9s %7s %9s\n", "recording", "period", "slow", "fast",
              "raw jit", "1e jitter", "x less", "lag ms", "exp cut", "lag ms", "1e params");
  for (const Input& in : inputs) {
    hal::PenFilters chosen = in.tablet;
    if (forced) chosen.position = *forced;
    const gesture::GestureFilters filters = gesture::GestureFilters::resolve(chosen);
    const pen_metrics::Trace raw = pen_metrics::trace(in.recording, gesture::GestureFilters::none());
    const pen_metrics::Figures one = pen_metrics::compare(raw, pen_metrics::trace(in.recording, position_only(filters.position)));
    const gesture::OneEuroParams e = pen_metrics::same_reduction_exponential(in.recording, raw, one.reduction());
    const pen_metrics::Figures ex = pen_metrics::compare(raw, pen_metrics::trace(in.recording, position_only(e)));
    const bool jitter_measured = one.slow_samples >= min_measured_samples;
    const bool lag_measured = one.drawing_samples >= min_measured_samples;
    char jitter[64] = "         -          -      -", lag[16] = "      -", exp_lag[16] = "      -";
    if (jitter_measured) std::snprintf(jitter, sizeof jitter, "%7.4fmm | %7.4fmm %5.1fx", one.jitter_raw, one.jitter, one.reduction());
    else std::snprintf(jitter, sizeof jitter, "%7.4fmm | %9s %6s", one.jitter_raw, "-", "-");
    char exp_cut[16] = "        -";  // the exponential filter is matched to a measured reduction only
    if (jitter_measured) std::snprintf(exp_cut, sizeof exp_cut, "%7.2fHz", double(e.min_cutoff));
    if (lag_measured) std::snprintf(lag, sizeof lag, "%7.2f", one.lag_ms);
    if (lag_measured && jitter_measured) std::snprintf(exp_lag, sizeof exp_lag, "%7.2f", ex.lag_ms);
    std::printf("%-34s %5.1fms %6d %6d | %s %s | %s %s %4.2g,%.3g,%.3g%s\n", in.name.c_str(), one.period_ms,
                one.slow_samples, one.drawing_samples, jitter, lag, exp_cut, exp_lag,
                double(filters.position.min_cutoff), double(filters.position.beta), double(filters.position.d_cutoff),
                in.tablet.position && !forced ? " (tablets file)" : "");
  }
}

void print_grid(const std::vector<Input>& inputs) {
  std::vector<pen_metrics::Trace> raws;
  for (const Input& in : inputs) raws.push_back(pen_metrics::trace(in.recording, gesture::GestureFilters::none()));
  std::printf("%6s %6s %6s | %13s | %17s\n", "min", "beta", "dcut", "worst x less", "worst lag/period");
  for (double min_cut : {0.5, 1.0, 2.0, 4.0})
    for (double beta : {0.05, 0.1, 0.2, 0.4, 0.8})
      for (double dcut : {1.0, 4.0, 10.0}) {
        const gesture::OneEuroParams p{true, fx::from_floating(min_cut), fx::from_floating(beta), fx::from_floating(dcut)};
        double worst_reduction = 1e9, worst_lag = 0;
        for (size_t i = 0; i < inputs.size(); ++i) {
          const pen_metrics::Figures f = pen_metrics::compare(raws[i], pen_metrics::trace(inputs[i].recording, position_only(p)));
          if (f.slow_samples >= min_measured_samples) worst_reduction = std::min(worst_reduction, f.reduction());
          if (f.drawing_samples >= min_measured_samples && f.period_ms > 0) worst_lag = std::max(worst_lag, f.lag_ms / f.period_ms);
        }
        std::printf("%6.2f %6.2f %6.1f | %12.2fx | %16.2f\n", min_cut, beta, dcut, worst_reduction, worst_lag);
      }
}

}  // namespace

int main(int argc, char** argv) {
  hal::OneEuroSetting forced;
  bool have_forced = false, grid = false;
  for (int i = 1; i < argc; ++i) {
    std::string error;
    if (std::strcmp(argv[i], "--grid") == 0) {
      grid = true;
    } else if (std::strcmp(argv[i], "--filter") == 0 && i + 1 < argc) {
      if (!hal::process::parse_one_euro(argv[++i], forced, error)) {
        std::fprintf(stderr, "bench_gesture: --filter: %s\n", error.c_str());
        return 2;
      }
      have_forced = true;
    } else {
      std::fprintf(stderr, "usage: bench_gesture [--filter MIN,BETA[,DCUT]] [--grid]\n");
      return 2;
    }
  }
  hal::tablets::Database db;
  std::string error;
  if (!db.load_directory(std::string(FURROW_SOURCE_DIR) + "/data/tablets", error))
    std::fprintf(stderr, "bench_gesture: %s\n", error.c_str());
  const std::vector<Input> inputs = load_inputs(db);
  std::printf("slow: raw speed below %.0f mm/s; drawing speed: at least %.0f mm/s; positions in mm on the tablet\n",
              pen_metrics::slow_mm_s, pen_metrics::drawing_mm_s);
  if (grid) print_grid(inputs);
  else print_table(inputs, have_forced ? &forced : nullptr);
  return 0;
}
