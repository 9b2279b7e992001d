// furrow gallery: the visitors' gallery for the staff (host/kiosk/gallery.hpp): what was drawn
// (list), a copy of it (export), and a contact sheet of a day's pictures.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "files/files.hpp"
#include "hal/settings/settings.hpp"
#include "host/commands.hpp"
#include "host/kiosk/gallery.hpp"
#include "host/png.hpp"

namespace furrow::host {

namespace {

namespace fs = std::filesystem;

constexpr int thumb_width = 320;
constexpr int sheet_gap = 8;
constexpr int sheet_max_columns = 6;
constexpr uint32_t sheet_background = 0xfff4f1eau;

struct GalleryOptions {
  std::string gallery;  // empty: the settings' gallery key, else the state folder's
  std::string config;
  std::string day, since;  // YYYY-MM-DD, local time
  std::string out;
};

std::string local_date(int64_t when_s, const char* format = "%Y-%m-%d") {
  const time_t t = time_t(when_s);
  struct tm tm {};
  localtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, format, &tm);
  return text;
}

void check_date(const std::string& value, const char* option) {
  struct tm tm {};
  const char* end = value.empty() ? nullptr : strptime(value.c_str(), "%Y-%m-%d", &tm);
  if (!end || *end != '\0' || value.size() != 10) throw CommandError(std::string(option) + ": expected YYYY-MM-DD, not '" + files::printable(value) + "'", 2);
}

std::string gallery_folder(const GalleryOptions& o) {
  if (!o.gallery.empty()) return o.gallery;
  const std::string config = o.config.empty() ? hal::settings::default_config_file() : o.config;
  hal::settings::PenSettings pen;
  hal::settings::KioskSettings kiosk;
  std::string error;
  if (!config.empty() && !hal::settings::load_file(config, pen, kiosk, error)) throw CommandError(error);
  if (kiosk.gallery && *kiosk.gallery != "none") return *kiosk.gallery;
  const std::string folder = default_gallery_folder();
  if (folder.empty()) throw CommandError("no gallery: give --gallery DIR (no state folder: neither XDG_STATE_HOME nor HOME is set)");
  return folder;
}

// The sessions asked for (--day, --since), oldest first.
std::vector<GallerySession> sessions(const GalleryOptions& o) {
  if (!o.day.empty()) check_date(o.day, "--day");
  if (!o.since.empty()) check_date(o.since, "--since");
  std::vector<GallerySession> all;
  std::string error;
  if (!read_gallery(gallery_folder(o), all, error)) throw CommandError(error);
  std::vector<GallerySession> chosen;
  for (GallerySession& s : all) {
    const std::string day = local_date(s.when_s);
    if ((o.day.empty() || day == o.day) && (o.since.empty() || day >= o.since)) chosen.push_back(std::move(s));
  }
  return chosen;
}

void run_list(const GalleryOptions& o) {
  for (const GallerySession& s : sessions(o))
    std::printf("%s  %s  %lld strokes  %dx%d  %llu KiB\n", s.name.c_str(), local_date(s.when_s, "%Y-%m-%d %H:%M:%S").c_str(),
                static_cast<long long>(s.strokes), s.width, s.height, static_cast<unsigned long long>((s.bytes + 1023) >> 10));
}

// Each session copied whole into a temporary folder, then renamed: DIR never holds half a one.
// A session already in DIR is left as it is.
void run_export(const GalleryOptions& o) {
  const std::vector<GallerySession> chosen = sessions(o);
  std::string error;
  if (!files::make_folders(o.out, 0755, error)) throw CommandError(error);
  int copied = 0, present = 0;
  for (const GallerySession& s : chosen) {
    const fs::path target = fs::path(o.out) / s.name, temp = fs::path(o.out) / (".tmp-" + s.name);
    std::error_code ec;
    if (fs::exists(target, ec)) {
      ++present;
      continue;
    }
    fs::remove_all(temp, ec);
    fs::copy(s.path, temp, fs::copy_options::recursive, ec);
    if (!ec) fs::rename(temp, target, ec);
    if (ec) {
      fs::remove_all(temp, ec);
      throw CommandError(files::printable(target.string()) + ": cannot export: " + ec.message());
    }
    ++copied;
  }
  std::printf("exported %d sessions to %s (%d there already)\n", copied, files::printable(o.out).c_str(), present);
}

// A box filter: each thumbnail pixel the mean of the picture's pixels under it.
std::vector<uint32_t> scaled_down(const std::vector<uint32_t>& px, int w, int h, int tw, int th) {
  std::vector<uint32_t> out(size_t(tw) * th);
  for (int ty = 0; ty < th; ++ty) {
    const int y0 = int(int64_t(ty) * h / th), y1 = std::max(y0 + 1, int(int64_t(ty + 1) * h / th));
    for (int tx = 0; tx < tw; ++tx) {
      const int x0 = int(int64_t(tx) * w / tw), x1 = std::max(x0 + 1, int(int64_t(tx + 1) * w / tw));
      uint64_t sum[3] = {0, 0, 0};
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
          const uint32_t p = px[size_t(y) * w + x];
          sum[0] += (p >> 16) & 0xff;
          sum[1] += (p >> 8) & 0xff;
          sum[2] += p & 0xff;
        }
      const uint64_t n = uint64_t(y1 - y0) * (x1 - x0);
      out[size_t(ty) * tw + tx] = 0xff000000u | uint32_t(sum[0] / n) << 16 | uint32_t(sum[1] / n) << 8 | uint32_t(sum[2] / n);
    }
  }
  return out;
}

void run_contact_sheet(const GalleryOptions& o) {
  GalleryOptions asked = o;
  if (asked.day.empty() && asked.since.empty()) asked.day = local_date(int64_t(std::time(nullptr)));
  std::string error;
  if (!files::check_outputs({}, {o.out}, error)) throw CommandError(error);
  const std::vector<GallerySession> chosen = sessions(asked);
  if (chosen.empty()) throw CommandError("no sessions " + (asked.day.empty() ? "since " + asked.since : "on " + asked.day));
  int thumb_height = 1;
  for (const GallerySession& s : chosen) thumb_height = std::max(thumb_height, int(int64_t(thumb_width) * s.height / s.width));
  const int columns = std::min(int(chosen.size()), sheet_max_columns);
  const int rows = int((chosen.size() + columns - 1) / columns);
  const int sheet_w = columns * (thumb_width + sheet_gap) + sheet_gap, sheet_h = rows * (thumb_height + sheet_gap) + sheet_gap;
  std::vector<uint32_t> sheet(size_t(sheet_w) * sheet_h, sheet_background);
  for (size_t i = 0; i < chosen.size(); ++i) {
    std::vector<uint32_t> px;
    int w = 0, h = 0;
    if (!read_png(chosen[i].path + "/" + session_picture_file, px, w, h, error)) throw CommandError(error);
    const int th = std::max(1, int(int64_t(thumb_width) * h / w));
    const std::vector<uint32_t> thumb = scaled_down(px, w, h, thumb_width, std::min(th, thumb_height));
    const int left = sheet_gap + int(i % columns) * (thumb_width + sheet_gap), top = sheet_gap + int(i / columns) * (thumb_height + sheet_gap);
    for (int y = 0; y < std::min(th, thumb_height); ++y)
      std::copy_n(thumb.begin() + ptrdiff_t(y) * thumb_width, thumb_width, sheet.begin() + ptrdiff_t(top + y) * sheet_w + left);
  }
  if (!write_png(o.out, sheet.data(), sheet_w, sheet_h, error)) throw CommandError(error);
  std::printf("contact sheet of %zu sessions: %s\n", chosen.size(), files::printable(o.out).c_str());
}

void add_selection_options(CLI::App* cmd, GalleryOptions& o) {
  cmd->add_option("--day", o.day, "Only the sessions of this day (local time)")->type_name("YYYY-MM-DD");
  cmd->add_option("--since", o.since, "Only the sessions of this day and after")->type_name("YYYY-MM-DD");
}

}  // namespace

void add_gallery_command(CLI::App& app) {
  auto o = std::make_shared<GalleryOptions>();
  CLI::App* cmd = app.add_subcommand("gallery", "The visitors' gallery: list, export, contact sheet (docs/KIOSK.md)");
  cmd->add_option("--gallery", o->gallery,
                  "The gallery folder (default: the settings' gallery key, else the state folder's gallery/)")
      ->type_name("DIR");
  cmd->add_option("--config", o->config, "Settings file (default: as the kiosk's)")->type_name("FILE");
  cmd->require_subcommand(1);
  CLI::App* list = cmd->add_subcommand("list", "One line per session: name, when, strokes, frame size, size on disk");
  add_selection_options(list, *o);
  list->callback([o] { run_list(*o); });
  CLI::App* exp = cmd->add_subcommand("export", "Copy the sessions (all, or --day / --since) into DIR");
  exp->add_option("DIR", o->out, "Where the sessions go (made if missing)")->required();
  add_selection_options(exp, *o);
  exp->callback([o] { run_export(*o); });
  CLI::App* sheet = cmd->add_subcommand("contact-sheet", "A PNG grid of thumbnails of a day's pictures (default: today)");
  sheet->add_option("OUT", o->out, "The PNG to write")->required();
  add_selection_options(sheet, *o);
  sheet->callback([o] { run_contact_sheet(*o); });
}

}  // namespace furrow::host
