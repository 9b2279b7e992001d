// Thin: enumeration, opening, non-blocking reads. Decoding and the reconnect loop are hal/hid's.
#include "hal/hidapi/hidapi.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <cwchar>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <hidapi/hidapi.h>

#include "hal/hid/hid.hpp"

namespace furrow::hal::hidapi {
namespace {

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
  int interface = -1;  // the USB interface number hidapi gives
  std::vector<uint8_t> descriptor;
  hid::TabletReports reports;
};

// The kernel driver bound to a hidraw node's HID device ("hid-generic", "uclogic", ...).
std::string driver_of(const std::string& hidraw_path) {
  const std::string descriptor = sysfs_descriptor_path(hidraw_path);
  std::error_code ec;
  const auto target = std::filesystem::read_symlink(descriptor.substr(0, descriptor.rfind('/')) + "/driver", ec);
  return ec ? std::string() : target.filename().string();
}

// A string descriptor's raw bytes again from hidapi's wide string (its UTF-16 code units).
bool indexed_string(const std::string& path, int index, std::vector<uint8_t>& out) {
  hid_device* dev = hid_open_path(path.c_str());
  if (!dev) return false;
  wchar_t w[128] = {};
  const bool ok = hid_get_indexed_string(dev, index, w, 127) == 0;
  hid_close(dev);
  if (!ok) return false;
  const size_t n = std::wcslen(w);
  out.assign({uint8_t(2 + 2 * n), 3});
  for (size_t i = 0; i < n; ++i) out.insert(out.end(), {uint8_t(uint32_t(w[i]) & 0xff), uint8_t((uint32_t(w[i]) >> 8) & 0xff)});
  return n > 0;
}

// The interface's reports: under the generic HID driver, through the first vendor mode the
// tablet answers (or a fixed template); under a vendor driver, as that driver shows them. Only
// `switching` tries the modes (reading their string descriptors switches the tablet).
bool tablet_reports(Found& f, const Options& options, bool switching, std::string& error) {
  const tablets::Tablet* known = options.tablets ? options.tablets->find(f.c.vendor, f.c.product) : nullptr;
  const bool generic = f.c.driver.empty() || f.c.driver == "hid-generic";
  const bool modes = known && !options.tablets->modes(*known).empty();
  f.c.mode = !generic          ? "as the kernel driver " + f.c.driver + " presents it"
             : !modes          ? "the tablet's own"
             : switching       ? "the tablet's own (no mode answered)"
                               : "modes " + tablets::describe_modes(*options.tablets, *known);
  if (modes && generic && switching) {
    tablets::ModeSearch how;
    how.read_string = [&](int index, std::vector<uint8_t>& out) { return indexed_string(f.c.path, index, out); };
    // Only the modes of this interface: a switch report goes out through it.
    how.interface = f.interface;
    how.write = [&](int, std::span<const uint8_t> report) {
      hid_device* dev = hid_open_path(f.c.path.c_str());
      const bool ok = dev && hid_write(dev, report.data(), report.size()) == int(report.size());
      if (dev) hid_close(dev);
      return ok;
    };
    tablets::ReadyMode ready;
    if (tablets::first_ready_mode(*options.tablets, *known, how, ready)) {
      f.c.mode = "vendor mode " + ready.mode->name;
      return hid::read_tablet_reports(f.descriptor, ready.descriptor, ready.rules, f.reports, error);
    }
  }
  return hid::read_tablet_reports(f.descriptor, {}, {}, f.reports, error);
}

std::vector<Found> scan(uint16_t vendor, uint16_t product, const Options& options, bool switching, std::string& error) {
  std::vector<Found> out;
  if (!library_ready(error)) return out;
  hid_device_info* list = hid_enumerate(vendor, product);
  for (hid_device_info* d = list; d; d = d->next) {
    // Without an id to look for, only digitizers (usage page 0x0D) and known tablets are candidates.
    const bool known = options.tablets && options.tablets->find(d->vendor_id, d->product_id);
    if (vendor == 0 && product == 0 && d->usage_page != hid::page_digitizer && !known) continue;
    Found f;
    f.c.path = d->path ? d->path : "";
    f.c.vendor = d->vendor_id;
    f.c.product = d->product_id;
    f.c.name = narrow(d->manufacturer_string);
    const std::string product_name = narrow(d->product_string);
    f.c.name += (f.c.name.empty() ? "" : " ") + product_name;
    f.c.driver = driver_of(f.c.path);
    f.interface = d->interface_number;
    std::string e;
    if (!read_descriptor(f.c.path, f.descriptor) || !tablet_reports(f, options, switching, e)) continue;
    // Listed without a pen of its own too when a mode would give it one.
    const bool modes = known && !options.tablets->modes(*options.tablets->find(f.c.vendor, f.c.product)).empty();
    if (f.reports.pens.empty() && (switching || !modes)) continue;
    out.push_back(std::move(f));
  }
  hid_free_enumeration(list);
  return out;
}

// hidapi finds the interface; the reports are read from the hidraw node itself (one report per
// read(), as hidapi's own hidraw backend reads them), because hidapi 0.13 gives no descriptor to
// poll() and the display loop should sleep until the pen has something.
class HidapiSource final : public hid::ReconnectingSource {
 public:
  HidapiSource(uint16_t vendor, uint16_t product, const Options& o) : vendor_(vendor), product_(product), options_(o) {}
  ~HidapiSource() override { close_device(); }
  int poll_fd() const override { return fd_; }

 protected:
  bool open_device(hid::PenDecoder& decoder, std::string& error) override {
    for (Found& f : scan(vendor_, product_, options_, true, error)) {
      const int fd = ::open(f.c.path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
      if (fd < 0) {
        error = f.c.path + ": cannot open (" + std::strerror(errno) +
                "; a udev rule for the tablet gives the kiosk user access)";
        continue;
      }
      if (!decoder.init(std::move(f.reports), f.c.name, error)) {
        ::close(fd);
        continue;
      }
      fd_ = fd;
      path_ = f.c.path;
      return true;
    }
    if (error.empty()) error = vendor_ || product_ ? "hidapi: no pen interface on the tablet asked for" : "hidapi: no HID digitizer with a pen found";
    return false;
  }

  bool read_reports(const ReportSink& sink) override {
    unsigned char buf[hid::max_report_bytes > 4096 ? 4096 : hid::max_report_bytes];
    for (int n = 0; n < 1024; ++n) {  // bounded: the display loop must get its turn
      const ssize_t got = ::read(fd_, buf, sizeof buf);
      if (got < 0 && errno == EINTR) continue;
      if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
      if (got <= 0) return false;  // ENODEV once unplugged
      sink(std::span<const uint8_t>(buf, size_t(got)), monotonic_us());
    }
    return true;
  }

  void close_device() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  std::string device_name() const override { return path_; }

 private:
  uint16_t vendor_, product_;
  Options options_;
  int fd_ = -1;
  std::string path_;
};

}  // namespace

bool available() { return true; }

std::string sysfs_descriptor_path(const std::string& hidraw_path) {
  const size_t slash = hidraw_path.rfind('/');
  return "/sys/class/hidraw/" + hidraw_path.substr(slash == std::string::npos ? 0 : slash + 1) + "/device/report_descriptor";
}

std::vector<Candidate> find_tablets(uint16_t vendor, uint16_t product, const Options& options, std::string& error) {
  std::vector<Candidate> out;
  for (Found& f : scan(vendor, product, options, false, error)) out.push_back(f.c);
  return out;
}

std::unique_ptr<PenSource> open_source(uint16_t vendor, uint16_t product, const Options& options, std::string& error) {
  auto s = std::make_unique<HidapiSource>(vendor, product, options);
  if (!s->connect(error)) return nullptr;
  return s;
}

}  // namespace furrow::hal::hidapi
