// The libevdev backend: opens nodes, reads them without blocking and hands every event to the
// TabletState. Unplug and reconnect are handled here; every decision about frames is in
// evdev_tablet.cpp.
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <sys/inotify.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>

#include <libevdev/libevdev.h>

#include "hal/evdev/evdev.hpp"

namespace furrow::hal::evdev {
namespace {

int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

DeviceDescription describe(libevdev* dev) {
  DeviceDescription d;
  if (const char* n = libevdev_get_name(dev)) d.name = n;
  d.bustype = uint16_t(libevdev_get_id_bustype(dev));
  d.vendor = uint16_t(libevdev_get_id_vendor(dev));
  d.product = uint16_t(libevdev_get_id_product(dev));
  d.version = uint16_t(libevdev_get_id_version(dev));
  for (unsigned t = 0; t < EV_CNT; ++t)
    if (libevdev_has_event_type(dev, t)) d.types.set(t);
  for (unsigned k = 0; k < KEY_CNT; ++k)
    if (libevdev_has_event_code(dev, EV_KEY, k)) d.keys.set(k);
  for (unsigned a = 0; a < ABS_CNT; ++a) {
    if (!libevdev_has_event_code(dev, EV_ABS, a)) continue;
    d.abs.set(a);
    if (const input_absinfo* i = libevdev_get_abs_info(dev, a))
      d.absinfo[a] = AbsInfo{i->value, i->minimum, i->maximum, i->fuzz, i->flat, i->resolution};
  }
  for (unsigned p = 0; p < INPUT_PROP_CNT; ++p)
    if (libevdev_has_property(dev, p)) d.props.set(p);
  return d;
}

struct Opened {
  int fd = -1;
  libevdev* dev = nullptr;
  DeviceDescription description;
};

void close_opened(Opened& o) {
  if (o.dev) libevdev_free(o.dev);
  if (o.fd >= 0) close(o.fd);
  o = Opened{};
}

// Opens a node non-blocking; false with `error` when it cannot be read or is not an evdev node.
bool open_node(const std::string& path, Opened& o, std::string& error, int* errno_out = nullptr) {
  o.fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (o.fd < 0) {
    if (errno_out) *errno_out = errno;
    error = path + ": " + std::strerror(errno) + (errno == EACCES ? " (is the user in the 'input' group?)" : "");
    return false;
  }
  const int rc = libevdev_new_from_fd(o.fd, &o.dev);
  if (rc < 0) {
    error = path + ": not an evdev node (" + std::strerror(-rc) + ")";
    close(o.fd);
    o = Opened{};
    return false;
  }
  o.description = describe(o.dev);
  return true;
}

std::vector<std::string> event_nodes(const std::string& dir, std::string& error) {
  std::vector<std::string> out;
  DIR* d = opendir(dir.c_str());
  if (!d) {
    error = dir + ": " + std::strerror(errno);
    return out;
  }
  while (dirent* e = readdir(d))
    if (std::strncmp(e->d_name, "event", 5) == 0) out.push_back(dir + "/" + e->d_name);
  closedir(d);
  // event2 before event10: the kernel's numbering is the order the devices came.
  std::sort(out.begin(), out.end(), [](const std::string& a, const std::string& b) {
    return a.size() != b.size() ? a.size() < b.size() : a < b;
  });
  return out;
}

class EvdevSource final : public PenSource {
 public:
  EvdevSource(std::string path, EvdevOptions options) : path_(std::move(path)), options_(std::move(options)) {}
  ~EvdevSource() override {
    close_opened(node_);
    if (inotify_fd_ >= 0) close(inotify_fd_);
  }

  bool start(std::string& error) {
    inotify_fd_ = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    if (inotify_fd_ >= 0 && inotify_add_watch(inotify_fd_, options_.input_dir.c_str(), IN_CREATE | IN_ATTRIB) < 0) {
      close(inotify_fd_);
      inotify_fd_ = -1;  // without it, reconnection falls back to polling once a second
    }
    if (!connect(error)) return false;
    return true;
  }

  const PenDeviceInfo& info() const override { return info_; }
  const std::string& error() const override { return error_; }
  int poll_fd() const override { return state_ == SourceState::active ? node_.fd : inotify_fd_; }

  SourceState read(std::vector<PenSample>& out, int64_t now_us) override {
    if (state_ == SourceState::disconnected) try_reconnect(now_us);
    if (state_ != SourceState::active) return state_;
    input_event ev{};
    int flag = LIBEVDEV_READ_FLAG_NORMAL;
    // Bounded so a flood of events cannot hold the display loop.
    for (int n = 0; n < 4096; ++n) {
      const int rc = libevdev_next_event(node_.dev, flag, &ev);
      if (rc == -EAGAIN) {
        if (flag == LIBEVDEV_READ_FLAG_SYNC) {  // resync done, back to normal reading
          flag = LIBEVDEV_READ_FLAG_NORMAL;
          continue;
        }
        break;
      }
      if (rc == LIBEVDEV_READ_STATUS_SYNC) {
        if (flag == LIBEVDEV_READ_FLAG_NORMAL) {
          tablet_->discard_frame();  // ev is the SYN_DROPPED itself
          flag = LIBEVDEV_READ_FLAG_SYNC;
          continue;
        }
      } else if (rc < 0) {
        unplugged(out, rc);
        return state_;
      }
      InputEvent e;
      e.t_us = int64_t(ev.input_event_sec) * 1000000 + ev.input_event_usec;
      e.type = ev.type;
      e.code = ev.code;
      e.value = ev.value;
      PenSample s;
      if (tablet_->feed(e, s)) out.push_back(s);
    }
    return state_;
  }

 private:
  bool same_tablet(const DeviceDescription& d) const {
    return d.vendor == identity_.vendor && d.product == identity_.product && d.name == identity_.name;
  }

  // Opens the given node, or (auto, or after an unplug) the first pen tablet that matches.
  bool connect(std::string& error) {
    Opened o;
    if (!path_.empty() && !reconnecting_) {
      if (!open_node(path_, o, error)) return false;
      if (!is_pen_tablet(o.description)) {
        error = path_ + ": \"" + o.description.name + "\" is not a pen tablet (no BTN_TOOL_PEN with ABS_X/ABS_Y)";
        close_opened(o);
        return false;
      }
    } else {
      std::string dir_error;
      bool found = false;
      std::string last_error;
      for (const std::string& p : event_nodes(options_.input_dir, dir_error)) {
        std::string e;
        if (!open_node(p, o, e)) {
          last_error = e;
          continue;
        }
        if (is_pen_tablet(o.description) && (!reconnecting_ || same_tablet(o.description) || path_.empty())) {
          found = true;
          opened_path_ = p;
          break;
        }
        close_opened(o);
      }
      if (!found) {
        error = "evdev: no pen tablet in " + options_.input_dir +
                (!dir_error.empty() ? " (" + dir_error + ")" : !last_error.empty() ? " (" + last_error + ")" : "");
        return false;
      }
    }
    if (options_.grab && libevdev_grab(o.dev, LIBEVDEV_GRAB) < 0) {
      error = (opened_path_.empty() ? path_ : opened_path_) + ": cannot grab the tablet (another program holds it)";
      close_opened(o);
      return false;
    }
    // Event times on the monotonic clock, like the caller's.
    libevdev_set_clock_id(o.dev, CLOCK_MONOTONIC);
    node_ = o;
    if (opened_path_.empty()) opened_path_ = path_;
    identity_ = node_.description;
    info_ = pen_device_info(node_.description);
    tablet_ = std::make_unique<TabletState>(node_.description,
                                            options_.quirks_for ? options_.quirks_for(node_.description) : TabletQuirks{});
    state_ = SourceState::active;
    return true;
  }

  void unplugged(std::vector<PenSample>& out, int rc) {
    PenSample s;
    if (tablet_ && tablet_->lost(monotonic_us(), s)) out.push_back(s);
    close_opened(node_);
    error_ = opened_path_ + ": " + (rc == -ENODEV ? std::string("tablet unplugged") : std::strerror(-rc)) +
             "; waiting for it to come back";
    state_ = SourceState::disconnected;
    reconnecting_ = true;
    next_retry_us_ = 0;
  }

  void try_reconnect(int64_t now_us) {
    bool changed = false;
    if (inotify_fd_ >= 0) {
      alignas(inotify_event) char buf[4096];
      while (::read(inotify_fd_, buf, sizeof buf) > 0) changed = true;
    }
    // udev may fix the node's permissions a moment after it appears: retry once a second too.
    if (!changed && now_us < next_retry_us_) return;
    next_retry_us_ = now_us + 1000000;
    std::string e;
    if (connect(e)) error_.clear();
  }

  std::string path_, opened_path_;
  EvdevOptions options_;
  Opened node_;
  DeviceDescription identity_;
  PenDeviceInfo info_;
  std::unique_ptr<TabletState> tablet_;
  SourceState state_ = SourceState::failed;
  std::string error_;
  int inotify_fd_ = -1;
  bool reconnecting_ = false;
  int64_t next_retry_us_ = 0;
};

}  // namespace

bool evdev_available() { return true; }

std::vector<EvdevCandidate> find_evdev_tablets(const EvdevOptions& options, std::string& error) {
  std::vector<EvdevCandidate> out;
  int denied = 0;
  for (const std::string& p : event_nodes(options.input_dir, error)) {
    Opened o;
    std::string e;
    int err = 0;
    if (!open_node(p, o, e, &err)) {
      if (err == EACCES) ++denied;
      continue;
    }
    if (is_pen_tablet(o.description)) out.push_back(EvdevCandidate{p, o.description});
    close_opened(o);
  }
  if (out.empty() && denied > 0)
    error = options.input_dir + ": " + std::to_string(denied) + " event node(s) not readable (is the user in the 'input' group?)";
  return out;
}

std::unique_ptr<PenSource> open_evdev_source(const std::string& path, const EvdevOptions& options,
                                             std::string& error) {
  auto s = std::make_unique<EvdevSource>(path, options);
  if (!s->start(error)) return nullptr;
  return s;
}

}  // namespace furrow::hal::evdev
