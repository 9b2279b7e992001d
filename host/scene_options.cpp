#include "host/scene_options.hpp"

#include <CLI/CLI.hpp>

#include "host/model.hpp"
#include "host/values.hpp"

namespace furrow::host {

CLI::Option* add_model_option(CLI::App* cmd, std::string& spec) {
  std::string builtins;
  for (const std::string& name : Model::builtin_names()) builtins += "builtin:" + name + ", ";
  return cmd->add_option("-m,--model", spec,
                         builtins + "FILE.fvol, or a point file (.off .obj .xyz .pwn .ply: built once, then cached)")
      ->type_name("SPEC");
}

CLI::Option* add_view_option(CLI::App* cmd, std::string& view) {
  return cmd->add_option("--view", view,
                         "Camera yaw and pitch in degrees, decimals allowed (default: the model's own, " +
                             format_view(default_view) + " for the analytic objects, " + format_view(head_view) +
                             " for the head)")
      ->type_name("YAW,PITCH");
}

CLI::Option* add_size_option(CLI::App* cmd, std::string& size, const std::string& help) {
  return cmd->add_option("--size", size, help)->type_name("WxH");
}

CLI::Option* add_threads_option(CLI::App* cmd, int& threads) {
  return cmd->add_option("--threads", threads, "Background threads; 0: one per core (the picture is the same)")
      ->type_name("N")
      ->check(CLI::Range(0, max_threads).description(""))
      ->capture_default_str();
}

}  // namespace furrow::host
