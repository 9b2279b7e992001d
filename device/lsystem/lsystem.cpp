#include "device/lsystem/lsystem.hpp"

namespace furrow {
namespace {

using Code = LSystemErrorCode;

bool is_letter(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
int letter_index(char c) { return c >= 'a' ? 26 + (c - 'a') : c - 'A'; }
bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_constant(char c) { return c == '+' || c == '-' || c == '[' || c == ']' || c == '|'; }
bool is_command(char c) { return c == 'F' || c == 'G' || c == 'f' || is_constant(c); }

bool command_of(char c, TurtleCommand& out) {
  out.symbol = c;
  switch (c) {
    case 'F': case 'G': out.op = TurtleOp::draw; return true;
    case 'f': out.op = TurtleOp::move; return true;
    case '+': out.op = TurtleOp::turn_left; return true;
    case '-': out.op = TurtleOp::turn_right; return true;
    case '|': out.op = TurtleOp::turn_back; return true;
    case '[': out.op = TurtleOp::push; return true;
    case ']': out.op = TurtleOp::pop; return true;
    default: return false;
  }
}

uint64_t sat_add(uint64_t a, uint64_t b) { return a > UINT64_MAX - b ? UINT64_MAX : a + b; }

bool same_word(const char* s, size_t n, const char* word) {
  size_t i = 0;
  for (; i < n && word[i] != '\0'; ++i)
    if (s[i] != word[i]) return false;
  return i == n && word[i] == '\0';
}

// The statement being parsed: [begin, end) of the text, with its line and the column of begin.
struct Cursor {
  const char* text;
  size_t pos, end;
  uint32_t line;
  size_t line_start;

  uint32_t column(size_t at) const { return uint32_t(at - line_start + 1); }
  void skip_blanks() { while (pos < end && is_blank(text[pos])) ++pos; }
  bool at_end() const { return pos >= end; }
  char peek() const { return text[pos]; }
};

struct Parser {
  char* symbols;
  uint16_t& used;
  LSystemError err{};

  bool fail(Code code, const Cursor& c, size_t at) {
    err.code = code;
    err.line = c.line;
    err.column = c.column(at);
    return false;
  }

  // Reads a symbol string to the end of the statement into the symbol store.
  bool symbol_string(Cursor& c, uint16_t& start, uint16_t& length) {
    start = used;
    size_t depth = 0, outermost_open = 0;  // an unclosed '[' is reported at the outermost one
    for (; !c.at_end(); ++c.pos) {
      const char ch = c.peek();
      if (is_blank(ch)) continue;
      if (!is_letter(ch) && !is_constant(ch)) return fail(Code::bad_symbol, c, c.pos);
      if (ch == '[' && depth++ == 0) outermost_open = c.pos;
      if (ch == ']') {
        if (depth == 0) return fail(Code::unbalanced_bracket, c, c.pos);
        --depth;
      }
      if (used >= LSystem::max_symbols) return fail(Code::too_many_symbols, c, c.pos);
      symbols[used++] = ch;
    }
    if (depth != 0) return fail(Code::unbalanced_bracket, c, outermost_open);
    length = uint16_t(used - start);
    return true;
  }
};

// Parses "[+-]digits[.digits]" in degrees into the nearest fx.
bool parse_degrees(Cursor& c, fx& out, size_t& bad_at) {
  const char* t = c.text;
  const size_t value_at = c.pos;
  bool neg = false;
  if (!c.at_end() && (c.peek() == '+' || c.peek() == '-')) { neg = c.peek() == '-'; ++c.pos; }
  int64_t whole = 0, frac = 0, scale = 1;
  int digits = 0;
  while (!c.at_end() && is_digit(t[c.pos])) {
    if (whole < 100000) whole = whole * 10 + (t[c.pos] - '0');
    ++c.pos;
    ++digits;
  }
  if (!c.at_end() && t[c.pos] == '.') {
    ++c.pos;
    while (!c.at_end() && is_digit(t[c.pos])) {
      if (scale < 1000000000) { frac = frac * 10 + (t[c.pos] - '0'); scale *= 10; }
      ++c.pos;
      ++digits;
    }
  }
  c.skip_blanks();
  if (digits == 0 || !c.at_end()) { bad_at = digits == 0 ? value_at : c.pos; return false; }
  const int64_t n = whole * scale + frac;
  if (n > 360 * scale) { out = fx::max(); return true; }  // reported as out of range by the caller
  out = fx::ratio(neg ? -n : n, scale);
  return true;
}

}  // namespace

const char* lsystem_error_text(LSystemErrorCode code) {
  switch (code) {
    case Code::ok: return "no error";
    case Code::text_too_long: return "the definition is longer than 65536 bytes";
    case Code::unknown_statement: return "expected a key (axiom, angle, order, name) or a rule such as F -> F+F";
    case Code::unknown_key: return "unknown key (expected axiom, angle, order, name or rule)";
    case Code::duplicate_key: return "this key was already given";
    case Code::missing_value: return "the key has no value";
    case Code::bad_rule: return "a rule is one letter, then -> or =, then its replacement";
    case Code::duplicate_rule: return "a second rule for the same letter";
    case Code::bad_symbol: return "a character other than a letter, + - [ ] or | in a symbol string";
    case Code::unbalanced_bracket: return "unbalanced [ or ]";
    case Code::too_many_symbols: return "the axiom and rules hold more than 4096 symbols";
    case Code::bad_angle: return "the angle is not a number of degrees";
    case Code::angle_out_of_range: return "the angle is outside -360..360 degrees";
    case Code::bad_order: return "the order is not a whole number";
    case Code::order_too_large: return "the order is outside 0..32";
    case Code::bad_name: return "the name is longer than 31 characters or has a control character";
    case Code::missing_axiom: return "the definition has no axiom";
    case Code::missing_angle: return "the motif turns (+ or -) but gives no angle";
    case Code::expansion_too_long: return "the expansion has more commands than the limit";
    case Code::unknown_motif: return "no builtin motif of that name";
    case Code::draws_nothing: return "the motif draws nothing (no F, G or f in its expansion)";
    case Code::too_deep: return "brackets nest deeper than the turtle's stack";
  }
  return "unknown error";
}

namespace {
struct Writer {
  char* buf;
  size_t size, n = 0;
  void put(char c) { if (n + 1 < size) buf[n++] = c; }
  void str(const char* s) { while (*s) put(*s++); }
  void num(uint64_t v) {
    char d[24];
    int k = 0;
    do { d[k++] = char('0' + v % 10); v /= 10; } while (v != 0);
    while (k > 0) put(d[--k]);
  }
};
}  // namespace

const char* describe(const LSystemError& e, char* buf, size_t size) {
  if (size == 0) return buf;
  Writer w{buf, size};
  if (e.code == Code::expansion_too_long) {
    w.str("order ");
    w.num(e.order);
    w.str(" expands to ");
    if (e.count == UINT64_MAX) w.str("more than 18446744073709551615"); else w.num(e.count);
    w.str(" turtle commands, more than the limit of ");
    w.num(e.limit);
  } else if (e.code == Code::draws_nothing) {
    w.str("order ");
    w.num(e.order);
    w.str(" draws nothing: its expansion has no F, G or f");
  } else if (e.code == Code::too_deep) {
    w.str("order ");
    w.num(e.order);
    w.str(" nests brackets ");
    w.num(e.count);
    w.str(" deep, more than the turtle's stack of ");
    w.num(e.limit);
  } else {
    if (e.line != 0) {
      w.str("line ");
      w.num(e.line);
      w.str(", column ");
      w.num(e.column);
      w.str(": ");
    }
    w.str(lsystem_error_text(e.code));
    if (e.code == Code::unknown_motif) {
      size_t n = 0;
      const BuiltinMotif* m = builtin_motifs(n);
      w.str(" (");
      for (size_t i = 0; i < n; ++i) {
        if (i) w.str(", ");
        w.str(m[i].name);
      }
      w.put(')');
    }
  }
  buf[w.n] = '\0';
  return buf;
}

LSystemError LSystem::parse(const char* text, size_t size, LSystem& result) {
  LSystemError err{};
  if (size > max_text) { err.code = Code::text_too_long; return err; }
  LSystem sys;
  Parser p{sys.symbols_, sys.used_};
  bool have_axiom = false, have_angle = false, have_order = false, have_name = false;
  bool turns = false;

  uint32_t line = 1;
  size_t line_start = 0;
  size_t pos = 0;
  while (pos <= size) {
    // One statement: up to ';', '\n', a comment, or the end.
    size_t end = pos;
    while (end < size && text[end] != '\n' && text[end] != ';' && text[end] != '#') ++end;
    Cursor c{text, pos, end, line, line_start};
    size_t next = end;
    if (end < size && text[end] == '#')
      while (next < size && text[next] != '\n') ++next;

    c.skip_blanks();
    if (!c.at_end()) {
      const size_t word_at = c.pos;
      while (!c.at_end() && is_letter(c.peek())) ++c.pos;
      const size_t word_len = c.pos - word_at;
      const char* word = text + word_at;
      bool is_rule = word_len == 1;
      if (word_len == 0) { p.fail(Code::unknown_statement, c, word_at); return p.err; }
      if (!is_rule && same_word(word, word_len, "rule")) {
        // "rule: F -> ...": the letter follows.
        c.skip_blanks();
        if (!c.at_end() && (c.peek() == ':' || c.peek() == '=')) ++c.pos;
        c.skip_blanks();
        if (c.at_end() || !is_letter(c.peek()) || (c.pos + 1 < end && is_letter(text[c.pos + 1]))) {
          p.fail(Code::bad_rule, c, c.pos);
          return p.err;
        }
        ++c.pos;
        is_rule = true;
      }
      if (is_rule) {
        const size_t letter_at = c.pos - 1;
        const char letter = text[letter_at];
        c.skip_blanks();
        if (!c.at_end() && c.peek() == '-' && c.pos + 1 < end && text[c.pos + 1] == '>') c.pos += 2;
        else if (!c.at_end() && c.peek() == '=') c.pos += 1;
        else { p.fail(Code::bad_rule, c, c.pos); return p.err; }
        Rule& r = sys.rules_[letter_index(letter)];
        if (r.defined) { p.fail(Code::duplicate_rule, c, letter_at); return p.err; }
        const uint16_t before = sys.used_;
        if (!p.symbol_string(c, r.start, r.length)) return p.err;
        for (uint16_t i = before; i < sys.used_; ++i) turns |= sys.symbols_[i] == '+' || sys.symbols_[i] == '-';
        r.defined = true;
      } else {
        enum { axiom, angle, order, name } key;
        if (same_word(word, word_len, "axiom")) key = axiom;
        else if (same_word(word, word_len, "angle")) key = angle;
        else if (same_word(word, word_len, "order")) key = order;
        else if (same_word(word, word_len, "name")) key = name;
        else { p.fail(Code::unknown_key, c, word_at); return p.err; }
        bool& have = key == axiom ? have_axiom : key == angle ? have_angle : key == order ? have_order : have_name;
        if (have) { p.fail(Code::duplicate_key, c, word_at); return p.err; }
        have = true;
        c.skip_blanks();
        if (!c.at_end() && (c.peek() == ':' || c.peek() == '=')) ++c.pos;
        c.skip_blanks();
        if (c.at_end()) { p.fail(Code::missing_value, c, word_at); return p.err; }
        const size_t value_at = c.pos;
        if (key == axiom) {
          if (!p.symbol_string(c, sys.axiom_start_, sys.axiom_len_)) return p.err;
          for (uint16_t i = 0; i < sys.axiom_len_; ++i) {
            const char ch = sys.symbols_[sys.axiom_start_ + i];
            turns |= ch == '+' || ch == '-';
          }
        } else if (key == angle) {
          size_t bad_at = 0;
          fx deg;
          if (!parse_degrees(c, deg, bad_at)) { p.fail(Code::bad_angle, c, bad_at); return p.err; }
          if (deg > fx::from_int(360) || deg < fx::from_int(-360)) { p.fail(Code::angle_out_of_range, c, value_at); return p.err; }
          sys.angle_ = deg;
        } else if (key == order) {
          int64_t v = 0;
          while (!c.at_end() && is_digit(c.peek())) { if (v <= max_order) v = v * 10 + (c.peek() - '0'); ++c.pos; }
          const size_t digits_end = c.pos;
          c.skip_blanks();
          if (digits_end == value_at || !c.at_end()) { p.fail(Code::bad_order, c, c.at_end() ? value_at : c.pos); return p.err; }
          if (v > max_order) { p.fail(Code::order_too_large, c, value_at); return p.err; }
          sys.order_ = int(v);
        } else {
          size_t last = c.end;
          while (last > c.pos && is_blank(text[last - 1])) --last;
          if (last - c.pos > max_name) { p.fail(Code::bad_name, c, value_at); return p.err; }
          for (size_t i = c.pos; i < last; ++i) {
            const unsigned char ch = static_cast<unsigned char>(text[i]);
            if (ch < 0x20 || ch == 0x7f) { p.fail(Code::bad_name, c, i); return p.err; }
            sys.name_[i - c.pos] = char(ch);
          }
        }
      }
    }
    if (next >= size) break;
    if (text[next] == '\n') { ++line; line_start = next + 1; }
    pos = next + 1;
  }
  if (!have_axiom) { err.code = Code::missing_axiom; return err; }
  if (turns && !have_angle) { err.code = Code::missing_angle; return err; }

  result = sys;
  return err;
}

fx LSystem::angle_radians() const {
  // degrees * pi / 180 with pi in Q30: one rounding.
  return fx::ratio(int64_t(angle_.raw) * q30_pi, int64_t(180) << 46);
}

const char* LSystem::rule(char letter, size_t& length) const {
  length = 0;
  if (!is_letter(letter)) return nullptr;
  const Rule& r = rules_[letter_index(letter)];
  if (!r.defined) return nullptr;
  length = r.length;
  return symbols_ + r.start;
}

LSystemCounts LSystem::counts(int order) const {
  if (order < 0) order = 0;
  if (order > max_order) order = max_order;
  // Per letter, the counts of its level-k expansion (level 0: the letter itself).
  LSystemCounts level[letters], next[letters];
  for (int i = 0; i < letters; ++i) {
    const char ch = char(i < 26 ? 'A' + i : 'a' + (i - 26));
    level[i] = {1, is_command(ch) ? 1u : 0u, (ch == 'F' || ch == 'G') ? 1u : 0u, ch == 'f' ? 1u : 0u, 0};
  }
  auto scan = [&](const char* s, size_t n, const LSystemCounts* lv) {
    LSystemCounts t{};
    uint64_t depth = 0;
    for (size_t k = 0; k < n; ++k) {
      const char ch = s[k];
      if (is_letter(ch)) {
        const LSystemCounts& sub = lv[letter_index(ch)];
        t.symbols = sat_add(t.symbols, sub.symbols);
        t.commands = sat_add(t.commands, sub.commands);
        t.draws = sat_add(t.draws, sub.draws);
        t.moves = sat_add(t.moves, sub.moves);
        if (depth + sub.max_depth > t.max_depth) t.max_depth = depth + sub.max_depth;
      } else {
        t.symbols = sat_add(t.symbols, 1);
        t.commands = sat_add(t.commands, 1);
        if (ch == '[' && ++depth > t.max_depth) t.max_depth = depth;
        if (ch == ']') --depth;
      }
    }
    return t;
  };
  for (int k = 0; k < order; ++k) {
    for (int i = 0; i < letters; ++i) {
      const Rule& r = rules_[i];
      next[i] = r.defined ? scan(symbols_ + r.start, r.length, level) : level[i];
    }
    for (int i = 0; i < letters; ++i) level[i] = next[i];
  }
  return scan(symbols_ + axiom_start_, axiom_len_, level);
}

LSystemError LSystem::check(int order, uint64_t limit, uint64_t max_depth) const {
  LSystemError e{};
  if (order < 0 || order > max_order) {
    e.code = Code::order_too_large;
    return e;
  }
  const LSystemCounts c = counts(order);
  e.order = uint32_t(order);
  if (c.commands > limit) {
    e.code = Code::expansion_too_long;
    e.count = c.commands;
    e.limit = limit;
  } else if (c.draws == 0 && c.moves == 0) {
    e.code = Code::draws_nothing;
  } else if (c.max_depth > max_depth) {
    e.code = Code::too_deep;
    e.count = c.max_depth;
    e.limit = max_depth;
  }
  return e;
}

LSystemWalker::LSystemWalker(const LSystem& sys, int order)
    : sys_(&sys), order_(order < 0 ? 0 : (order > LSystem::max_order ? LSystem::max_order : order)) {
  uint64_t level = 0;
  for (int i = 0; i < LSystem::letters; ++i) {
    const char ch = char(i < 26 ? 'A' + i : 'a' + (i - 26));
    if (is_command(ch)) level |= uint64_t(1) << i;
  }
  emits_commands_[0] = level;
  for (int k = 1; k <= order_; ++k) {
    uint64_t next = 0;
    for (int i = 0; i < LSystem::letters; ++i) {
      const LSystem::Rule& r = sys.rules_[i];
      bool any = false;
      if (!r.defined) {
        any = (level >> i) & 1;
      } else {
        for (uint16_t j = 0; j < r.length && !any; ++j) {
          const char ch = sys.symbols_[r.start + j];
          any = is_letter(ch) ? ((level >> letter_index(ch)) & 1) != 0 : true;
        }
      }
      if (any) next |= uint64_t(1) << i;
    }
    emits_commands_[k] = level = next;
  }
  restart();
}

void LSystemWalker::restart() {
  top_ = 0;
  frames_[0] = {sys_->symbols_ + sys_->axiom_start_, sys_->axiom_len_, 0, uint8_t(order_)};
  emitted_ = 0;
}

bool LSystemWalker::next(TurtleCommand& out) {
  while (top_ >= 0) {
    Frame& f = frames_[top_];
    if (f.pos >= f.length) {
      --top_;
      continue;
    }
    const char ch = f.symbols[f.pos++];
    if (is_letter(ch) && f.depth > 0) {
      const LSystem::Rule& r = sys_->rules_[letter_index(ch)];
      if (r.defined) {
        if ((emits_commands_[f.depth] >> letter_index(ch)) & 1)
          frames_[++top_] = {sys_->symbols_ + r.start, r.length, 0, uint8_t(f.depth - 1)};
        continue;
      }
    }
    if (command_of(ch, out)) {
      ++emitted_;
      return true;
    }
  }
  return false;
}

LSystemError expand(const LSystem& sys, int order, TurtleCommand* out, size_t capacity, size_t& count) {
  count = 0;
  // Only the size matters here: an expansion that draws nothing still expands.
  const LSystemError e = sys.check(order, capacity);
  if (e.code == LSystemErrorCode::order_too_large || e.code == LSystemErrorCode::expansion_too_long) return e;
  LSystemWalker w(sys, order);
  TurtleCommand c;
  while (count < capacity && w.next(c)) out[count++] = c;
  return LSystemError{};
}

namespace {
constexpr BuiltinMotif kBuiltins[] = {
    {"meander", "name: meander\naxiom: F-F-F-F+F+F+F+F-\nangle: 90\norder: 0\n"},
    {"dragon", "name: dragon\naxiom: FX\nX -> X+YF+\nY -> -FX-Y\nangle: 90\norder: 10\n"},
    {"hilbert", "name: hilbert\naxiom: A\nA -> +BF-AFA-FB+\nB -> -AF+BFB+FA-\nangle: 90\norder: 5\n"},
    {"gosper", "name: gosper\naxiom: F\nF -> F-G--G+F++FF+G-\nG -> +F-GG--G-F++F+G\nangle: 60\norder: 4\n"},
    {"sierpinski", "name: sierpinski\naxiom: F\nF -> G-F-G\nG -> F+G+F\nangle: 60\norder: 6\n"},
    {"koch", "name: koch\naxiom: F\nF -> F+F--F+F\nangle: 60\norder: 4\n"},
};
}  // namespace

const BuiltinMotif* builtin_motifs(size_t& count) {
  count = sizeof(kBuiltins) / sizeof(kBuiltins[0]);
  return kBuiltins;
}

LSystemError builtin_lsystem(const char* name, LSystem& out) {
  for (const BuiltinMotif& m : kBuiltins) {
    if (name == nullptr) break;
    size_t n = 0;
    while (m.name[n] != '\0' && name[n] == m.name[n]) ++n;
    if (m.name[n] == '\0' && name[n] == '\0') {
      size_t len = 0;
      while (m.definition[len] != '\0') ++len;
      return LSystem::parse(m.definition, len, out);
    }
  }
  LSystemError e{};
  e.code = Code::unknown_motif;
  return e;
}

}  // namespace furrow
