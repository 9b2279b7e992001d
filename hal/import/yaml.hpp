// The subset of YAML that `libinput record` writes (private to hal/import): block mappings and
// sequences by indentation, flow sequences and mappings that may span lines, plain and quoted
// scalars, comments. Anchors, tags, multi-document streams and block scalars are refused with an
// error rather than misread.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace furrow::hal::import::yaml {

struct Node {
  enum class Kind : uint8_t { null, scalar, sequence, mapping } kind = Kind::null;
  std::string scalar;
  std::vector<Node> items;  // sequence
  // mapping, in file order (two vectors: a vector of pairs holding Node is not complete here)
  std::vector<std::string> keys;
  std::vector<Node> values;
  int line = 0;

  const Node* get(std::string_view key) const {
    for (size_t i = 0; i < keys.size(); ++i)
      if (keys[i] == key) return &values[i];
    return nullptr;
  }
  bool is_scalar() const { return kind == Kind::scalar; }
  bool is_sequence() const { return kind == Kind::sequence; }
  bool is_mapping() const { return kind == Kind::mapping; }
};

inline constexpr int max_depth = 64;

// On error returns false and sets `error` to "LINE: problem".
bool parse(std::string_view text, Node& root, std::string& error);

}  // namespace furrow::hal::import::yaml
