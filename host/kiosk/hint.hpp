// The kiosk's cards: the idle kiosk's invitation, "Pick up the pen to draw", and what a visitor
// whose drawing is at its memory bound is told. A quiet card drawn by the program (its letters
// are strokes of a small built-in font, antialiased by their distance) that the display lays
// over the frame, never into the ink or the frame's hash.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "device/ink/ink.hpp"
#include "host/values.hpp"

namespace furrow::host {

inline constexpr std::string_view attract_hint_text = "Pick up the pen to draw";
inline constexpr std::string_view full_drawing_hint_text = "Undo or clear to draw on";

// Where the card goes on a frame of `frame` pixels: centred under the object, clear of `avoid`
// (the tool strip, or an empty rectangle). Its height follows the frame's smaller side; empty
// when the frame is too small for it.
Rect hint_place(Size frame, const Rect& avoid, std::string_view text = attract_hint_text);

// The card's image for `where` (its width x height, opaque 0xAARRGGBB). `under` is the frame
// the card lies on (frame_width pixels a row): its rounded ends are blended over it.
void paint_hint(const Rect& where, const uint32_t* under, int frame_width, std::vector<uint32_t>& out,
                std::string_view text = attract_hint_text);

// Whether every letter of `text` is in the built-in font (space included).
bool hint_font_has(std::string_view text);

}  // namespace furrow::host
