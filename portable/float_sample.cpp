// Floating-point arithmetic on purpose, built without the float ban: the float-free check must
// find it on every target (portable_float_free_finds_floats), so a check that has gone blind
// (a wrong objdump, a changed disassembly syntax) fails instead of passing.
double furrow_float_sample(double scale, int steps) { return scale * steps + 0.5; }
