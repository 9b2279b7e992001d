// L-systems: the parser (forms, errors with their place), the expansion (counts, walker, buffer,
// limits), and every builtin motif drawn by a small exact planar turtle and held to the known
// facts of its curve.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

// cmocka 1.1 declares most of its API without C linkage.
extern "C" {
#include <cmocka.h>
}

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "device/lsystem/lsystem.hpp"

using namespace furrow;

namespace {

LSystem parse_ok(const std::string& text) {
  LSystem sys;
  const LSystemError e = LSystem::parse(text.data(), text.size(), sys);
  if (e) {
    char buf[200];
    fail_msg("parse failed: %s\n%s", describe(e, buf, sizeof buf), text.c_str());
  }
  return sys;
}

LSystem builtin(const char* name) {
  LSystem sys;
  const LSystemError e = builtin_lsystem(name, sys);
  if (e) fail_msg("builtin %s: %s", name, lsystem_error_text(e.code));
  return sys;
}

// ---------------------------------------------------------------------------------------------
// An exact planar turtle on a lattice: the square lattice for 90 degrees, the triangular lattice
// (basis (1, 0) and (1/2, sqrt 3/2)) for 60 degrees. Positions stay integers, so "visits every
// cell once" and "never repeats an edge" are exact checks.

struct P {
  int64_t x, y;
  bool operator==(const P&) const = default;
  auto operator<=>(const P&) const = default;
};

struct Walk {
  std::vector<P> vertices;                 // start, then the end of every step (drawn or not)
  std::vector<std::pair<P, P>> segments;   // drawn steps
  P end{};
  int heading = 0;  // in units of the angle
  size_t max_stack = 0;
  uint64_t commands = 0, moves = 0;
};

Walk lattice_walk(const LSystem& sys, int order, int headings) {
  assert_true(headings == 4 || headings == 6);
  assert_int_equal(sys.angle_degrees().raw, fx::from_int(360 / headings).raw);
  static const P d4[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  static const P d6[6] = {{1, 0}, {0, 1}, {-1, 1}, {-1, 0}, {0, -1}, {1, -1}};
  const P* dir = headings == 4 ? d4 : d6;
  Walk w;
  struct State { P p; int h; };
  State s{{0, 0}, 0};
  std::vector<State> stack;
  w.vertices.push_back(s.p);
  LSystemWalker walker(sys, order);
  TurtleCommand c;
  while (walker.next(c)) {
    ++w.commands;
    switch (c.op) {
      case TurtleOp::draw:
      case TurtleOp::move: {
        const P q{s.p.x + dir[s.h].x, s.p.y + dir[s.h].y};
        if (c.op == TurtleOp::draw) w.segments.push_back({s.p, q}); else ++w.moves;
        s.p = q;
        w.vertices.push_back(q);
        break;
      }
      case TurtleOp::turn_left: s.h = (s.h + 1) % headings; break;
      case TurtleOp::turn_right: s.h = (s.h + headings - 1) % headings; break;
      case TurtleOp::turn_back: s.h = (s.h + headings / 2) % headings; break;
      case TurtleOp::push: stack.push_back(s); w.max_stack = std::max(w.max_stack, stack.size()); break;
      case TurtleOp::pop: assert_false(stack.empty()); s = stack.back(); stack.pop_back(); break;
    }
  }
  assert_true(stack.empty());
  assert_int_equal(walker.emitted(), w.commands);
  w.end = s.p;
  w.heading = s.h;
  return w;
}

size_t distinct_edges(const std::vector<std::pair<P, P>>& segments) {
  std::vector<std::pair<P, P>> e;
  for (auto [a, b] : segments) e.push_back(a < b ? std::make_pair(a, b) : std::make_pair(b, a));
  std::sort(e.begin(), e.end());
  return size_t(std::unique(e.begin(), e.end()) - e.begin());
}

uint64_t ipow(uint64_t b, int n) {
  uint64_t r = 1;
  while (n-- > 0) r *= b;
  return r;
}

// ---------------------------------------------------------------------------------------------
// Builtin motifs against the facts of their curves.

void test_builtin_names(void**) {
  size_t n = 0;
  const BuiltinMotif* m = builtin_motifs(n);
  const char* want[] = {"meander", "dragon", "hilbert", "gosper", "sierpinski", "koch"};
  assert_int_equal(n, 6);
  for (const char* name : want) {
    bool found = false;
    for (size_t i = 0; i < n; ++i) found |= std::strcmp(m[i].name, name) == 0;
    assert_true(found);
    LSystem sys;
    assert_false(bool(builtin_lsystem(name, sys)));
    assert_string_equal(sys.name(), name);
  }
  LSystem sys;
  assert_int_equal(int(builtin_lsystem("dragonn", sys).code), int(LSystemErrorCode::unknown_motif));
  assert_int_equal(int(builtin_lsystem("", sys).code), int(LSystemErrorCode::unknown_motif));
  assert_int_equal(int(builtin_lsystem("Dragon", sys).code), int(LSystemErrorCode::unknown_motif));
  assert_int_equal(int(builtin_lsystem(nullptr, sys).code), int(LSystemErrorCode::unknown_motif));
  // The message names every builtin, from the table itself.
  LSystemError unknown;
  unknown.code = LSystemErrorCode::unknown_motif;
  char text[256];
  describe(unknown, text, sizeof text);
  size_t count = 0;
  const BuiltinMotif* table = builtin_motifs(count);
  for (size_t i = 0; i < count; ++i) assert_non_null(strstr(text, table[i].name));
}

void test_meander(void**) {
  const LSystem sys = builtin("meander");
  // The paper's motif at 90 degrees: two unit squares side by side, drawn as one closed path
  // that runs along their shared side twice and ends where and as it started. It has no rules,
  // so every order is the motif itself.
  for (int order = 0; order <= 5; ++order) {
    const Walk w = lattice_walk(sys, order, 4);
    assert_int_equal(w.segments.size(), 8);
    assert_int_equal(sys.counts(order).draws, 8);
    assert_true(w.end == (P{0, 0}));
    assert_int_equal(w.heading, 0);
    assert_int_equal(distinct_edges(w.segments), 7);
    std::vector<P> v = w.vertices;
    std::sort(v.begin(), v.end());
    assert_int_equal(std::unique(v.begin(), v.end()) - v.begin(), 6);
    int64_t x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    for (const P& p : w.vertices) { x0 = std::min(x0, p.x); x1 = std::max(x1, p.x); y0 = std::min(y0, p.y); y1 = std::max(y1, p.y); }
    assert_int_equal(x1 - x0, 2);  // 2 x 1 cells
    assert_int_equal(y1 - y0, 1);
  }
}

void test_hilbert(void**) {
  const LSystem sys = builtin("hilbert");
  for (int n = 1; n <= 7; ++n) {
    const Walk w = lattice_walk(sys, n, 4);
    const int64_t side = int64_t(1) << n;
    assert_int_equal(w.segments.size(), ipow(4, n) - 1);
    assert_int_equal(sys.counts(n).draws, ipow(4, n) - 1);
    // Every cell of the 2^n x 2^n grid exactly once, from one corner to the next along x.
    std::vector<P> v = w.vertices;
    for (const P& p : v) assert_true(p.x >= 0 && p.x < side && p.y >= 0 && p.y < side);
    std::sort(v.begin(), v.end());
    assert_int_equal(std::unique(v.begin(), v.end()) - v.begin(), side * side);
    assert_true(w.vertices.front() == (P{0, 0}));
    assert_true(w.end == (P{side - 1, 0}));
  }
}

void test_dragon(void**) {
  const LSystem sys = builtin("dragon");
  int64_t ex = 1, ey = 0;  // (1 + i)^n
  for (int n = 0; n <= 16; ++n) {
    const Walk w = lattice_walk(sys, n, 4);
    assert_int_equal(w.segments.size(), uint64_t(1) << n);
    assert_int_equal(sys.counts(n).draws, uint64_t(1) << n);
    assert_int_equal(distinct_edges(w.segments), w.segments.size());  // never the same edge twice
    assert_true(w.end == (P{ex, ey}));  // |end| = sqrt(2)^n at n * 45 degrees
    const int64_t nx = ex - ey, ny = ex + ey;
    ex = nx;
    ey = ny;
  }
}

void test_gosper(void**) {
  const LSystem sys = builtin("gosper");
  // On the triangular lattice the order-1 piece goes from 0 to 3 - w (w = e^(i pi/3)): length
  // sqrt 7, turned by -19.1 degrees; order n ends at (3 - w)^n (w^2 = w - 1).
  int64_t ea = 1, eb = 0;
  for (int n = 0; n <= 5; ++n) {
    const Walk w = lattice_walk(sys, n, 6);
    assert_int_equal(w.segments.size(), ipow(7, n));
    assert_int_equal(sys.counts(n).draws, ipow(7, n));
    assert_int_equal(distinct_edges(w.segments), w.segments.size());
    assert_true(w.end == (P{ea, eb}));
    assert_int_equal(w.heading, 0);
    // (a + b w)(3 - w) = 3a + (3b - a) w - b w^2 = (3a + b) + (2b - a) w
    const int64_t na = 3 * ea + eb, nb = 2 * eb - ea;
    ea = na;
    eb = nb;
    assert_int_equal(ea * ea + ea * eb + eb * eb, int64_t(ipow(7, n + 1)));  // |end|^2 = 7^(n+1)
  }
}

void test_sierpinski(void**) {
  const LSystem sys = builtin("sierpinski");
  for (int n = 0; n <= 9; ++n) {
    const Walk w = lattice_walk(sys, n, 6);
    const int64_t side = int64_t(1) << n;
    assert_int_equal(w.segments.size(), ipow(3, n));
    assert_int_equal(sys.counts(n).draws, ipow(3, n));
    assert_int_equal(distinct_edges(w.segments), w.segments.size());
    // Across the triangle of side 2^n: along the start heading for even n, turned by -60
    // degrees for odd n.
    assert_true(w.end == (n % 2 == 0 ? P{side, 0} : P{side, -side}));
  }
}

void test_koch(void**) {
  const LSystem sys = builtin("koch");
  for (int n = 0; n <= 7; ++n) {
    const Walk w = lattice_walk(sys, n, 6);
    assert_int_equal(w.segments.size(), ipow(4, n));
    assert_int_equal(sys.counts(n).draws, ipow(4, n));
    assert_int_equal(distinct_edges(w.segments), w.segments.size());
    assert_true(w.end == (P{int64_t(ipow(3, n)), 0}));  // the curve, not the snowflake
    assert_int_equal(w.heading, 0);
    for (const P& p : w.vertices) assert_true(p.y >= 0);  // every bump on the + side
  }
}

void test_symbols(void**) {
  // Each symbol's command, and the moves they make: F[+F]F|fF at 90 degrees goes east, pushes,
  // draws one north, pops back, draws east, turns back, moves west without drawing, draws west.
  const LSystem sys = parse_ok("axiom: F[+F]F|fF-G X\nangle: 90");
  const TurtleOp want[] = {TurtleOp::draw, TurtleOp::push, TurtleOp::turn_left, TurtleOp::draw, TurtleOp::pop,
                           TurtleOp::draw, TurtleOp::turn_back, TurtleOp::move, TurtleOp::draw,
                           TurtleOp::turn_right, TurtleOp::draw};
  TurtleCommand buf[16];
  size_t n = 0;
  assert_false(bool(expand(sys, 0, buf, 16, n)));
  assert_int_equal(n, sizeof want / sizeof want[0]);  // X draws nothing and is no command
  for (size_t i = 0; i < n; ++i) assert_int_equal(int(buf[i].op), int(want[i]));
  const Walk w = lattice_walk(parse_ok("axiom: F[+F]F|fF\nangle: 90"), 0, 4);
  const std::vector<std::pair<P, P>> drawn = {{{0, 0}, {1, 0}}, {{1, 0}, {1, 1}}, {{1, 0}, {2, 0}}, {{1, 0}, {0, 0}}};
  assert_true(w.segments == drawn);
  assert_int_equal(w.moves, 1);
  assert_true(w.end == (P{0, 0}));
  assert_int_equal(w.heading, 2);
  assert_int_equal(w.max_stack, 1);
}

// ---------------------------------------------------------------------------------------------
// Expansion: counts, walker and buffer agree with a plain string rewriting done here.

std::string rewrite(const LSystem& sys, int order) {
  size_t n = 0;
  const char* a = sys.axiom(n);
  std::string s(a, n);
  for (int k = 0; k < order; ++k) {
    std::string t;
    for (char c : s) {
      size_t len = 0;
      const char* r = sys.rule(c, len);
      if (r) t.append(r, len); else t.push_back(c);
    }
    s.swap(t);
  }
  return s;
}

bool is_command_char(char c) { return std::strchr("FGf+-|[]", c) != nullptr; }

void check_against_rewriting(const LSystem& sys, int order) {
  const std::string s = rewrite(sys, order);
  const LSystemCounts c = sys.counts(order);
  uint64_t commands = 0, draws = 0, moves = 0, depth = 0, max_depth = 0;
  std::string stream;
  for (char ch : s) {
    if (!is_command_char(ch)) continue;
    ++commands;
    stream.push_back(ch);
    draws += ch == 'F' || ch == 'G';
    moves += ch == 'f';
    if (ch == '[') max_depth = std::max(max_depth, ++depth);
    if (ch == ']') --depth;
  }
  assert_int_equal(c.symbols, s.size());
  assert_int_equal(c.commands, commands);
  assert_int_equal(c.draws, draws);
  assert_int_equal(c.moves, moves);
  assert_int_equal(c.max_depth, max_depth);

  std::string walked;
  LSystemWalker w(sys, order);
  TurtleCommand cmd;
  while (w.next(cmd)) walked.push_back(cmd.symbol);
  assert_false(w.next(cmd));  // stays at the end
  assert_true(walked == stream);
  w.restart();
  std::string again;
  while (w.next(cmd)) again.push_back(cmd.symbol);
  assert_true(again == stream);

  std::vector<TurtleCommand> buf(commands + 1);
  size_t count = 0;
  assert_false(bool(expand(sys, order, buf.data(), commands, count)));  // exactly enough room
  assert_int_equal(count, commands);
  for (size_t i = 0; i < count; ++i) assert_int_equal(buf[i].symbol, stream[i]);
  if (commands > 0) {
    buf[0].symbol = '?';
    const LSystemError e = expand(sys, order, buf.data(), commands - 1, count);  // one short
    assert_int_equal(int(e.code), int(LSystemErrorCode::expansion_too_long));
    assert_int_equal(e.count, commands);
    assert_int_equal(count, 0);
    assert_int_equal(buf[0].symbol, '?');  // nothing written
  }
}

void test_expansion_matches_rewriting(void**) {
  size_t n = 0;
  const BuiltinMotif* m = builtin_motifs(n);
  for (size_t i = 0; i < n; ++i)
    for (int order = 0; order <= 4; ++order) check_against_rewriting(builtin(m[i].name), order);
  // Branching, non-drawing letters, f, |, empty replacements, rules that never draw.
  const char* systems[] = {
      "axiom: X\nX -> F+[[X]-X]-F[-FX]+X\nF -> FF\nangle: 25",
      "axiom: F[+F]F|fF\nangle: 90",
      "axiom: AB\nA -> [fA]B\nB -> |A\nangle: 45",
      "axiom: XFY\nX -> \nY -> YY\nangle: 30",
      "axiom: Q\nQ -> QQR\nR -> [[]]\nangle: 10",
  };
  for (const char* text : systems) {
    const LSystem sys = parse_ok(text);
    for (int order = 0; order <= 6; ++order) check_against_rewriting(sys, order);
  }
}

void test_limits(void**) {
  const LSystem dragon = builtin("dragon");
  const uint64_t limit = uint64_t(1) << 22;
  LSystemError e = dragon.check(30, limit);
  assert_int_equal(int(e.code), int(LSystemErrorCode::expansion_too_long));
  assert_int_equal(e.order, 30);
  assert_int_equal(e.limit, limit);
  assert_true(e.count > (uint64_t(1) << 30));  // 2^30 draws plus the turns
  assert_int_equal(dragon.counts(30).draws, uint64_t(1) << 30);
  char buf[160];
  assert_string_equal(describe(e, buf, sizeof buf),
                      ("order 30 expands to " + std::to_string(e.count) +
                       " turtle commands, more than the limit of 4194304").c_str());
  assert_false(bool(dragon.check(20, limit)));
  e = dragon.check(33, limit);
  assert_int_equal(int(e.code), int(LSystemErrorCode::order_too_large));
  e = dragon.check(-1, limit);
  assert_int_equal(int(e.code), int(LSystemErrorCode::order_too_large));
  assert_non_null(std::strstr(describe(e, buf, sizeof buf), "outside 0..32"));

  // A motif that would leave the turtle standing is refused at the order that shows it, and so
  // is one whose brackets nest deeper than the painter's stack; both still expand.
  const LSystem idle = parse_ok("A -> B; B -> A; axiom: A");
  e = idle.check(3, limit);
  assert_int_equal(int(e.code), int(LSystemErrorCode::draws_nothing));
  assert_string_equal(describe(e, buf, sizeof buf), "order 3 draws nothing: its expansion has no F, G or f");
  const LSystem hilbert = builtin("hilbert");
  assert_int_equal(int(hilbert.check(0, limit).code), int(LSystemErrorCode::draws_nothing));  // just "A"
  assert_false(bool(hilbert.check(1, limit)));
  std::string deep = "axiom: ";
  for (int i = 0; i < 70; ++i) deep += "F[";
  deep += "F";
  for (int i = 0; i < 70; ++i) deep += "]";
  const LSystem nested = parse_ok(deep.c_str());
  e = nested.check(0, limit, 64);
  assert_int_equal(int(e.code), int(LSystemErrorCode::too_deep));
  assert_int_equal(e.count, 70);
  assert_string_equal(describe(e, buf, sizeof buf), "order 0 nests brackets 70 deep, more than the turtle's stack of 64");
  assert_false(bool(nested.check(0, limit, 70)));
  std::vector<TurtleCommand> all(512);
  size_t n = 0;
  assert_false(bool(expand(idle, 3, all.data(), all.size(), n)));
  assert_int_equal(n, 0);
  assert_false(bool(expand(nested, 0, all.data(), all.size(), n)));
  assert_int_equal(n, 71 + 140);

  // 4^32 draws overflow 64 bits: the count saturates instead of wrapping.
  const LSystem koch = builtin("koch");
  assert_int_equal(koch.counts(32).draws, UINT64_MAX);
  e = koch.check(32, limit);
  assert_int_equal(e.count, UINT64_MAX);
  assert_non_null(std::strstr(describe(e, buf, sizeof buf), "more than 18446744073709551615"));
  std::vector<TurtleCommand> small(16);
  size_t count = 99;
  assert_true(bool(expand(koch, 32, small.data(), small.size(), count)));
  assert_int_equal(count, 0);

  // 2^32 letters that draw nothing: the walker skips them whole instead of looping for minutes.
  const LSystem empty = parse_ok("axiom: X\nX -> XX");
  assert_int_equal(empty.counts(32).symbols, uint64_t(1) << 32);
  assert_int_equal(empty.counts(32).commands, 0);
  LSystemWalker w(empty, 32);
  TurtleCommand cmd;
  assert_false(w.next(cmd));
  // A single command at the far end of 2^31 silent letters.
  const LSystem needle = parse_ok("axiom: XF\nX -> XX");
  LSystemWalker w2(needle, 31);
  assert_true(w2.next(cmd));
  assert_int_equal(cmd.symbol, 'F');
  assert_false(w2.next(cmd));
  // Walking a huge expansion is incremental: the first commands come at once.
  LSystemWalker w3(dragon, 32);
  for (int i = 0; i < 1000; ++i) assert_true(w3.next(cmd));
  assert_int_equal(w3.emitted(), 1000);
}

// ---------------------------------------------------------------------------------------------
// The parser.

void test_parse_forms(void**) {
  // "->" and "=", "rule:" prefix, ';' separators, comments (which may hold ';'), CRLF, blanks.
  const std::string forms[] = {
      "axiom: F\nF -> F+F--F+F\nangle: 60\norder: 3",
      "axiom=F\nF=F+F--F+F\nangle=60\norder=3",
      "axiom F ; rule: F -> F + F - - F + F ; angle 60 ; order 3",
      "# Koch\n\n  axiom :  F   # the start\r\n\tF->F+F--F+F\r\nangle : 60.0\r\norder: 3\r\n# ; -> nothing here\n",
      "rule F = F+F--F+F;axiom:F;order:3;angle:+60",
  };
  const std::string ref = rewrite(builtin("koch"), 3);
  for (const std::string& text : forms) {
    const LSystem sys = parse_ok(text);
    assert_int_equal(sys.default_order(), 3);
    assert_int_equal(sys.angle_degrees().raw, fx::from_int(60).raw);
    assert_true(rewrite(sys, 3) == ref);
  }
  // Decimal and negative angles to the nearest fx; no angle needed when nothing turns.
  assert_int_equal(parse_ok("axiom: F+F\nangle: 22.5").angle_degrees().raw, fx::ratio(45, 2).raw);
  assert_int_equal(parse_ok("axiom: F+F\nangle: -7.25").angle_degrees().raw, fx::ratio(-29, 4).raw);
  assert_int_equal(parse_ok("axiom: F+F\nangle: 0.00001").angle_degrees().raw, 1);  // 0.655 ulp
  assert_int_equal(parse_ok("axiom: F+F\nangle: 360").angle_degrees().raw, fx::from_int(360).raw);
  const LSystem plain = parse_ok("axiom: FfF|F");
  assert_int_equal(plain.angle_degrees().raw, 0);
  assert_int_equal(plain.default_order(), 0);
  assert_string_equal(plain.name(), "");
  assert_string_equal(parse_ok("name: my motif 2  \naxiom: F").name(), "my motif 2");
  // Empty replacement deletes the letter.
  assert_true(rewrite(parse_ok("axiom: FXF\nX ->"), 1) == "FF");
  // A letter may rewrite to symbols only; lower-case rules too.
  assert_true(rewrite(parse_ok("axiom: a\na -> Fb\nb -> [a]"), 2) == "F[a]");
}

struct BadCase {
  const char* text;
  LSystemErrorCode code;
  uint32_t line, column;
  size_t size = 0;  // 0: strlen(text); set when the text holds a NUL
};

void test_parse_errors(void**) {
  using C = LSystemErrorCode;
  const BadCase cases[] = {
      {"axiom: F\nF -> F+3\nangle: 60", C::bad_symbol, 2, 8},
      {"axiom: F\nF => F", C::bad_symbol, 2, 4},
      {"axiom: F\nF F+F", C::bad_rule, 2, 3},
      {"axiom: F\nF", C::bad_rule, 2, 2},
      {"axiom: F\nangel: 60", C::unknown_key, 2, 1},
      {"axiom: F[+F\nangle: 30", C::unbalanced_bracket, 1, 9},
      {"axiom: F[[F]\nangle: 30", C::unbalanced_bracket, 1, 9},
      {"axiom: F]F", C::unbalanced_bracket, 1, 9},
      {"axiom: F\nX -> [F]]", C::unbalanced_bracket, 2, 9},
      {"axiom: F\nF -> FF\nF -> F", C::duplicate_rule, 3, 1},
      {"axiom: F\naxiom: G", C::duplicate_key, 2, 1},
      {"axiom: F\nangle: 1\nangle: 2", C::duplicate_key, 3, 1},
      {"axiom:", C::missing_value, 1, 1},
      {"axiom:   # nothing", C::missing_value, 1, 1},
      {"axiom: F\norder:", C::missing_value, 2, 1},
      {"F -> FF", C::missing_axiom, 0, 0},
      {"", C::missing_axiom, 0, 0},
      {"axiom: F+F", C::missing_angle, 0, 0},
      {"axiom: F\nangle: 9x", C::bad_angle, 2, 9},
      {"axiom: F\nangle: .", C::bad_angle, 2, 8},
      {"axiom: F\nangle: 400", C::angle_out_of_range, 2, 8},
      {"axiom: F\nangle: -360.5", C::angle_out_of_range, 2, 8},
      {"axiom: F\nangle: 99999999999999999999", C::angle_out_of_range, 2, 8},
      {"axiom: F\norder: 33", C::order_too_large, 2, 8},
      {"axiom: F\norder: 99999999999999999999999", C::order_too_large, 2, 8},
      {"axiom: F\norder: 3.5", C::bad_order, 2, 9},
      {"axiom: F\norder: -1", C::bad_order, 2, 8},
      {"  @@", C::unknown_statement, 1, 3},
      {"axiom: F ; F -> F+F ; angle 60 ; ++", C::unknown_statement, 1, 34},
      {"axiom: F\nname: 0123456789012345678901234567890123456789", C::bad_name, 2, 7},
      {"axiom: F\nname: a\x01z", C::bad_name, 2, 8},
      {"rule: FX -> F", C::bad_rule, 1, 7},
      {"rule: -> F", C::bad_rule, 1, 7},
      {"axiom: F\n\n\n   G -> F\xc3\xa9", C::bad_symbol, 4, 10},
      {"axiom: F\nF -> F\0" "F", C::bad_symbol, 2, 7, 17},
  };
  for (const BadCase& bc : cases) {
    const size_t size = bc.size != 0 ? bc.size : std::strlen(bc.text);
    LSystem sys = builtin("koch");
    const LSystem before = sys;
    const LSystemError e = LSystem::parse(bc.text, size, sys);
    if (e.code != bc.code || e.line != bc.line || e.column != bc.column) {
      char buf[200];
      fail_msg("'%s': got %s (code %d), expected code %d at line %u, column %u", bc.text,
               describe(e, buf, sizeof buf), int(e.code), int(bc.code), bc.line, bc.column);
    }
    assert_int_equal(std::memcmp(&sys, &before, sizeof sys), 0);  // out is untouched on error
  }
  char buf[200];
  LSystem sys;
  const std::string t = "axiom: F\nF -> F+3";
  assert_string_equal(describe(LSystem::parse(t.data(), t.size(), sys), buf, sizeof buf),
                      "line 2, column 8: a character other than a letter, + - [ ] or | in a symbol string");
  assert_string_equal(describe(LSystem::parse("F -> F", 6, sys), buf, sizeof buf), "the definition has no axiom");
  char tiny[8];
  describe(LSystem::parse(t.data(), t.size(), sys), tiny, sizeof tiny);
  assert_string_equal(tiny, "line 2,");  // truncated, still terminated

  // Size limits: too many symbols (at the symbol that overflows), too much text.
  std::string many = "axiom: F\nF -> " + std::string(5000, 'F');
  LSystemError e = LSystem::parse(many.data(), many.size(), sys);
  assert_int_equal(int(e.code), int(LSystemErrorCode::too_many_symbols));
  assert_int_equal(e.line, 2);
  assert_int_equal(e.column, 6 + 4095);  // the axiom took one of the 4096
  std::string huge(LSystem::max_text + 1, ' ');
  e = LSystem::parse(huge.data(), huge.size(), sys);
  assert_int_equal(int(e.code), int(LSystemErrorCode::text_too_long));
  std::string big_ok(LSystem::max_text - 8, ' ');
  big_ok += "axiom: F";
  assert_false(bool(LSystem::parse(big_ok.data(), big_ok.size(), sys)));
}

// Damaged definitions never crash or read outside the text, and an error always points inside
// it (or past its last character).
void test_parse_garbage(void**) {
  uint64_t s = 77;
  auto rnd = [&] { s = s * 6364136223846793005ull + 1442695040888963407ull; return uint32_t(s >> 33); };
  size_t n = 0;
  const BuiltinMotif* m = builtin_motifs(n);
  const char alphabet[] = "FGfXY+-[]|;:=->#\n\r\t 0123456789.axiomangleorderrulename\x00\xff";
  int ok = 0, failed = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    std::string text = m[rnd() % n].definition;
    const int edits = 1 + int(rnd() % 4);
    for (int k = 0; k < edits; ++k) {
      const size_t at = text.empty() ? 0 : rnd() % text.size();
      const char ch = alphabet[rnd() % (sizeof alphabet - 1)];
      switch (rnd() % 3) {
        case 0: if (!text.empty()) text[at] = ch; break;
        case 1: text.insert(text.begin() + long(at), ch); break;
        default: if (!text.empty()) text.erase(at, 1); break;
      }
    }
    // Keep the text in its own allocation so ASan sees any read past its end.
    std::vector<char> owned(text.begin(), text.end());
    LSystem sys;
    const LSystemError e = LSystem::parse(owned.data(), owned.size(), sys);
    if (e) {
      ++failed;
      if (e.line != 0) {
        const size_t lines = size_t(std::count(text.begin(), text.end(), '\n')) + 1;
        assert_true(e.line <= lines);
        size_t start = 0;
        for (uint32_t l = 1; l < e.line; ++l) start = text.find('\n', start) + 1;
        const size_t end = std::min(text.find('\n', start), text.size());
        assert_true(e.column >= 1 && e.column <= end - start + 1);
      }
      char buf[200];
      assert_true(std::strlen(describe(e, buf, sizeof buf)) > 0);
    } else {
      ++ok;
      const int order = std::min(sys.default_order(), 3);
      const LSystemCounts c = sys.counts(order);
      if (c.commands < 100000) {
        LSystemWalker w(sys, order);
        TurtleCommand cmd;
        uint64_t k = 0;
        while (w.next(cmd)) ++k;
        assert_int_equal(k, c.commands);
      }
    }
  }
  assert_true(ok > 1000 && failed > 1000);  // both paths exercised
}

void test_angle_radians(void**) {
  for (const char* deg : {"90", "60", "45", "25", "22.5", "-120", "1", "0.1", "359.9999", "360"}) {
    const LSystem sys = parse_ok(std::string("axiom: F+F\nangle: ") + deg);
    assert_true(std::fabs(sys.angle_degrees().raw - std::stod(deg) * 65536) <= 0.5);
    const double want = sys.angle_degrees().raw * std::numbers::pi / 180;  // radians of the stored degrees
    assert_true(std::fabs(sys.angle_radians().raw - want) <= 0.501);
  }
  assert_int_equal(builtin("hilbert").angle_radians().raw, fx_half_pi.raw);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_builtin_names),
      cmocka_unit_test(test_meander),
      cmocka_unit_test(test_hilbert),
      cmocka_unit_test(test_dragon),
      cmocka_unit_test(test_gosper),
      cmocka_unit_test(test_sierpinski),
      cmocka_unit_test(test_koch),
      cmocka_unit_test(test_symbols),
      cmocka_unit_test(test_expansion_matches_rewriting),
      cmocka_unit_test(test_limits),
      cmocka_unit_test(test_parse_forms),
      cmocka_unit_test(test_parse_errors),
      cmocka_unit_test(test_parse_garbage),
      cmocka_unit_test(test_angle_radians),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
