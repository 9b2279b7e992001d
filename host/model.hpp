// What a --model spec names: "builtin:NAME" (the analytic objects of device/volume, and
// builtin:head, the paper's scanned head compiled into the program), a .fvol file, or a point
// file (.off .obj .xyz .pwn .ply), built into a volume once and then taken from the user's cache.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "device/volume/volume.hpp"
#include "host/values.hpp"

namespace furrow::host {

// The paper's head: the kiosk's default object.
inline constexpr const char* default_model_spec = "builtin:head";
// The head faces a visitor from here (its scan looks along -x).
inline constexpr ViewAngles head_view{fx::from_int(-60), fx::from_int(10)};

class Model {
 public:
  // Throws CommandError naming the spec and the problem.
  static Model load(const std::string& spec);
  // Names load() accepts after "builtin:".
  static std::vector<std::string> builtin_names();
  const Field& field() const { return *field_; }
  const std::string& spec() const { return spec_; }
  bool is_builtin() const { return grid_ == nullptr; }
  // The view that shows this object best (a face from the front), used when none is given.
  ViewAngles preferred_view() const { return view_; }
  // The larger side of the object's box: motif sizes and dash lengths are fractions of it.
  fx larger_side() const;

 private:
  std::string spec_;
  ViewAngles view_ = default_view;
  const Field* field_ = nullptr;
  std::unique_ptr<VoxelGrid> grid_;  // on the heap so field_ stays valid when a Model moves
};

}  // namespace furrow::host
