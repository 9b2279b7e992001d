// furrow-scenes: draws the reference scenes with the portable core alone and prints one line
// "NAME HASH" per scene (FrameHash of the final frame, 16 hex digits). Built for every CPU the
// core is checked on (x86-64, and aarch64, armhf and s390x under qemu-user), it shows that the
// same input gives the same pixels there: --golden compares with the committed pictures'
// hashes, --expect with another machine's output.
//
//   furrow-scenes --demo data/demo.fpen --fvol head.fvol --motifs data/motifs
//                 [--golden tests/golden] [--expect FILE] [--only NAME,...]
//
// Exit status: 0 when every scene matched, 1 when one did not, 2 for bad arguments or inputs.
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "device/canvas/canvas.hpp"
#include "device/hatch/hatch.hpp"
#include "device/lsystem/lsystem.hpp"
#include "device/turtle/turtle.hpp"
#include "device/volume/volume.hpp"
#include "firmware/scene.hpp"
#include "hal/replay/replay.hpp"
#include "host/commands.hpp"
#include "host/motif_file.hpp"
#include "host/stroke_feeder.hpp"

using namespace furrow;

namespace {

struct Inputs {
  std::string demo, fvol, motifs, golden, expect, only;
};

[[noreturn]] void usage_error(const std::string& message) {
  std::fprintf(stderr, "furrow-scenes: %s\n", message.c_str());
  std::exit(2);
}

uint64_t hash_frame(const Canvas& c) {
  FrameHash h;
  h.add(c.framebuffer(), size_t(c.width()) * size_t(c.height()));
  return h.value();
}

// A whole-frame canvas with its background rendered, as the host's sessions make it.
struct Frame {
  Canvas canvas;
  Frame(const Field& field, int width, int height, int yaw, int pitch)
      : canvas(field, Camera::framing(field, fx::from_int(yaw), fx::from_int(pitch), width, height)) {
    canvas.render_background_rows(0, height);
    canvas.finish_background();
  }
};

// The demo recording drawn as the host's replay draws it (`furrow render --replay`: the stroke
// pipeline's gestures and the turtle's strokes, default brush), at full speed.
void replay(Canvas& canvas, const Inputs& in) {
  if (in.demo.empty()) usage_error("--demo FILE is required (the bundled data/demo.fpen)");
  std::string error;
  std::unique_ptr<hal::PenSource> source = hal::open_replay_file(in.demo, hal::ReplayOptions{hal::ReplayPace::fast}, error);
  if (!source) usage_error(error);
  host::StrokeFeeder feeder(std::move(source), host::Size{canvas.width(), canvas.height()});
  try {
    feeder.play_to_end(canvas);
  } catch (const host::CommandError& e) {
    usage_error(in.demo + ": " + e.what());
  }
}

// The end-to-end golden (tests/test_golden.cpp): the demo on the seashell at 640x400.
uint64_t seashell_demo(const Inputs& in) {
  Frame f(*builtin_model("seashell"), 640, 400, 30, 20);
  replay(f.canvas, in);
  return hash_frame(f.canvas);
}

// A motif by the host's one reader: a builtin name or a motif file (L-system or polyline).
host::Motif load_motif(const std::string& name) {
  try {
    return host::load_motif(name, true);
  } catch (const host::CommandError& e) {
    usage_error(e.what());
  }
}

std::string motif_file(const Inputs& in, const char* file) {
  if (in.motifs.empty()) usage_error("--motifs DIR is required (the bundled data/motifs)");
  return in.motifs + "/" + file;
}

// The hatch goldens (tests/test_hatch.cpp): `count` motifs on the seashell at 320x200.
uint64_t hatch(const std::string& motif_name, int order, int count = 60) {
  Frame f(*builtin_model("seashell"), 320, 200, 30, 20);
  const host::Motif motif = load_motif(motif_name);
  HatchParams params;
  params.count = count;
  params.order = order;
  params.seed = 3;
  const Box b = f.canvas.field().bounds();
  const fx side = fmax(fmax(b.hi.x - b.lo.x, b.hi.y - b.lo.y), b.hi.z - b.lo.z);
  params.motif_size = fx::ratio(8, 100) * side;
  params.style.min_width = fx::ratio(6, 10);
  params.style.max_width = fx::ratio(22, 10);
  const Camera& cam = f.canvas.camera();
  params.turtle.max_substep =
      fmax(cam.pixel_size_at(dot(b.center() - cam.eye(), cam.forward())) * 3 / 2, fx::ratio(1, 2048));
  HatchPainter p = motif.is_polyline()
                       ? HatchPainter(f.canvas, motif.polyline.data(), int(motif.polyline.size()), params)
                       : HatchPainter(f.canvas, motif.lsystem, params);
  while (!p.finished()) p.run(1000);
  return hash_frame(f.canvas);
}

// The scanned head read from an .fvol file (written by the host's fit), in the head's view,
// with the demo drawn on it.
uint64_t head_fvol(const Inputs& in) {
  if (in.fvol.empty()) usage_error("--fvol FILE is required (furrow volume build data/models/head.off -o FILE)");
  std::FILE* file = std::fopen(in.fvol.c_str(), "rb");
  if (!file) usage_error(in.fvol + ": cannot open: " + std::strerror(errno));
  std::vector<uint8_t> bytes;
  uint8_t chunk[65536];
  for (size_t n; (n = std::fread(chunk, 1, sizeof chunk, file)) > 0;) bytes.insert(bytes.end(), chunk, chunk + n);
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed) usage_error(in.fvol + ": read error");
  VoxelGrid grid;
  const FvolError e = VoxelGrid::parse(bytes.data(), bytes.size(), grid);
  if (e != FvolError::ok) usage_error(in.fvol + ": not a usable .fvol volume: " + fvol_error_text(e));
  Frame f(grid, 320, 200, -60, 10);
  replay(f.canvas, in);
  return hash_frame(f.canvas);
}

// A turtle walk on the torus: an opening spiral of forward steps and turns, drawn as a path.
// Gives the frame's hash and the hash of every point the turtle reached (hidden ones too).
class PathSink final : public TurtleSink {
 public:
  explicit PathSink(Canvas& c) : canvas_(c) {}
  void moved(const vec3& p, const vec3& n, bool drawn) override {
    canvas_.path_to(p, n, drawn, fx::ratio(1, 2));
    const uint32_t raw[6] = {uint32_t(p.x.raw), uint32_t(p.y.raw), uint32_t(p.z.raw),
                             uint32_t(n.x.raw), uint32_t(n.y.raw), uint32_t(n.z.raw)};
    points_.add(raw, 6);
  }
  uint64_t points() const { return points_.value(); }

 private:
  Canvas& canvas_;
  FrameHash points_;
};

void turtle_walk(uint64_t& frame, uint64_t& points) {
  Frame f(*builtin_model("torus"), 320, 240, 30, 35);
  Turtle t(f.canvas.field());
  if (!t.place({fx::ratio(62, 100), fx::ratio(26, 100), fx{}}, {fx{}, fx{}, fx::from_int(1)}))
    usage_error("the turtle could not be placed on the torus");
  PathSink sink(f.canvas);
  PenStyle style;
  style.color = 0xff1d3557;
  f.canvas.path_begin(style);
  f.canvas.path_to(t.state().position, t.state().normal, false, fx::ratio(1, 2));
  for (int i = 0; i < 48; ++i) {
    if (!t.forward(fx::ratio(4 + i, 100), &sink)) break;
    t.turn(fx::ratio(3 * (i % 5) + 12, 10));  // 1.2 to 2.4 radians
  }
  t.line_to({-fx::ratio(62, 100), fx{}, fx::ratio(26, 100)}, &sink);
  f.canvas.flush();
  frame = hash_frame(f.canvas);
  points = sink.points();
}

// The firmware's scene, drawn on the whole frame and in the firmware's bands.
uint64_t firmware_scene(bool banded) {
  using namespace furrow::firmware;
  const Camera cam = scene_camera(scene_width, scene_height);
  Canvas c(scene_field(), cam, scene_limits(banded ? scene_band_rows : 0));
  if (!banded) {
    c.render_background_rows(0, scene_height);
    c.finish_background();
  }
  draw_scene(c);
  if (c.ink_steps_dropped() > 0) usage_error("the firmware scene needs more ink steps than its limit");
  return finish_frame(c);
}

struct Result {
  std::string name;
  uint64_t hash;
};

bool wanted(const Inputs& in, std::string_view name) {
  if (in.only.empty()) return true;
  std::string_view list = in.only;
  for (size_t comma; !list.empty(); list.remove_prefix(comma == list.npos ? list.size() : comma + 1)) {
    comma = list.find(',');
    if (list.substr(0, comma) == name) return true;
  }
  return false;
}

std::vector<Result> run_scenes(const Inputs& in) {
  std::vector<Result> out;
  auto add = [&](const char* name, auto&& draw) {
    if (wanted(in, name)) out.push_back({name, draw()});
  };
  add("seashell-demo", [&] { return seashell_demo(in); });
  add("hatch-gosper", [] { return hatch("gosper", 2); });
  add("hatch-hilbert", [] { return hatch("hilbert", 3); });
  add("hatch-meander", [] { return hatch("meander", 4); });
  add("motif-plant", [&] { return hatch(motif_file(in, "plant.lsys"), 3, 24); });
  add("motif-wave", [&] { return hatch(motif_file(in, "wave.polyline"), 1, 40); });
  add("head-fvol", [&] { return head_fvol(in); });
  if (wanted(in, "turtle-walk") || wanted(in, "turtle-path")) {
    uint64_t frame = 0, points = 0;
    turtle_walk(frame, points);
    if (wanted(in, "turtle-walk")) out.push_back({"turtle-walk", frame});
    if (wanted(in, "turtle-path")) out.push_back({"turtle-path", points});
  }
  add("firmware-scene", [] { return firmware_scene(false); });
  add("firmware-scene-banded", [] { return firmware_scene(true); });
  return out;
}

std::string hex(uint64_t h) {
  char text[17];
  std::snprintf(text, sizeof text, "%016" PRIx64, h);
  return text;
}

// The first word of a file ("" when it cannot be read).
std::string first_word(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return "";
  char word[64] = {};
  const int n = std::fscanf(f, "%63s", word);
  std::fclose(f);
  return n == 1 ? word : "";
}

// "NAME HASH" lines of another run; the hash of `name`, or "" when the file has none.
std::string expected_in(const std::string& path, const std::string& name) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) usage_error(path + ": cannot open: " + std::strerror(errno));
  char n[64], h[64];
  std::string found;
  while (std::fscanf(f, "%63s %63s", n, h) == 2)
    if (name == n) found = h;
  std::fclose(f);
  return found;
}

Inputs parse_args(int argc, char** argv) {
  Inputs in;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    std::string* value = arg == "--demo" ? &in.demo : arg == "--fvol" ? &in.fvol : arg == "--motifs" ? &in.motifs
                       : arg == "--golden" ? &in.golden : arg == "--expect" ? &in.expect : arg == "--only" ? &in.only
                                                                                                : nullptr;
    if (!value)
      usage_error("unknown argument '" + arg + "' (expected --demo, --fvol, --motifs, --golden, --expect or --only)");
    if (i + 1 == argc) usage_error(arg + " needs a value");
    *value = argv[++i];
  }
  return in;
}

}  // namespace

int main(int argc, char** argv) {
  const Inputs in = parse_args(argc, argv);
  int mismatches = 0;
  const std::vector<Result> results = run_scenes(in);
  // The firmware's bands must give the whole frame's picture.
  uint64_t firmware[2] = {};
  int firmware_seen = 0;
  for (const Result& r : results)
    if (r.name == "firmware-scene" || r.name == "firmware-scene-banded") firmware[firmware_seen++] = r.hash;
  if (firmware_seen == 2 && firmware[0] != firmware[1]) {
    std::fprintf(stderr, "furrow-scenes: firmware-scene: the banded frame differs from the whole frame\n");
    ++mismatches;
  }
  int goldens = 0;
  for (const Result& r : results) {
    const std::string got = hex(r.hash);
    std::printf("%s %s\n", r.name.c_str(), got.c_str());
    if (!in.golden.empty()) {
      const std::string path = in.golden + "/" + r.name + ".hash", want = first_word(path);
      goldens += !want.empty();
      if (!want.empty() && want != got) {
        std::fprintf(stderr, "furrow-scenes: %s: hash %s, the committed picture has %s (%s)\n", r.name.c_str(),
                     got.c_str(), want.c_str(), path.c_str());
        ++mismatches;
      }
    }
    if (!in.expect.empty()) {
      const std::string want = expected_in(in.expect, r.name);
      if (want != got) {
        std::fprintf(stderr, "furrow-scenes: %s: hash %s, %s has %s\n", r.name.c_str(), got.c_str(), in.expect.c_str(),
                     want.empty() ? "no such scene" : want.c_str());
        ++mismatches;
      }
    }
  }
  // Not every scene has a committed picture, but a folder that gives none is the wrong folder.
  if (!in.golden.empty() && goldens == 0) {
    std::fprintf(stderr, "furrow-scenes: %s: no committed picture (NAME.hash) of any scene\n", in.golden.c_str());
    ++mismatches;
  }
  std::fflush(stdout);
  return mismatches == 0 ? 0 : 1;
}
