// The skeletons on a canvas as SVG paths: what `furrow hatch --svg` writes (for a pen plotter
// or a vector editor), only the pieces the picture shows.
#pragma once

#include <string>
#include <vector>

#include "device/canvas/canvas.hpp"
#include "device/stroke/stroke.hpp"

namespace furrow::host {

// The visible skeleton pieces of `canvas` as one group of paths in the style's colour, in pixel
// units of the canvas.
std::string skeleton_svg(const Canvas& canvas, const PenStyle& style);

// A visitor's strokes as a pen plotter draws them, seen by the canvas's camera: each stroke's
// visible pieces as paths in millimetres (the screen's `dpi`), one <g> per ink colour, a piece's
// width its brush's at the piece's mean pressure. Eraser strokes are left out (a plotter lays
// ink, it cannot take it away).
std::string strokes_svg(const Canvas& canvas, const std::vector<const Stroke*>& strokes, double dpi);

}  // namespace furrow::host
