// The pen settings as command-line options (--pressure-curve, --rotate, --left-handed and the
// rest of hal/settings), shared by furrow kiosk and furrow record.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <string>

#include "hal/settings/settings.hpp"

namespace furrow::host {

// Each given option's text lands in `values` under its settings key (left empty when not given).
// `drawing`: also the settings of what is drawn (the filters), for a command that draws.
inline void add_pen_setting_options(CLI::App* cmd, std::map<std::string, std::string>& values, bool drawing = false) {
  for (const hal::settings::OptionText& t : hal::settings::options) {
    if (t.drawing && !drawing) continue;
    std::string& value = values[std::string(t.key)];
    if (t.key == "left-handed") {
      auto* left = cmd->add_flag_callback("--left-handed", [&value] { value = "true"; }, std::string(t.help));
      cmd->add_flag_callback("--right-handed", [&value] { value = "false"; }, "Not left-handed (over the settings file)")
          ->excludes(left);
    } else {
      cmd->add_option("--" + std::string(t.key), value, std::string(t.help))->type_name(std::string(t.value_name));
    }
  }
}

}  // namespace furrow::host
