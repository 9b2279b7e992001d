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

// The options as given; the defaults are the look of the gallery's pictures.
struct HatchOptionText {
  HatchOptionNames names = HatchOptionNames::hatch;
  std::string motif = "gosper";
  int order = 3;
  int count = 200;
  std::string motif_size = "0.12";
  uint32_t seed = 0;
  std::string tone = "width";
  bool light = false;
  std::string reference = "view-up";
  std::string rotation = "0";
  std::string rotation_jitter = "0";
  std::string step_noise = "0";
  std::string heading_noise = "0";
  std::string dash = "0";
  std::string gap = "0";
  std::string color = "2b2f3a";
  std::string width = "0.6,2.2";
};

// Registers every option on `cmd` under the names `text.names` selects; returns the motif option
// (the kiosk's --hatch), which the others need when it has no default.
CLI::Option* add_hatch_options(CLI::App* cmd, HatchOptionText& text);

// The painter's parameters for `model`. Throws CommandError (usage errors, exit status 2)
// naming the option as the command spells it.
HatchParams resolve_hatch_params(const HatchOptionText& text, const Model& model);
// Sub-steps follow the surface at about a pixel and a half of this camera, never coarser than
// 1/2048 of a world unit.
void fit_hatch_to_view(HatchParams& params, const Model& model, const Camera& camera);

}  // namespace furrow::host
