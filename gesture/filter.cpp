// The 1€ filter in fixed point: integer time from the samples, fx values and rates.
#include "gesture/gesture.hpp"

namespace furrow::gesture {
namespace {

constexpr int64_t us_per_s = 1000000;
constexpr int64_t fx_one = fx::one_raw;

fx millionths(int64_t v) { return fx::ratio(v, us_per_s); }

// Units per second from a change over dt_us, without passing through a rounded dt in seconds.
fx per_second(fx change, int64_t dt_us) { return fx::ratio(int64_t(change.raw) * us_per_s, dt_us * fx_one); }

}  // namespace

OneEuroParams OneEuroParams::from(const hal::OneEuroSetting& s) {
  return OneEuroParams{s.on, millionths(s.min_cutoff_e6), millionths(s.beta_e6), millionths(s.d_cutoff_e6)};
}

OneEuroParams default_position_filter() { return OneEuroParams{true, fx::from_int(1), fx::ratio(2, 5), fx::from_int(4)}; }
OneEuroParams default_pressure_filter() { return OneEuroParams{true, fx::from_int(5), fx::from_int(2), fx::from_int(4)}; }

fx smoothing_factor(fx cutoff_hz, int64_t dt_us) {
  if (cutoff_hz.raw <= 0 || dt_us <= 0) return fx{};
  // r = 2 pi fc dt; alpha = r / (1 + r). fc * dt in seconds first, exactly from the integers.
  const fx cycles = fx::ratio(int64_t(cutoff_hz.raw) * dt_us, us_per_s * fx_one);
  const fx r = cycles * fx_two_pi;
  return r / (r + fx::from_int(1));
}

GestureFilters GestureFilters::resolve(const hal::PenFilters& chosen) {
  GestureFilters f;
  if (chosen.position) f.position = OneEuroParams::from(*chosen.position);
  if (chosen.pressure) f.pressure = OneEuroParams::from(*chosen.pressure);
  return f;
}

OneEuroFilter::OneEuroFilter(const OneEuroParams& params, int channels, fx rate_scale)
    : params_(params), channels_(channels < 1 ? 1 : (channels > 2 ? 2 : channels)), rate_scale_(rate_scale) {}

void OneEuroFilter::filter(fx* v, int64_t t_us) {
  if (!params_.on) return;
  const int64_t dt = t_us - t_us_;
  if (!primed_ || dt > max_gap_us) {
    for (int i = 0; i < channels_; ++i) {
      value_[i] = v[i];
      rate_[i] = fx{};
    }
    primed_ = true;
    t_us_ = t_us;
    return;
  }
  // Two samples with one timestamp: the interval is taken as the last one seen.
  if (dt > 0) dt_us_ = dt;
  t_us_ = t_us;
  const fx alpha_rate = smoothing_factor(params_.d_cutoff, dt_us_);
  vec3 rate{};
  for (int i = 0; i < channels_; ++i) {
    const fx raw_rate = per_second((v[i] - value_[i]) * rate_scale_, dt_us_);
    rate_[i] += (raw_rate - rate_[i]) * alpha_rate;
  }
  rate.x = rate_[0];
  if (channels_ > 1) rate.y = rate_[1];
  const fx cutoff = params_.min_cutoff + params_.beta * length(rate);
  const fx alpha = smoothing_factor(cutoff, dt_us_);
  for (int i = 0; i < channels_; ++i) {
    value_[i] += (v[i] - value_[i]) * alpha;
    v[i] = value_[i];
  }
}

}  // namespace furrow::gesture
