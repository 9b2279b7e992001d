// The kiosk's brushes: sets of the turtle options the hatch painter has (device/stroke's Brush),
// sized for a view. Each is named once here, for the command line and for the tool strip.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "device/stroke/stroke.hpp"
#include "device/render/render.hpp"
#include "device/volume/volume.hpp"

namespace furrow::host {

enum class BrushKind : uint8_t {
  plain,       // ink as it always was: width from the pen's pressure
  engraved,    // the paper's noise on step and heading: a hand-engraved line
  dashed,      // dashed furrows
  tone,        // width by tone (N.V): wider where the surface turns away
  tone_color,  // colour by tone: paler where the surface faces the eye
};

struct BrushName {
  BrushKind kind;
  std::string_view name, help;
};
inline constexpr std::array<BrushName, 5> brush_names = {{
    {BrushKind::plain, "plain", "ink, width from the pressure"},
    {BrushKind::engraved, "engraved", "noise on step and heading, a hand-engraved line"},
    {BrushKind::dashed, "dashed", "dashed furrows"},
    {BrushKind::tone, "tone", "width by the angle to the eye"},
    {BrushKind::tone_color, "tone-color", "colour by the angle to the eye"},
}};

// "plain", "engraved", ...; a usage error naming `what` otherwise.
BrushKind parse_brush(std::string_view text, std::string_view what = "--brush");
std::string brush_list();  // "plain, engraved, dashed, tone, tone-color"

// Sub-steps that follow the surface at about a pixel and a half of this camera at the model's
// centre, never coarser than 1/2048 of a world unit: strokes and hatching walk at this scale.
fx turtle_step_for_view(const Field& field, const Camera& camera);

// A brush and the arc length between the points its strokes walk to.
struct BrushSetup {
  Brush brush;
  fx spacing;
};
// `kind` for strokes on `model` seen by `camera`: lengths (dashes, spacing) in pixels of the
// view at the model's centre.
BrushSetup make_brush(BrushKind kind, const Field& field, const Camera& camera);

}  // namespace furrow::host
