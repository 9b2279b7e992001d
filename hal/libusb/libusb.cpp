// Thin: device lookup, interface claim, descriptor fetch, mode switch, async interrupt reads.
#include "hal/libusb/libusb.hpp"

#include <poll.h>
#include <sys/epoll.h>
#include <sys/time.h>

#include <cerrno>
#include <algorithm>
#include <deque>
#include <map>

#include <libusb.h>

#include "hal/hid/hid.hpp"

namespace furrow::hal::libusb {
namespace {

// Control transfers go to a device that is there; they finish in milliseconds, and this bounds
// the rare slow one (they run only while connecting).
constexpr unsigned control_timeout_ms = 250;

// libusb may watch several descriptors (device nodes, an event fd, a timer fd) and add or drop
// them as devices open and close; one epoll set follows them, so the display loop can poll() a
// single descriptor for the pen.
int& poll_set() {
  static int fd = epoll_create1(EPOLL_CLOEXEC);
  return fd;
}

void watch(int fd, short events, void*) {
  epoll_event ev{};
  ev.events = ((events & POLLIN) ? uint32_t(EPOLLIN) : 0u) | ((events & POLLOUT) ? uint32_t(EPOLLOUT) : 0u);
  ev.data.fd = fd;
  if (epoll_ctl(poll_set(), EPOLL_CTL_ADD, fd, &ev) != 0 && errno == EEXIST) epoll_ctl(poll_set(), EPOLL_CTL_MOD, fd, &ev);
}

void unwatch(int fd, void*) { epoll_ctl(poll_set(), EPOLL_CTL_DEL, fd, nullptr); }

libusb_context* context(std::string& error) {
  static libusb_context* ctx = [] {
    libusb_context* c = nullptr;
    if (libusb_init(&c) != 0) return static_cast<libusb_context*>(nullptr);
    if (poll_set() >= 0) {
      if (const libusb_pollfd** fds = libusb_get_pollfds(c)) {
        for (const libusb_pollfd** p = fds; *p; ++p) watch((*p)->fd, (*p)->events, nullptr);
        libusb_free_pollfds(fds);
      }
      libusb_set_pollfd_notifiers(c, watch, unwatch, nullptr);
    }
    return c;
  }();
  if (!ctx) error = "libusb: libusb_init failed";
  return ctx;
}

std::string usb_id(uint16_t v, uint16_t p) {
  char b[16];
  std::snprintf(b, sizeof b, "%04x:%04x", v, p);
  return b;
}

class LibusbSource final : public hid::ReconnectingSource {
 public:
  LibusbSource(uint16_t vendor, uint16_t product, const Options& o) : vendor_(vendor), product_(product), options_(o) {}
  ~LibusbSource() override { close_device(); }
  int poll_fd() const override { return handle_ ? poll_set() : -1; }

 protected:
  bool open_device(hid::PenDecoder& decoder, std::string& error) override {
    libusb_context* ctx = context(error);
    if (!ctx) return false;
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(ctx, &list);
    if (n < 0) return error = "libusb: cannot list USB devices", false;
    bool ok = false;
    for (ssize_t i = 0; i < n && !ok; ++i) {
      libusb_device_descriptor dd{};
      if (libusb_get_device_descriptor(list[i], &dd) != 0) continue;
      const bool wanted = (vendor_ || product_) ? (dd.idVendor == vendor_ && dd.idProduct == product_)
                                                : (options_.tablets && options_.tablets->find(dd.idVendor, dd.idProduct));
      if (wanted) ok = try_device(list[i], dd, decoder, error);
    }
    libusb_free_device_list(list, 1);
    if (!ok && error.empty())
      error = vendor_ || product_ ? "libusb: no USB device " + usb_id(vendor_, product_)
                                  : "libusb: no known tablet on USB (give libusb:VID:PID)";
    return ok;
  }

  bool read_reports(const ReportSink& sink) override {
    std::string e;
    if (libusb_context* ctx = context(e)) {
      timeval zero{0, 0};
      libusb_handle_events_timeout_completed(ctx, &zero, nullptr);
    }
    while (!reports_.empty()) {
      sink(reports_.front().second, reports_.front().first);
      reports_.pop_front();
    }
    return !gone_;
  }

  std::string device_name() const override { return "libusb " + usb_id(vendor_, product_); }

 private:
  bool try_device(libusb_device* dev, const libusb_device_descriptor& dd, hid::PenDecoder& decoder, std::string& error) {
    libusb_config_descriptor* cfg = nullptr;
    if (libusb_get_active_config_descriptor(dev, &cfg) != 0) return error = "libusb: no active configuration", false;
    libusb_device_handle* h = nullptr;
    if (const int rc = libusb_open(dev, &h); rc != 0) {
      libusb_free_config_descriptor(cfg);
      return error = "libusb " + usb_id(dd.idVendor, dd.idProduct) + ": cannot open (" + libusb_error_name(rc) + ")", false;
    }
    const tablets::Tablet* known = options_.tablets ? options_.tablets->find(dd.idVendor, dd.idProduct) : nullptr;
    const std::string name = known ? known->name : "USB tablet " + usb_id(dd.idVendor, dd.idProduct);
    const tablets::ReadyMode mode = switch_mode(h, known);
    // The mode's interface first: its reports are the ones the template describes.
    std::vector<int> order;
    for (int i = 0; i < cfg->bNumInterfaces; ++i) order.push_back(i);
    if (mode.mode && mode.mode->interface >= 0)
      std::stable_partition(order.begin(), order.end(), [&](int i) {
        return cfg->interface[i].num_altsetting > 0 && cfg->interface[i].altsetting[0].bInterfaceNumber == mode.mode->interface;
      });
    bool ok = false;
    for (int i : order) {
      if (ok || cfg->interface[i].num_altsetting < 1) continue;
      const libusb_interface_descriptor& alt = cfg->interface[i].altsetting[0];
      if (alt.bInterfaceClass != LIBUSB_CLASS_HID) continue;
      const libusb_endpoint_descriptor* in = nullptr;
      for (int e = 0; e < alt.bNumEndpoints; ++e) {
        const libusb_endpoint_descriptor& ep = alt.endpoint[e];
        if ((ep.bEndpointAddress & LIBUSB_ENDPOINT_IN) && (ep.bmAttributes & 3) == LIBUSB_TRANSFER_TYPE_INTERRUPT) in = &ep;
      }
      const bool mode_here = mode.mode && (mode.mode->interface < 0 || mode.mode->interface == alt.bInterfaceNumber);
      if (in) ok = try_interface(h, dd, alt, *in, mode_here ? &mode : nullptr, name, decoder, error);
    }
    libusb_free_config_descriptor(cfg);
    if (!ok) libusb_close(h);
    return ok;
  }

  // The first of the tablet's modes it answers to (reading its string descriptor is the switch);
  // none (mode.mode null) when it answers to none or is not known.
  tablets::ReadyMode switch_mode(libusb_device_handle* h, const tablets::Tablet* known) {
    tablets::ReadyMode ready;
    if (!known) return ready;
    const tablets::StringReader read = [h](int index, std::vector<uint8_t>& out) {
      unsigned char sd[256];
      const int n = libusb_get_string_descriptor(h, uint8_t(index), 0x0409, sd, sizeof sd);
      if (n <= 0) return false;
      out.assign(sd, sd + n);
      return true;
    };
    tablets::ModeSearch how;
    how.read_string = read;
    how.write = [&](int endpoint, std::span<const uint8_t> report) { return send(h, endpoint, report); };
    tablets::first_ready_mode(*options_.tablets, *known, how, ready);
    return ready;
  }

  // A mode's switch report to interrupt OUT `endpoint`, through the interface that has it (claimed
  // for the transfer, taken from a kernel driver only when allowed).
  bool send(libusb_device_handle* h, int endpoint, std::span<const uint8_t> report) {
    libusb_config_descriptor* cfg = nullptr;
    if (libusb_get_active_config_descriptor(libusb_get_device(h), &cfg) != 0) return false;
    int iface = -1;
    for (int i = 0; i < cfg->bNumInterfaces && iface < 0; ++i)
      for (int a = 0; a < cfg->interface[i].num_altsetting && iface < 0; ++a)
        for (int e = 0; e < cfg->interface[i].altsetting[a].bNumEndpoints; ++e)
          if (cfg->interface[i].altsetting[a].endpoint[e].bEndpointAddress == endpoint)
            iface = cfg->interface[i].altsetting[a].bInterfaceNumber;
    libusb_free_config_descriptor(cfg);
    if (iface < 0) return false;
    const bool driver = libusb_kernel_driver_active(h, iface) == 1;
    if (driver && (!options_.detach_kernel_driver || libusb_detach_kernel_driver(h, iface) != 0)) return false;
    std::vector<uint8_t> data(report.begin(), report.end());
    int sent = 0;
    const bool ok = libusb_claim_interface(h, iface) == 0 &&
                    libusb_interrupt_transfer(h, uint8_t(endpoint), data.data(), int(data.size()), &sent, control_timeout_ms) == 0 &&
                    sent == int(data.size());
    libusb_release_interface(h, iface);
    if (driver) libusb_attach_kernel_driver(h, iface);
    return ok;
  }

  bool try_interface(libusb_device_handle* h, const libusb_device_descriptor& dd, const libusb_interface_descriptor& alt,
                     const libusb_endpoint_descriptor& in, const tablets::ReadyMode* mode, const std::string& name,
                     hid::PenDecoder& dec, std::string& error) {
    const int iface = alt.bInterfaceNumber;
    bool detached = false;
    if (libusb_kernel_driver_active(h, iface) == 1) {
      if (!options_.detach_kernel_driver)
        return error = "libusb " + usb_id(dd.idVendor, dd.idProduct) +
                       ": a kernel driver has the tablet (use evdev or hidapi, or ask libusb to detach it)",
               false;
      if (libusb_detach_kernel_driver(h, iface) != 0) return error = "libusb: cannot detach the kernel driver", false;
      detached = true;
    }
    auto undo = [&] {
      if (detached) libusb_attach_kernel_driver(h, iface);
    };
    if (const int rc = libusb_claim_interface(h, iface); rc != 0) {
      undo();
      return error = std::string("libusb: cannot claim the HID interface (") + libusb_error_name(rc) + ")", false;
    }
    uint16_t length = report_descriptor_length(std::span<const uint8_t>(alt.extra, size_t(std::max(alt.extra_length, 0))));
    if (length == 0) length = 4096;
    std::vector<uint8_t> rdesc(length);
    const int got = libusb_control_transfer(h, uint8_t(int(LIBUSB_ENDPOINT_IN) | int(LIBUSB_RECIPIENT_INTERFACE)), LIBUSB_REQUEST_GET_DESCRIPTOR,
                                            uint16_t(LIBUSB_DT_REPORT << 8), uint16_t(iface), rdesc.data(), length,
                                            control_timeout_ms);
    if (got <= 0) {
      libusb_release_interface(h, iface);
      undo();
      return error = "libusb: GET_DESCRIPTOR (report) failed", false;
    }
    rdesc.resize(size_t(got));
    // In a vendor mode the template describes the reports the interface's own descriptor does not.
    hid::TabletReports reports;
    const std::span<const uint8_t> switched = mode ? std::span<const uint8_t>(mode->descriptor) : std::span<const uint8_t>{};
    const bool decodes = hid::read_tablet_reports(rdesc, switched, mode ? mode->rules : std::vector<hid::ReportRule>{}, reports, error) &&
                         (!reports.pens.empty() || (error = "the report descriptor has no pen field", false)) &&
                         dec.init(std::move(reports), name, error);
    if (!decodes) {
      libusb_release_interface(h, iface);
      undo();
      return false;
    }
    handle_ = h;
    iface_ = iface;
    detached_ = detached;
    vendor_ = dd.idVendor;
    product_ = dd.idProduct;
    buffer_.assign(std::max<size_t>(in.wMaxPacketSize, 64), 0);
    transfer_ = libusb_alloc_transfer(0);
    libusb_fill_interrupt_transfer(transfer_, h, in.bEndpointAddress, buffer_.data(), int(buffer_.size()), &LibusbSource::done,
                                   this, 0);
    gone_ = false;
    if (libusb_submit_transfer(transfer_) != 0) {
      libusb_free_transfer(transfer_);
      transfer_ = nullptr;
      libusb_release_interface(h, iface);
      undo();
      handle_ = nullptr;
      return error = "libusb: cannot start reading the interrupt endpoint", false;
    }
    in_flight_ = true;
    return true;
  }

  static void LIBUSB_CALL done(libusb_transfer* t) {
    auto* self = static_cast<LibusbSource*>(t->user_data);
    self->in_flight_ = false;
    switch (t->status) {
      case LIBUSB_TRANSFER_COMPLETED:
        if (self->reports_.size() < 4096)
          self->reports_.emplace_back(monotonic_us(), std::vector<uint8_t>(t->buffer, t->buffer + t->actual_length));
        break;
      case LIBUSB_TRANSFER_TIMED_OUT:
        break;
      case LIBUSB_TRANSFER_CANCELLED:
        return;
      default:  // no device, stall, error: the tablet is gone or broken; reconnect
        self->gone_ = true;
        return;
    }
    if (libusb_submit_transfer(t) == 0) self->in_flight_ = true;
    else self->gone_ = true;
  }

  void close_device() override {
    if (transfer_) {
      if (in_flight_ && libusb_cancel_transfer(transfer_) == 0) {
        std::string e;
        libusb_context* ctx = context(e);
        // The cancelled transfer completes through the event loop; bounded wait.
        for (int i = 0; i < 50 && in_flight_ && ctx; ++i) {
          timeval tv{0, 10000};
          libusb_handle_events_timeout_completed(ctx, &tv, nullptr);
        }
      }
      if (!in_flight_) libusb_free_transfer(transfer_);  // else leaked rather than freed under libusb
      transfer_ = nullptr;
    }
    if (handle_) {
      libusb_release_interface(handle_, iface_);
      if (detached_) libusb_attach_kernel_driver(handle_, iface_);
      libusb_close(handle_);
      handle_ = nullptr;
    }
    reports_.clear();
  }

  uint16_t vendor_, product_;
  Options options_;
  libusb_device_handle* handle_ = nullptr;
  int iface_ = 0;
  bool detached_ = false;
  libusb_transfer* transfer_ = nullptr;
  bool in_flight_ = false;
  bool gone_ = false;
  std::vector<uint8_t> buffer_;
  std::deque<std::pair<int64_t, std::vector<uint8_t>>> reports_;
};

}  // namespace

bool available() { return true; }

std::vector<Candidate> find_tablets(uint16_t vendor, uint16_t product, const Options& options, std::string& error) {
  std::vector<Candidate> out;
  libusb_context* ctx = context(error);
  if (!ctx) return out;
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  if (n < 0) {
    error = "libusb: cannot list USB devices";
    return out;
  }
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor dd{};
    if (libusb_get_device_descriptor(list[i], &dd) != 0) continue;
    const tablets::Tablet* known = options.tablets ? options.tablets->find(dd.idVendor, dd.idProduct) : nullptr;
    const bool wanted = (vendor || product) ? (dd.idVendor == vendor && dd.idProduct == product) : known != nullptr;
    if (!wanted) continue;
    Candidate c;
    c.vendor = dd.idVendor;
    c.product = dd.idProduct;
    c.bus = libusb_get_bus_number(list[i]);
    c.address = libusb_get_device_address(list[i]);
    if (known) c.name = known->name;
    c.mode = known ? "modes " + tablets::describe_modes(*options.tablets, *known) : "its own descriptor";
    out.push_back(c);
  }
  libusb_free_device_list(list, 1);
  return out;
}

std::unique_ptr<PenSource> open_source(uint16_t vendor, uint16_t product, const Options& options, std::string& error) {
  auto s = std::make_unique<LibusbSource>(vendor, product, options);
  if (!s->connect(error)) return nullptr;
  return s;
}

}  // namespace furrow::hal::libusb
