#include "host/hatch_options.hpp"

#include <CLI/CLI.hpp>

#include "host/brushes.hpp"
#include "host/motif_file.hpp"
#include "host/values.hpp"

namespace furrow::host {

namespace {

struct OptionName {
  const char* hatch;
  const char* kiosk;
};

// The one list of names: furrow hatch's first, the kiosk's (prefixed) second.
constexpr OptionName motif_name{"--motif", "--hatch"};
constexpr OptionName order_name{"--order", "--hatch-order"};
constexpr OptionName count_name{"--count", "--hatch-count"};
constexpr OptionName size_name{"--motif-size", "--hatch-size"};
constexpr OptionName seed_name{"--seed", "--hatch-seed"};
constexpr OptionName tone_name{"--tone", "--hatch-tone"};
constexpr OptionName light_name{"--light", "--hatch-light"};
constexpr OptionName reference_name{"--reference", "--hatch-reference"};
constexpr OptionName rotation_name{"--rotation", "--hatch-rotation"};
constexpr OptionName jitter_name{"--rotation-jitter", "--hatch-rotation-jitter"};
constexpr OptionName step_noise_name{"--step-noise", "--hatch-step-noise"};
constexpr OptionName heading_noise_name{"--heading-noise", "--hatch-heading-noise"};
constexpr OptionName dash_name{"--dash", "--hatch-dash"};
constexpr OptionName gap_name{"--gap", "--hatch-gap"};
constexpr OptionName color_name{"--color", "--hatch-color"};
constexpr OptionName width_name{"--width", "--hatch-width"};

std::string name_of(const OptionName& n, HatchOptionNames names) {
  return names == HatchOptionNames::hatch ? n.hatch : n.kiosk;
}

// How each builtin motif reads well on a whole object (the gallery's figures 1, 2 and 6): small
// space-filling curves many times, long curves fewer times; the last row is for motif files.
struct MotifLook {
  const char* motif;
  int order, count;
  const char* size;
  const char* width;
  const char* tone;
};
constexpr MotifLook motif_looks[] = {
    {"meander", 8, 80, "0.03", "0.5,1.4", "width"},   {"dragon", 7, 60, "0.1", "0.5,1.4", "density"},
    {"hilbert", 3, 110, "0.06", "0.5,1.4", "density"}, {"gosper", 2, 260, "0.05", "0.5,1.3", "density"},
    {"sierpinski", 4, 80, "0.08", "0.5,1.4", "width"}, {"koch", 3, 120, "0.05", "0.5,1.4", "width"},
    {"", 3, 200, "0.12", "0.6,2.2", "width"},
};

ToneMode parse_tone(const std::string& text, const std::string& option, fx& threshold) {
  const std::string name = text.substr(0, text.find(':'));
  if (name == "threshold") {
    if (text.size() > name.size()) {
      threshold = parse_decimal_option(text.substr(name.size() + 1), option + " threshold level");
      if (threshold < fx{} || threshold > fx::from_int(1)) usage_error(option + ": threshold level must be in 0..1");
    }
    return ToneMode::threshold;
  }
  if (text.size() > name.size()) usage_error(option + ": only threshold takes a level: " + single_quoted(text));
  if (name == "none") return ToneMode::none;
  if (name == "width") return ToneMode::width;
  if (name == "color") return ToneMode::color;
  if (name == "density") return ToneMode::density;
  usage_error(option + ": expected none, width, color, density or threshold[:LEVEL], got " + single_quoted(text));
}

void parse_width(const std::string& text, const std::string& option, PenStyle& style) {
  const size_t comma = text.find(',');
  if (comma == std::string::npos) usage_error(option + ": expected MIN,MAX in pixels, got " + single_quoted(text));
  style.min_width = parse_decimal_option(text.substr(0, comma), option);
  style.max_width = parse_decimal_option(text.substr(comma + 1), option);
  if (style.min_width <= fx{} || style.max_width < style.min_width || style.max_width > fx::from_int(max_hatch_width))
    usage_error(option + ": need 0 < MIN <= MAX <= " + std::to_string(max_hatch_width) + ", got " + single_quoted(text));
}

}  // namespace

HatchOptionText with_motif_look(const HatchOptionText& given) {
  const MotifLook* look = &motif_looks[std::size(motif_looks) - 1];
  for (const MotifLook& l : motif_looks)
    if (given.motif == l.motif) look = &l;
  HatchOptionText t = given;
  if (t.order < 0) t.order = look->order;
  if (t.count == 0) t.count = look->count;
  if (t.motif_size.empty()) t.motif_size = look->size;
  if (t.width.empty()) t.width = look->width;
  if (t.tone.empty()) t.tone = look->tone;
  return t;
}

CLI::Option* add_hatch_options(CLI::App* cmd, HatchOptionText& t) {
  const HatchOptionNames n = t.names;
  const bool kiosk = n == HatchOptionNames::kiosk;
  // The kiosk paints only when --hatch names a motif; furrow hatch always does (gosper by default).
  CLI::Option* motif = cmd->add_option(name_of(motif_name, n), t.motif,
                                       kiosk ? "Paint this builtin motif (" + builtin_motif_list() +
                                                   ") over the object after it appears, a frame at a time; a "
                                                   "visitor's first stroke stops it"
                                             : builtin_motif_list() + ", or a motif file")
                           ->type_name(kiosk ? "MOTIF" : "NAME|FILE");
  if (!kiosk) motif->capture_default_str();
  const auto with_motif = [&](CLI::Option* o) { return kiosk ? o->needs(motif) : o; };
  with_motif(cmd->add_option(name_of(order_name, n), t.order,
                             "L-system order (a motif without rules repeats this many times; default: the motif's)")
                 ->check(CLI::Range(0, LSystem::max_order)));
  with_motif(cmd->add_option(name_of(count_name, n), t.count, "Motifs to paint (default: the motif's)")
                 ->check(CLI::Range(1, max_hatch_count)));
  with_motif(cmd->add_option(name_of(size_name, n), t.motif_size,
                             "Motif extent as a fraction of the model's larger side (default: the motif's)")
                 ->type_name("S"));
  with_motif(cmd->add_option(name_of(seed_name, n), t.seed, "Seed of the start points and the noise")->capture_default_str());
  with_motif(cmd->add_option(name_of(tone_name, n), t.tone,
                             "none | width | color | density | threshold[:LEVEL] from the normal-to-view angle "
                             "(default: the motif's)"));
  with_motif(cmd->add_flag(name_of(light_name, n), t.light, "Take the tone from the background's light instead of the view angle"));
  with_motif(cmd->add_option(name_of(reference_name, n), t.reference,
                             "Motif x axis: view-up (projected) or curvature (principal direction)")
                 ->capture_default_str());
  with_motif(cmd->add_option(name_of(rotation_name, n), t.rotation, "Degrees added to each motif's orientation")->capture_default_str());
  with_motif(cmd->add_option(name_of(jitter_name, n), t.rotation_jitter, "Each motif turned by up to +- this many degrees")
                 ->capture_default_str());
  with_motif(cmd->add_option(name_of(step_noise_name, n), t.step_noise, "Relative noise on each step's length (0.2 = +-20%)")
                 ->capture_default_str());
  with_motif(cmd->add_option(name_of(heading_noise_name, n), t.heading_noise, "Degrees of noise on the heading per step")
                 ->capture_default_str());
  with_motif(cmd->add_option(name_of(dash_name, n), t.dash, "Dash length (fraction of the model's side); 0 draws solid")
                 ->capture_default_str());
  with_motif(cmd->add_option(name_of(gap_name, n), t.gap, "Gap length between dashes (fraction of the model's side)")
                 ->capture_default_str());
  with_motif(cmd->add_option(name_of(color_name, n), t.color, "Ink colour")->type_name("RRGGBB")->capture_default_str());
  with_motif(cmd->add_option(name_of(width_name, n), t.width,
                             "Stroke width range in pixels (tone picks within it; default: the motif's)")
                 ->type_name("MIN,MAX"));
  return motif;
}

HatchParams resolve_hatch_params(const HatchOptionText& given, const Model& model) {
  const HatchOptionText t = with_motif_look(given);
  const auto name = [&](const OptionName& o) { return name_of(o, t.names); };
  HatchParams params;
  params.count = t.count;
  params.order = t.order;
  params.seed = t.seed;
  params.tone = parse_tone(t.tone, name(tone_name), params.threshold);
  params.tone_source = t.light ? ToneSource::light : ToneSource::view;
  if (t.reference == "view-up") params.reference = HatchReference::view_up;
  else if (t.reference == "curvature") params.reference = HatchReference::curvature;
  else usage_error(name(reference_name) + ": expected view-up or curvature, got " + single_quoted(t.reference));
  params.rotation = degrees_to_radians(parse_decimal_option(t.rotation, name(rotation_name)));
  params.rotation_jitter = degrees_to_radians(parse_decimal_option(t.rotation_jitter, name(jitter_name)));
  params.step_noise = parse_decimal_option(t.step_noise, name(step_noise_name));
  params.heading_noise = degrees_to_radians(parse_decimal_option(t.heading_noise, name(heading_noise_name)));
  params.style.color = parse_color(t.color, name(color_name));
  parse_width(t.width, name(width_name), params.style);
  // Sizes are fractions of the model's larger side, so one command suits every model.
  const fx side = model.larger_side();
  const fx fraction = parse_decimal_option(t.motif_size, name(size_name));
  if (fraction <= fx{} || fraction > fx::from_int(max_motif_fraction))
    usage_error(name(size_name) + ": must be in (0, " + std::to_string(max_motif_fraction) + "], got " + single_quoted(t.motif_size));
  params.motif_size = fraction * side;
  params.dash = parse_decimal_option(t.dash, name(dash_name)) * side;
  params.gap = parse_decimal_option(t.gap, name(gap_name)) * side;
  if (params.dash < fx{} || params.gap < fx{}) usage_error(name(dash_name) + "/" + name(gap_name) + ": must not be negative");
  return params;
}

void fit_hatch_to_view(HatchParams& params, const Model& model, const Camera& camera) {
  params.turtle.max_substep = turtle_step_for_view(model.field(), camera);
}

}  // namespace furrow::host
