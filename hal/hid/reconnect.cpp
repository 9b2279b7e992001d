// The reconnect loop of the HID device backends (hidapi, libusb).
#include <time.h>

#include "hal/hid/hid.hpp"

namespace furrow::hal::hid {

int64_t ReconnectingSource::monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

bool ReconnectingSource::connect(std::string& error) {
  PenDecoder decoder;
  if (!open_device(decoder, error)) return false;
  decoder_ = std::move(decoder);
  info_ = decoder_.info();
  state_ = SourceState::active;
  error_.clear();
  return true;
}

SourceState ReconnectingSource::read(std::vector<PenSample>& out, int64_t now_us) {
  if (state_ == SourceState::disconnected) {
    if (now_us < next_retry_us_) return state_;
    next_retry_us_ = now_us + retry_us;
    std::string e;  // the message stays "unplugged; waiting"
    if (!connect(e)) return state_;
  }
  if (state_ != SourceState::active) return state_;
  const bool alive = read_reports([&](std::span<const uint8_t> report, int64_t t_us) {
    PenSample s;
    if (decoder_.decode(report, t_us, s)) out.push_back(s);
  });
  decoder_.take_pad_events(pad_);
  if (!alive) {
    PenSample s;
    if (decoder_.lost(monotonic_us(), s)) out.push_back(s);
    decoder_.take_pad_events(pad_);
    close_device();
    state_ = SourceState::disconnected;
    error_ = device_name() + ": tablet unplugged; waiting for it to come back";
    next_retry_us_ = now_us + retry_us;
  }
  return state_;
}

void ReconnectingSource::read_pad(std::vector<PadEvent>& out) {
  out.insert(out.end(), pad_.begin(), pad_.end());
  pad_.clear();
}

}  // namespace furrow::hal::hid
