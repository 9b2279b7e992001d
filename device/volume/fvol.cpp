// The .fvol voxel file: see docs/FVOL.md for the layout. Parsing trusts nothing: every size is
// checked against the bytes actually present before it is used, and nothing is allocated until
// the header and both checksums have been accepted.
#include <cstring>

#include "device/volume/volume.hpp"

namespace furrow {
namespace {

struct CrcTable {
  uint32_t v[256];
  constexpr CrcTable() : v{} {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      v[i] = c;
    }
  }
};
constexpr CrcTable crc_table;

constexpr uint8_t magic[8] = {'F', 'V', 'O', 'L', '\r', '\n', 0x1a, '\n'};

// Field offsets inside the 64-byte header.
enum : size_t {
  off_version = 8,
  off_header_size = 12,
  off_dims = 16,
  off_origin = 28,
  off_cell = 40,
  off_lipschitz = 44,
  off_format = 48,
  off_payload_size = 52,
  off_payload_crc = 56,
  off_header_crc = 60,
};

uint32_t get_u32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
int32_t get_i32(const uint8_t* p) { return int32_t(get_u32(p)); }
void put_u32(uint8_t* p, uint32_t v) {
  p[0] = uint8_t(v); p[1] = uint8_t(v >> 8); p[2] = uint8_t(v >> 16); p[3] = uint8_t(v >> 24);
}

}  // namespace

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc) {
  uint32_t c = ~crc;
  for (size_t i = 0; i < size; ++i) c = crc_table.v[(c ^ data[i]) & 0xff] ^ (c >> 8);
  return ~c;
}

const char* fvol_error_text(FvolError e) {
  switch (e) {
    case FvolError::ok: return "ok";
    case FvolError::truncated: return "file is truncated (shorter than its header or payload)";
    case FvolError::bad_magic: return "not an .fvol file (bad magic)";
    case FvolError::bad_version: return "unsupported .fvol version";
    case FvolError::bad_header: return "inconsistent .fvol header (dimensions, cell, format or sizes)";
    case FvolError::header_checksum: return "header checksum mismatch (corrupt header)";
    case FvolError::payload_checksum: return "sample checksum mismatch (corrupt samples)";
    case FvolError::too_large: return "grid has more samples than this build accepts";
    case FvolError::trailing_data: return "unexpected bytes after the samples";
  }
  return "unknown .fvol error";
}

void VoxelGrid::serialize(std::vector<uint8_t>& out) const {
  const size_t count = samples_.size();
  const bool banded = band_.size() == count && count > 0;
  const size_t values = banded ? 2 * count : count;
  out.assign(fvol_header_size + values * 4, 0);
  uint8_t* h = out.data();
  std::memcpy(h, magic, sizeof magic);
  put_u32(h + off_version, fvol_version);
  put_u32(h + off_header_size, uint32_t(fvol_header_size));
  put_u32(h + off_dims + 0, nx_);
  put_u32(h + off_dims + 4, ny_);
  put_u32(h + off_dims + 8, nz_);
  put_u32(h + off_origin + 0, uint32_t(origin_.x.raw));
  put_u32(h + off_origin + 4, uint32_t(origin_.y.raw));
  put_u32(h + off_origin + 8, uint32_t(origin_.z.raw));
  put_u32(h + off_cell, uint32_t(cell_.raw));
  put_u32(h + off_lipschitz, uint32_t(lipschitz_.raw));
  put_u32(h + off_format, banded ? fvol_format_q16_16_band : fvol_format_q16_16);
  put_u32(h + off_payload_size, uint32_t(values * 4));
  uint8_t* payload = h + fvol_header_size;
  for (size_t i = 0; i < count; ++i) put_u32(payload + 4 * i, uint32_t(samples_[i].raw));
  if (banded)
    for (size_t i = 0; i < count; ++i) put_u32(payload + 4 * (count + i), uint32_t(band_[i].raw));
  put_u32(h + off_payload_crc, crc32(payload, values * 4));
  put_u32(h + off_header_crc, crc32(h, off_header_crc));
}

FvolError VoxelGrid::parse(const uint8_t* data, size_t size, VoxelGrid& out) {
  if (data == nullptr) return size == 0 ? FvolError::truncated : FvolError::bad_magic;
  // A prefix of the magic is a truncated file; anything else is not an .fvol file at all.
  if (std::memcmp(data, magic, size < sizeof magic ? size : sizeof magic) != 0) return FvolError::bad_magic;
  if (size < fvol_header_size) return FvolError::truncated;
  if (crc32(data, off_header_crc) != get_u32(data + off_header_crc)) return FvolError::header_checksum;
  const uint32_t version = get_u32(data + off_version);
  if (version != 1 && version != fvol_version) return FvolError::bad_version;
  if (get_u32(data + off_header_size) != fvol_header_size) return FvolError::bad_header;

  uint32_t dims[3];
  for (int a = 0; a < 3; ++a) {
    dims[a] = get_u32(data + off_dims + 4 * a);
    if (dims[a] < 2 || dims[a] > fvol_max_dim) return FvolError::bad_header;
  }
  const int32_t cell = get_i32(data + off_cell);
  const int32_t lipschitz = get_i32(data + off_lipschitz);
  if (cell <= 0 || lipschitz <= 0) return FvolError::bad_header;
  // Version 1 knows only the field; version 2 may add the band.
  const uint32_t format = get_u32(data + off_format);
  const bool banded = format == fvol_format_q16_16_band;
  if (format != fvol_format_q16_16 && !(banded && version >= 2)) return FvolError::bad_header;
  int32_t origin[3];
  for (int a = 0; a < 3; ++a) {
    origin[a] = get_i32(data + off_origin + 4 * a);
    // The whole grid box must be representable, so sampling never overflows.
    const int64_t far = int64_t(origin[a]) + int64_t(dims[a] - 1) * cell;
    if (origin[a] == INT32_MIN || far > INT32_MAX) return FvolError::bad_header;
  }
  const uint64_t count = uint64_t(dims[0]) * dims[1] * dims[2];
  if (count > fvol_max_samples) return FvolError::too_large;
  const uint64_t payload_size = count * 4 * (banded ? 2 : 1);
  if (get_u32(data + off_payload_size) != payload_size) return FvolError::bad_header;
  if (size - fvol_header_size < payload_size) return FvolError::truncated;
  if (size - fvol_header_size > payload_size) return FvolError::trailing_data;
  const uint8_t* payload = data + fvol_header_size;
  if (crc32(payload, size_t(payload_size)) != get_u32(data + off_payload_crc)) return FvolError::payload_checksum;

  VoxelGrid grid(dims[0], dims[1], dims[2], {fx::from_raw(origin[0]), fx::from_raw(origin[1]), fx::from_raw(origin[2])},
                 fx::from_raw(cell), fx{});
  // INT32_MIN is read as -INT32_MAX: keep the fx range symmetric.
  auto read = [&](size_t i) { const int32_t v = get_i32(payload + 4 * i); return fx::from_raw(v == INT32_MIN ? -INT32_MAX : v); };
  for (size_t i = 0; i < size_t(count); ++i) grid.samples_[i] = read(i);
  if (banded) {
    grid.band_.resize(size_t(count));
    for (size_t i = 0; i < size_t(count); ++i) grid.band_[i] = read(size_t(count) + i);
  }
  grid.update_lipschitz();
  // A writer may ask for a more cautious bound than the samples imply, never a bolder one.
  grid.lipschitz_ = fmax(grid.lipschitz_, fx::from_raw(lipschitz));
  out = static_cast<VoxelGrid&&>(grid);
  return FvolError::ok;
}

}  // namespace furrow
