#include "host/motif_file.hpp"

#include <unistd.h>

#include <sstream>

#include "files/files.hpp"
#include "host/commands.hpp"
#include "host/values.hpp"

namespace furrow::host {

namespace {

[[noreturn]] void lsystem_error(const std::string& name, const LSystemError& e) {
  char buf[256];
  throw CommandError(name + ": " + describe(e, buf, sizeof buf));
}

// False when the text is not a polyline at all (no "furrow-polyline" header); throws when it is
// one with a bad line.
bool parse_polyline(const std::string& path, const std::string& text, std::vector<PolylineStep>& out) {
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool header = false;
  const auto bad = [&](const std::string& problem) { throw CommandError(path + ":" + std::to_string(number) + ": " + problem); };
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string a, b, extra;
    if (!(words >> a)) continue;
    if (!header) {
      if (a != "furrow-polyline") return false;
      if (!(words >> b) || b != "1" || (words >> extra)) bad("unsupported polyline version (expected 'furrow-polyline 1')");
      header = true;
      continue;
    }
    fx turn, forward;
    if (!(words >> b) || (words >> extra) || !parse_decimal(a, turn) || !parse_decimal(b, forward))
      bad("expected 'TURN_DEGREES FORWARD'");
    if (forward < fx{}) bad("negative forward length");
    if (out.size() >= max_polyline_steps) bad("more than " + std::to_string(max_polyline_steps) + " steps");
    out.push_back({degrees_to_radians(turn), forward});
  }
  if (!header) return false;
  if (out.empty()) throw CommandError(path + ": polyline motif has no steps");
  return true;
}

}  // namespace

std::string builtin_motif_list() {
  size_t n = 0;
  const BuiltinMotif* m = builtin_motifs(n);
  std::string list;
  for (size_t i = 0; i < n; ++i) list += (i ? ", " : "") + std::string(m[i].name);
  return list;
}

Motif load_motif(const std::string& name, bool files_allowed) {
  Motif motif;
  motif.name = name;
  const LSystemError e = builtin_lsystem(name.c_str(), motif.lsystem);
  if (e.code != LSystemErrorCode::unknown_motif) {
    if (e) lsystem_error(name, e);
    return motif;
  }
  if (!files_allowed) throw CommandError(single_quoted(name) + " is not a builtin motif (" + builtin_motif_list() + ")");
  if (access(name.c_str(), R_OK) != 0)
    throw CommandError(name + ": not a builtin motif (" + builtin_motif_list() + ") nor a readable file");
  std::string text, error;
  if (!files::read_file(name, LSystem::max_text, text, error)) throw CommandError(error);
  return parse_motif_text(name, text);
}

Motif parse_motif_text(const std::string& name, const std::string& text) {
  Motif motif;
  motif.name = name;
  if (parse_polyline(name, text, motif.polyline)) return motif;
  const LSystemError e = LSystem::parse(text.data(), text.size(), motif.lsystem);
  if (e) lsystem_error(name, e);
  return motif;
}

void check_motif_order(const Motif& motif, int order) {
  if (motif.is_polyline()) return;
  const LSystemError e = motif.lsystem.check(order, max_motif_commands, HatchPainter::max_stack);
  if (e) lsystem_error(motif.name, e);
}

}  // namespace furrow::host
