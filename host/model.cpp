#include "host/model.hpp"

#include "files/files.hpp"
#include "host/commands.hpp"
#include "scan/scan.hpp"

namespace furrow::host {

// Defined in the generated embedded_head.cpp.
extern const unsigned char embedded_head_bytes[];
extern const size_t embedded_head_size;

namespace {

constexpr std::string_view builtin_prefix = "builtin:";
constexpr std::string_view head_name = "head";

std::unique_ptr<VoxelGrid> build_points(const std::string& name, const std::vector<uint8_t>& bytes,
                                        scan::PointFormat format, const scan::BuildOptions& options = {}) {
  auto grid = std::make_unique<VoxelGrid>();
  std::string error;
  if (!scan::load_or_build_cached(name, bytes, format, options, *grid, error)) throw CommandError(error);
  return grid;
}

// The paper's head is shown closed under its open neck, as in the paper's figures.
scan::BuildOptions head_options() {
  scan::BuildOptions o;
  o.holes = scan::BuildOptions::Holes::close;
  return o;
}

std::unique_ptr<VoxelGrid> load_fvol(const std::string& path) {
  std::vector<uint8_t> bytes;
  std::string error;
  if (!files::read_file(path, fvol_header_size + 2 * fvol_max_samples * sizeof(int32_t), bytes, error))
    throw CommandError(error);
  auto grid = std::make_unique<VoxelGrid>();
  const FvolError e = VoxelGrid::parse(bytes.data(), bytes.size(), *grid);
  if (e != FvolError::ok) throw CommandError(path + ": not a usable .fvol volume: " + fvol_error_text(e));
  return grid;
}

}  // namespace

std::vector<std::string> Model::builtin_names() {
  std::vector<std::string> names;
  for (const char* const* n = builtin_model_names(); n && *n; ++n) names.emplace_back(*n);
  if (embedded_head_size > 0) names.emplace_back(head_name);
  return names;
}

Model Model::load(const std::string& spec) {
  Model m;
  m.spec_ = spec;
  if (spec.empty()) throw CommandError("--model: empty model spec");
  if (spec.compare(0, builtin_prefix.size(), builtin_prefix) == 0) {
    const std::string name = spec.substr(builtin_prefix.size());
    if (name == head_name && embedded_head_size > 0) {
      m.grid_ = build_points(spec, std::vector<uint8_t>(embedded_head_bytes, embedded_head_bytes + embedded_head_size),
                             scan::PointFormat::off, head_options());
      m.field_ = m.grid_.get();
      m.view_ = head_view;
      return m;
    }
    m.field_ = name.empty() ? nullptr : builtin_model(name.c_str());
    if (!m.field_) {
      std::string known;
      for (const std::string& n : builtin_names()) known += (known.empty() ? "" : ", ") + n;
      throw CommandError(spec + ": unknown builtin model (known: " + known + ")");
    }
    return m;
  }
  const scan::PointFormat points = scan::point_format_of(spec);
  if (points != scan::PointFormat::unknown) {
    // Read as a stream (a huge file is never held whole), then built once and cached.
    m.grid_ = std::make_unique<VoxelGrid>();
    std::string error;
    if (!scan::load_or_build_cached(spec, scan::BuildOptions{}, *m.grid_, error)) throw CommandError(error);
  } else {
    m.grid_ = load_fvol(spec);
  }
  m.field_ = m.grid_.get();
  return m;
}

fx Model::larger_side() const {
  const Box b = field().bounds();
  return fmax(fmax(b.hi.x - b.lo.x, b.hi.y - b.lo.y), b.hi.z - b.lo.z);
}

}  // namespace furrow::host
