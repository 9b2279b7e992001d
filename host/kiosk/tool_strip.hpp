// The visitor's tool strip: one row (or column) of pen targets along an edge of the screen,
// laid out in millimetres from the display's density so each is at least min_target_mm wide,
// and painted by the program into an image of its own that the display lays over the frame
// (never into the ink). Groups: the models when more than one is listed (each a small picture
// of its object), ink colours, widths, brushes, one stamp per builtin motif, then eraser, undo,
// redo, clear and turn.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "device/ink/ink.hpp"
#include "host/values.hpp"

namespace furrow::host {

enum class ToolKind : uint8_t { color, width, brush, stamp, eraser, undo, redo, clear, turn, model };

struct ToolId {
  ToolKind kind = ToolKind::color;
  int index = 0;  // which colour, width, brush, motif or model
  friend bool operator==(const ToolId&, const ToolId&) = default;
};

enum class StripSide : uint8_t { automatic, left, right, top, bottom };

// The pen's side, the strip's edge (automatic: the pen hand's side in landscape, so the hand
// never crosses the drawing to reach it; the bottom in portrait).
StripSide resolve_side(StripSide asked, bool left_handed, Size screen);

inline constexpr double min_target_mm = 8.0;
inline constexpr double default_target_mm = 11.0;
// Where the display's density is unknown: a 24" 1920x1080 screen's.
inline constexpr double fallback_dpi = 92.0;

struct StripSpec {
  std::vector<Rgba> palette;
  int widths = 3;
  int brushes = 5;
  int stamps = 6;
  int models = 1;  // one target each when more than one
  StripSide side = StripSide::automatic;
  bool left_handed = false;
  double dpi = fallback_dpi;
  double target_mm = default_target_mm;  // raised to min_target_mm
};

// A calm palette that reads on the paper-white render: graphite, sienna, indigo, moss, ochre.
std::vector<Rgba> default_palette();

struct ToolButton {
  ToolId id;
  Rect rect;  // screen pixels
};

// What each button shows: the selected ones marked, clear lit while it waits for its second tap.
struct StripState {
  int color = 0, width = 1, brush = 0, model = 0;
  std::optional<int> stamp;  // the stamp tool, with its motif
  bool eraser = false;
  bool turn = false;
  bool clear_armed = false;
  bool can_undo = false, can_redo = false;
  // The drawing is at its memory bound (visit.hpp) and a stroke was refused: undo and clear
  // call for a tap.
  bool drawing_full = false;
};

class ToolStrip {
 public:
  // Throws CommandError when the targets cannot fit the screen at min_target_mm.
  ToolStrip(Size screen, const StripSpec& spec);

  const Rect& area() const { return area_; }  // the strip's pixels (pen touches there are its own)
  const std::vector<ToolButton>& buttons() const { return buttons_; }
  int target_px() const { return target_; }
  StripSide side() const { return side_; }
  const std::vector<Rgba>& palette() const { return spec_.palette; }
  bool contains(fx x, fx y) const;
  std::optional<ToolId> hit(fx x, fx y) const;
  const ToolButton* find(ToolId id) const;

  // The picture a model's target shows: target_px() square, 0xAARRGGBB (alpha: the object's
  // coverage); none given: the target shows a plain ring.
  void set_thumbnail(int model, std::vector<uint32_t> pixels);

  // The strip's image (area's width x height, 0xAARRGGBB, opaque) for `state`.
  void paint(const StripState& state, std::vector<uint32_t>& out) const;

 private:
  struct Group {
    ToolKind kind;  // the action group: eraser, then undo, redo, clear, turn
    int count;
  };
  void layout(Size screen, const std::vector<Group>& groups);

  StripSpec spec_;
  StripSide side_;
  int target_ = 0, gap_ = 0, margin_ = 0;
  Rect area_{};
  std::vector<ToolButton> buttons_;
  std::vector<std::vector<uint32_t>> thumbnails_;  // by model
};

}  // namespace furrow::host
