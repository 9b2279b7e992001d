// Thin: enumeration, opening, non-blocking reads, reconnection. Decoding is hal/hid's.
#include "hal/hidapi/hidapi.hpp"

#include <time.h>

#include <cstdio>
#include <cwchar>
#include <fstream>
#include <iterator>

#include <hidapi/hidapi.h>

#include "hal/hid/hid.hpp"

namespace furrow::hal::hidapi {
namespace {

int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

std::string narrow(const wchar_t* w) {
  std::string s;
  for (; w && *w; ++w) s += (*w >= 0x20 && *w < 0x7f) ? char(*w) : '?';
  return s;
}

bool read_descriptor(const std::string& hidraw_path, std::vector<uint8_t>& out) {
  std::ifstream f(sysfs_descriptor_path(hidraw_path), std::ios::binary);
  if (!f) return false;
  out.assign(std::istreambuf_iterator<char>(f), {});
  return !out.empty();
}

bool library_ready(std::string& error) {
  static const int rc = hid_init();
  if (rc != 0) error = "hidapi: hid_init failed";
  return rc == 0;
}

struct Found {
  Candidate c;
  std::vector<uint8_t> descriptor;
};

std::vector<Found> scan(uint16_t vendor, uint16_t product, std::string& error) {
  std::vector<Found> out;
  if (!library_ready(error)) return out;
  hid_device_info* list = hid_enumerate(vendor, product);
  for (hid_device_info* d = list; d; d = d->next) {
    // Without an id to look for, only digitizers (usage page 0x0D) are candidates.
    if (vendor == 0 && product == 0 && d->usage_page != hid::page_digitizer) continue;
    Found f;
    f.c.path = d->path ? d->path : "";
    f.c.vendor = d->vendor_id;
    f.c.product = d->product_id;
    f.c.name = narrow(d->manufacturer_string);
    const std::string product_name = narrow(d->product_string);
    f.c.name += (f.c.name.empty() ? "" : " ") + product_name;
    if (!read_descriptor(f.c.path, f.descriptor)) continue;
    hid::PenDecoder probe;
    std::string e;
    if (!probe.init(f.descriptor, f.c.name, e)) continue;
    out.push_back(std::move(f));
  }
  hid_free_enumeration(list);
  return out;
}

class HidapiSource final : public PenSource {
 public:
  HidapiSource(uint16_t vendor, uint16_t product) : vendor_(vendor), product_(product) {}
  ~HidapiSource() override {
    if (dev_) hid_close(dev_);
  }
  bool connect(std::string& error) {
    for (Found& f : scan(vendor_, product_, error)) {
      hid_device* d = hid_open_path(f.c.path.c_str());
      if (!d) {
        error = f.c.path + ": cannot open (permissions? a udev rule for the tablet gives the kiosk user access)";
        continue;
      }
      hid::PenDecoder dec;
      if (!dec.init(f.descriptor, f.c.name, error)) {
        hid_close(d);
        continue;
      }
      hid_set_nonblocking(d, 1);
      dev_ = d;
      decoder_ = dec;
      path_ = f.c.path;
      info_ = decoder_.info();
      state_ = SourceState::active;
      error_.clear();
      return true;
    }
    if (error.empty()) error = vendor_ || product_ ? "hidapi: no pen interface on the tablet asked for" : "hidapi: no HID digitizer with a pen found";
    return false;
  }
  const PenDeviceInfo& info() const override { return info_; }
  const std::string& error() const override { return error_; }
  SourceState read(std::vector<PenSample>& out, int64_t now_us) override {
    if (state_ == SourceState::disconnected) {
      if (now_us < next_retry_us_) return state_;
      next_retry_us_ = now_us + 1000000;
      std::string e;
      if (!connect(e)) return state_;
    }
    unsigned char buf[hid::max_report_bytes > 4096 ? 4096 : hid::max_report_bytes];
    for (int n = 0; n < 1024; ++n) {  // bounded: the display loop must get its turn
      const int got = hid_read(dev_, buf, sizeof buf);
      if (got == 0) break;
      if (got < 0) {
        PenSample s;
        if (decoder_.lost(monotonic_us(), s)) out.push_back(s);
        hid_close(dev_);
        dev_ = nullptr;
        state_ = SourceState::disconnected;
        error_ = path_ + ": tablet unplugged; waiting for it to come back";
        next_retry_us_ = now_us + 1000000;
        break;
      }
      PenSample s;
      if (decoder_.decode(std::span<const uint8_t>(buf, size_t(got)), monotonic_us(), s)) out.push_back(s);
    }
    return state_;
  }

 private:
  uint16_t vendor_, product_;
  hid_device* dev_ = nullptr;
  hid::PenDecoder decoder_;
  std::string path_;
  PenDeviceInfo info_;
  SourceState state_ = SourceState::failed;
  std::string error_;
  int64_t next_retry_us_ = 0;
};

}  // namespace

bool available() { return true; }

std::string sysfs_descriptor_path(const std::string& hidraw_path) {
  const size_t slash = hidraw_path.rfind('/');
  return "/sys/class/hidraw/" + hidraw_path.substr(slash == std::string::npos ? 0 : slash + 1) + "/device/report_descriptor";
}

std::vector<Candidate> find_tablets(uint16_t vendor, uint16_t product, std::string& error) {
  std::vector<Candidate> out;
  for (Found& f : scan(vendor, product, error)) out.push_back(f.c);
  return out;
}

std::unique_ptr<PenSource> open_source(uint16_t vendor, uint16_t product, std::string& error) {
  auto s = std::make_unique<HidapiSource>(vendor, product);
  if (!s->connect(error)) return nullptr;
  return s;
}

}  // namespace furrow::hal::hidapi
