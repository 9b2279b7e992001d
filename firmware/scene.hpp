// The scene the firmware draws, defined once for the firmware image and for the hosts that
// check its hash: the seashell in the default view (yaw 30, pitch 20), three pen strokes (the
// last one with the eraser, across the second) walked over the shell by the turtle as the
// program walks a pen's, and a few Hilbert motifs hatched in the dark.
// Only the core is used: no files, no clock, and no allocation once the canvas exists.
#pragma once

#include <cstdint>

#include "device/canvas/canvas.hpp"

namespace furrow::firmware {

inline constexpr int scene_width = 320, scene_height = 240;
// The firmware's band: one band of the renderer (render_band_rows).
inline constexpr int scene_band_rows = 16;

const Field& scene_field();
Camera scene_camera(int width, int height);
// The canvas limits of the scene: banded when band_rows > 0, with room for the scene's ink
// steps and no skeleton kept (the firmware has no use for it).
CanvasLimits scene_limits(int band_rows);

// Draws the strokes and the motifs on a canvas made with scene_field(), scene_camera() and
// scene_limits(). A whole-frame canvas must have its background rendered (and finished) first;
// a banded one renders what it needs as it goes.
void draw_scene(Canvas& canvas);

// Finishes the frame and returns its hash (FrameHash): a whole-frame canvas as it is, a banded
// one band by band, hashing each band's rows as soon as they are made.
uint64_t finish_frame(Canvas& canvas, RenderStats* stats = nullptr);

}  // namespace furrow::firmware
