// Motifs as the subcommands name them: a builtin L-system (meander, dragon, ...) or a motif
// file, either L-system text (docs/MOTIFS.md) or a hand-drawn polyline ("furrow-polyline 1",
// then one "TURN_DEGREES FORWARD" pair per line). The one reader of motif files.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "device/hatch/hatch.hpp"
#include "device/lsystem/lsystem.hpp"

namespace furrow::host {

// A motif's expansion longer than this is refused before any painting starts.
inline constexpr uint64_t max_motif_commands = 4'000'000;
inline constexpr size_t max_polyline_steps = 100'000;

struct Motif {
  std::string name;                   // as given
  LSystem lsystem;                    // when polyline is empty
  std::vector<PolylineStep> polyline; // a hand-drawn motif
  bool is_polyline() const { return !polyline.empty(); }
};

// "meander, dragon, hilbert, gosper, sierpinski, koch": the builtin motifs, for help and errors.
std::string builtin_motif_list();

// A builtin name, or (when `files_allowed`) a motif file. Throws CommandError naming the motif
// and the problem ("FILE:LINE: ..." for polylines, "FILE: line L, column C: ..." for L-systems).
Motif load_motif(const std::string& name_or_path, bool files_allowed);
// A motif file's text (`name` is what errors call it): a polyline if it starts with the
// "furrow-polyline" header, else L-system text. Throws CommandError.
Motif parse_motif_text(const std::string& name, const std::string& text);
// Refuses an L-system whose expansion at `order` is longer than max_motif_commands, draws
// nothing, or nests brackets deeper than the painter's stack.
void check_motif_order(const Motif& motif, int order);

}  // namespace furrow::host
