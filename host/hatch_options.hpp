// The hatching options, defined once for `furrow hatch` (--motif, --order, --count, ...) and for
// `furrow kiosk` (the same options as --hatch, --hatch-order, --hatch-count, ...): names, help,
// defaults, limits, and their conversion into the painter's HatchParams.
#pragma once

#include <cstdint>
#include <string>

#include "device/hatch/hatch.hpp"
#include "host/model.hpp"

namespace CLI { class App; class Option; }

namespace furrow::host {

inline constexpr int max_hatch_count = 1'000'000;
inline constexpr int max_hatch_width = 64;  // pixels
inline constexpr int max_motif_fraction = 4;  // motif sizes are fractions of the model's larger side

// Which command the options belong to: it decides their names.
enum class HatchOptionNames : uint8_t { hatch, kiosk };

// The options as given. Order, count, size, width and tone left unset take the look chosen for
// the motif (with_motif_look): the gallery's pictures, which read as hatching on every model.
struct HatchOptionText {
  HatchOptionNames names = HatchOptionNames::hatch;
  std::string motif = "gosper";
  int order = -1;          // -1: the motif's
  int count = 0;           // 0: the motif's
  std::string motif_size{};  // empty: the motif's
  uint32_t seed = 0;
  std::string tone{};  // empty: the motif's
  bool light = false;
  std::string reference = "view-up";
  std::string rotation = "0";
  std::string rotation_jitter = "0";
  std::string step_noise = "0";
  std::string heading_noise = "0";
  std::string dash = "0";
  std::string gap = "0";
  std::string color = "2b2f3a";
  std::string width{};  // empty: the motif's
};

// `given` with what it leaves unset taken from the look chosen for its motif (a builtin's own, or
// one for motif files); the table is in hatch_options.cpp and docs/MOTIFS.md.
HatchOptionText with_motif_look(const HatchOptionText& given);

// Registers every option on `cmd` under the names `text.names` selects; returns the motif option
// (the kiosk's --hatch), which the others need when it has no default.
CLI::Option* add_hatch_options(CLI::App* cmd, HatchOptionText& text);

// The painter's parameters for `model`. Throws CommandError (usage errors, exit status 2)
// naming the option as the command spells it.
HatchParams resolve_hatch_params(const HatchOptionText& text, const Model& model);
// Sub-steps follow the surface at the scale strokes walk at (turtle_step_for_view).
void fit_hatch_to_view(HatchParams& params, const Model& model, const Camera& camera);

}  // namespace furrow::host
