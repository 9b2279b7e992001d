// L-systems: the motifs the turtle paints (the paper's meander, Dragon, Hilbert, Gosper,
// Sierpinski arrowhead, and Koch), parsed from a small text format and expanded into turtle
// commands.
//
// Definition text. One statement per line (a ';' also ends a statement); '#' starts a comment
// that runs to the end of the line; blanks are ignored.
//
//     # Koch curve
//     name: koch
//     axiom: F
//     F -> F+F--F+F        a rule: one letter, "->" or "=", its replacement (may be empty)
//     angle: 60            degrees, decimals allowed (22.5), -360..360
//     order: 4             the default order (0 when absent: the axiom itself)
//
// Keys take ':' or '=' or just a blank before the value; "rule: F -> ..." is accepted too.
// Symbols: F and G draw one step forward, f moves one step without drawing, + turns by +angle
// (counter-clockwise seen from outside the surface, as Turtle::turn), - turns by -angle, | turns
// back, [ and ] push and pop the turtle state; other letters draw nothing and only steer the
// rewriting. (The paper calls + and - right and left turns: the same rotation seen on a screen
// whose y axis points down.) Brackets must balance within the axiom and within each rule.
//
// Expansion never builds the rewritten string. counts() gives the exact size of any order from
// the rules alone; LSystemWalker hands out the commands one at a time with one frame per order
// of memory (so painting can stop after any command and resume next frame); expand() fills a
// caller's buffer and refuses, with the size it would need, when the buffer is too small.
// Nothing here allocates, prints or reads a file.
#pragma once

#include <cstddef>
#include <cstdint>

#include "device/fixed/fixed.hpp"

namespace furrow {

enum class TurtleOp : uint8_t {
  draw,        // F, G
  move,        // f
  turn_left,   // +  (by +angle)
  turn_right,  // -  (by -angle)
  turn_back,   // |
  push,        // [
  pop,         // ]
};

struct TurtleCommand {
  TurtleOp op;
  char symbol;  // the symbol it came from
};

enum class LSystemErrorCode : uint8_t {
  ok,
  text_too_long,       // more than LSystem::max_text bytes
  unknown_statement,   // a line that is neither a key nor a rule
  unknown_key,         // a word that is not axiom, angle, order, name or rule
  duplicate_key,       // axiom, angle, order or name given twice
  missing_value,       // a key with nothing after it (an empty axiom included)
  bad_rule,            // a rule without "->" or "=" after its letter
  duplicate_rule,      // a second rule for the same letter
  bad_symbol,          // a character other than a letter, + - [ ] | in the axiom or a rule
  unbalanced_bracket,  // a ']' without its '[' or a '[' never closed
  too_many_symbols,    // axiom and rules together longer than LSystem::max_symbols
  bad_angle,           // not a decimal number
  angle_out_of_range,  // outside -360..360 degrees
  bad_order,           // not a whole number
  order_too_large,     // outside 0..LSystem::max_order
  bad_name,            // longer than LSystem::max_name or with a control character
  missing_axiom,       // the definition has no axiom
  missing_angle,       // the motif turns (+ or -) but names no angle
  expansion_too_long,  // the expansion has more commands than the limit allows
  unknown_motif,       // builtin_lsystem() got a name it does not know
  draws_nothing,       // the expansion at that order has no F, G or f: a turtle would stand still
  too_deep,            // brackets nest deeper than the interpreter's turtle-state stack
};

struct LSystemError {
  LSystemErrorCode code = LSystemErrorCode::ok;
  uint32_t line = 0;    // 1-based position in the definition text; 0 when the error is not
  uint32_t column = 0;  // about one place in it (a missing axiom, an expansion too long)
  uint32_t order = 0;   // expansion_too_long, draws_nothing, too_deep: the order asked for,
  uint64_t count = 0;   // the commands it expands to (saturated at UINT64_MAX), or the nesting depth,
  uint64_t limit = 0;   // and the limit
  explicit operator bool() const { return code != LSystemErrorCode::ok; }
};

const char* lsystem_error_text(LSystemErrorCode code);
// One line naming the place and the problem, e.g. "line 3, column 9: a character other than a
// letter, + - [ ] or | in a symbol string", written into `buf` (always terminated). Returns buf.
const char* describe(const LSystemError& e, char* buf, size_t size);

// Exact sizes of one order's expansion, saturated at UINT64_MAX.
struct LSystemCounts {
  uint64_t symbols = 0;   // length of the rewritten string
  uint64_t commands = 0;  // symbols that are turtle commands
  uint64_t draws = 0;     // F and G: drawn segments
  uint64_t moves = 0;     // f
  uint64_t max_depth = 0; // deepest [ nesting: the turtle-state stack the interpreter needs
};

class LSystem {
 public:
  static constexpr size_t max_text = 65536;
  static constexpr size_t max_symbols = 4096;  // axiom plus all replacements
  static constexpr int max_order = 32;
  static constexpr size_t max_name = 31;
  static constexpr int letters = 52;  // A-Z, a-z

  // Parses a definition; on error `out` is left unchanged and the error gives the place.
  static LSystemError parse(const char* text, size_t size, LSystem& out);

  fx angle_degrees() const { return angle_; }
  fx angle_radians() const;
  int default_order() const { return order_; }
  const char* name() const { return name_; }
  const char* axiom(size_t& length) const { length = axiom_len_; return symbols_ + axiom_start_; }
  // The replacement of `letter`, or nullptr when it has no rule.
  const char* rule(char letter, size_t& length) const;

  // Sizes of the order-n expansion, computed from the rules in O(n * rule length).
  LSystemCounts counts(int order) const;
  // Whether order n can be painted: order_too_large outside 0..max_order, expansion_too_long
  // (with the count) when it has more than `limit` commands, draws_nothing when it has no
  // draw or move command, too_deep (with the depth) when its brackets nest deeper than
  // `max_depth`, the stack of the interpreter that will walk it.
  LSystemError check(int order, uint64_t limit, uint64_t max_depth = UINT64_MAX) const;

 private:
  friend class LSystemWalker;
  struct Rule {
    uint16_t start = 0, length = 0;
    bool defined = false;
  };
  char symbols_[max_symbols] = {};
  uint16_t axiom_start_ = 0, axiom_len_ = 0, used_ = 0;
  Rule rules_[letters] = {};
  fx angle_{};
  int order_ = 0;
  char name_[max_name + 1] = {};
};

// Walks the commands of one order's expansion in order, holding one frame per level of
// rewriting. A letter whose expansion holds no command is skipped whole, so a call never does
// more than O(order * rule length) work, however many non-drawing symbols the string has.
class LSystemWalker {
 public:
  // Orders outside 0..LSystem::max_order are clamped; check() them first to report an error.
  // `sys` must outlive the walker.
  LSystemWalker(const LSystem& sys, int order);
  // The next command; false at the end (and on every later call).
  bool next(TurtleCommand& out);
  uint64_t emitted() const { return emitted_; }
  void restart();

 private:
  struct Frame {
    const char* symbols;
    uint16_t length, pos;
    uint8_t depth;  // rewritings still to apply to the symbols of this frame
  };
  const LSystem* sys_;
  int order_;
  uint64_t emits_commands_[LSystem::max_order + 1];  // bit per letter: its level-k expansion has a command
  Frame frames_[LSystem::max_order + 1];
  int top_ = -1;
  uint64_t emitted_ = 0;
};

// Writes the order-n expansion into out[0 .. count); when it has more than `capacity` commands
// nothing is written and the error is expansion_too_long with the count it needs.
LSystemError expand(const LSystem& sys, int order, TurtleCommand* out, size_t capacity, size_t& count);

// The builtin motifs: meander (the paper's F-F-F-F+F+F+F+F-, angle 90; it has no rules, so
// every order is the motif itself and the painter repeats it), dragon, hilbert, gosper,
// sierpinski (the arrowhead curve) and koch (the Koch curve, not the snowflake: one side, 4^n
// segments from (0, 0) to (3^n, 0)).
struct BuiltinMotif {
  const char* name;
  const char* definition;
};
const BuiltinMotif* builtin_motifs(size_t& count);
// Parses the builtin `name` (lower case) into `out`; unknown_motif if there is none.
LSystemError builtin_lsystem(const char* name, LSystem& out);

}  // namespace furrow
