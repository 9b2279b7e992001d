// The picture on a model's target in the tool strip: the object rendered small in its starting
// view, so a visitor picks the head or the vase by its look, not by a name.
#pragma once

#include <cstdint>
#include <vector>

#include "host/model.hpp"
#include "host/values.hpp"

namespace furrow::host {

// `side` pixels square, 0xAARRGGBB: the object's shading, alpha its coverage (rendered at twice
// the size and averaged, so the outline is smooth); transparent off the object.
std::vector<uint32_t> model_thumbnail(const Model& model, ViewAngles view, int side, int threads = 1);

}  // namespace furrow::host
