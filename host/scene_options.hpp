// The options that choose a picture, defined once for every subcommand that makes one (render,
// hatch, kiosk): the model, the view, the image size, and the background's threads.
#pragma once

#include <string>

namespace CLI { class App; class Option; }

namespace furrow::host {

// --model SPEC (-m): its help lists the builtin models.
CLI::Option* add_model_option(CLI::App* cmd, std::string& spec);
// --view YAW,PITCH; empty: the model's own view.
CLI::Option* add_view_option(CLI::App* cmd, std::string& view);
// --size WxH, with `help` saying what the default is.
CLI::Option* add_size_option(CLI::App* cmd, std::string& size, const std::string& help);
// --threads N for the background renderer (0: one per core; the picture is the same).
CLI::Option* add_threads_option(CLI::App* cmd, int& threads);

inline constexpr int max_threads = 256;

}  // namespace furrow::host
