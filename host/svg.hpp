// The skeletons on a canvas as SVG paths: what `furrow hatch --svg` writes (for a pen plotter
// or a vector editor), only the pieces the picture shows.
#pragma once

#include <string>

#include "device/canvas/canvas.hpp"

namespace furrow::host {

// The visible skeleton pieces of `canvas` as one group of paths in the style's colour, in pixel
// units of the canvas.
std::string skeleton_svg(const Canvas& canvas, const PenStyle& style);

}  // namespace furrow::host
