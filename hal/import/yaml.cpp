#include "hal/import/yaml.hpp"

namespace furrow::hal::import::yaml {
namespace {

struct Line {
  int indent;
  std::string content;  // comment removed, trailing space trimmed
  int number;
};

std::string at(int line, const std::string& what) { return std::to_string(line) + ": " + what; }

// Drops a comment ('#' at the start or after a space, outside quotes) and trailing spaces.
bool strip(std::string_view s, std::string& out) {
  char quote = 0;
  size_t end = s.size();
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote) {
      if (c == '\\' && quote == '"') ++i;
      else if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      if (i == 0 || s[i - 1] == ' ' || s[i - 1] == '[' || s[i - 1] == '{' || s[i - 1] == ',' || s[i - 1] == ':' ||
          s[i - 1] == '-')
        quote = c;
    } else if (c == '#' && (i == 0 || s[i - 1] == ' ' || s[i - 1] == '\t')) {
      end = i;
      break;
    }
  }
  while (end > 0 && (s[end - 1] == ' ' || s[end - 1] == '\t' || s[end - 1] == '\r')) --end;
  out.assign(s.substr(0, end));
  return true;
}

class Parser {
 public:
  explicit Parser(std::vector<Line> lines) : lines_(std::move(lines)) {}

  bool document(Node& root, std::string& error) {
    root = Node{};
    if (lines_.empty()) return true;
    if (!node(lines_[0].indent, root, 0, error)) return false;
    if (i_ < lines_.size()) return error = at(lines_[i_].number, "unexpected indentation"), false;
    return true;
  }

 private:
  static bool is_item(const std::string& c) { return c == "-" || c.rfind("- ", 0) == 0; }

  // The colon that ends a mapping key: outside quotes and brackets, followed by a space or the end.
  static size_t key_colon(const std::string& c) {
    char quote = 0;
    int depth = 0;
    for (size_t i = 0; i < c.size(); ++i) {
      const char ch = c[i];
      if (quote) {
        if (ch == '\\' && quote == '"') ++i;
        else if (ch == quote) quote = 0;
        continue;
      }
      if ((ch == '"' || ch == '\'') && i == 0) quote = ch;
      else if (ch == '[' || ch == '{') ++depth;
      else if (ch == ']' || ch == '}') --depth;
      else if (ch == ':' && depth == 0 && (i + 1 == c.size() || c[i + 1] == ' ')) return i;
    }
    return std::string::npos;
  }

  bool node(int indent, Node& out, int depth, std::string& error) {
    if (depth > max_depth) return error = at(lines_[i_].number, "nested too deeply"), false;
    const Line& l = lines_[i_];
    if (is_item(l.content)) return sequence(indent, out, depth, error);
    if (key_colon(l.content) != std::string::npos) return mapping(indent, out, depth, error);
    const int number = l.number;
    std::string text = l.content;
    ++i_;
    return inline_value(text, number, indent, out, depth, error);
  }

  bool sequence(int indent, Node& out, int depth, std::string& error) {
    out.kind = Node::Kind::sequence;
    out.line = lines_[i_].number;
    while (i_ < lines_.size() && lines_[i_].indent == indent && is_item(lines_[i_].content)) {
      Line& l = lines_[i_];
      Node item;
      item.line = l.number;
      size_t rest = 1;
      while (rest < l.content.size() && l.content[rest] == ' ') ++rest;
      if (rest >= l.content.size()) {
        ++i_;
        if (i_ < lines_.size() && lines_[i_].indent > indent) {
          if (!node(lines_[i_].indent, item, depth + 1, error)) return false;
        }
      } else {
        // "- key: value" opens a mapping whose later keys line up with "key".
        l.indent += int(rest);
        l.content.erase(0, rest);
        if (!node(l.indent, item, depth + 1, error)) return false;
      }
      out.items.push_back(std::move(item));
    }
    if (i_ < lines_.size() && lines_[i_].indent > indent)
      return error = at(lines_[i_].number, "unexpected indentation"), false;
    return true;
  }

  bool mapping(int indent, Node& out, int depth, std::string& error) {
    out.kind = Node::Kind::mapping;
    out.line = lines_[i_].number;
    while (i_ < lines_.size() && lines_[i_].indent == indent && !is_item(lines_[i_].content)) {
      const Line& l = lines_[i_];
      const size_t colon = key_colon(l.content);
      if (colon == std::string::npos) return error = at(l.number, "expected 'key: value'"), false;
      std::string key = l.content.substr(0, colon);
      if (key.size() >= 2 && (key.front() == '"' || key.front() == '\'') && key.back() == key.front())
        key = key.substr(1, key.size() - 2);
      std::string rest = l.content.substr(colon + 1);
      while (!rest.empty() && rest.front() == ' ') rest.erase(0, 1);
      const int number = l.number;
      ++i_;
      Node value;
      value.line = number;
      if (rest.empty()) {
        if (i_ < lines_.size() && lines_[i_].indent > indent) {
          if (!node(lines_[i_].indent, value, depth + 1, error)) return false;
        } else if (i_ < lines_.size() && lines_[i_].indent == indent && is_item(lines_[i_].content)) {
          if (!sequence(indent, value, depth + 1, error)) return false;
        }
      } else if (!inline_value(rest, number, indent, value, depth + 1, error)) {
        return false;
      }
      out.keys.push_back(std::move(key));
      out.values.push_back(std::move(value));
    }
    if (i_ < lines_.size() && lines_[i_].indent > indent)
      return error = at(lines_[i_].number, "unexpected indentation"), false;
    return true;
  }

  // A scalar or a flow collection; a flow collection may continue on more-indented lines.
  bool inline_value(std::string text, int number, int indent, Node& out, int depth, std::string& error) {
    const char c0 = text.empty() ? 0 : text.front();
    if (c0 == '&' || c0 == '*' || c0 == '!' || c0 == '|' || c0 == '>' || c0 == '%' || c0 == '@' || c0 == '`')
      return error = at(number, std::string("unsupported YAML ('") + c0 + "')"), false;
    if (c0 == '[' || c0 == '{') {
      FlowScan scan;
      scan.feed(text);
      while (!scan.balanced()) {
        if (i_ >= lines_.size() || lines_[i_].indent <= indent - 1)
          return error = at(number, "unterminated flow collection"), false;
        text += ' ';
        scan.feed(" " + lines_[i_].content);
        text += lines_[i_].content;
        ++i_;
        if (text.size() > (size_t(64) << 20)) return error = at(number, "flow collection too long"), false;
      }
      size_t pos = 0;
      if (!flow(text, pos, out, number, depth, error)) return false;
      skip_space(text, pos);
      if (pos != text.size()) return error = at(number, "text after a flow collection"), false;
      return true;
    }
    return scalar(text, out, number, error);
  }

  // Bracket depth and quoting across the lines of a flow collection, fed line by line.
  struct FlowScan {
    int depth = 0;
    char quote = 0;
    bool escape = false;
    void feed(std::string_view s) {
      for (const char c : s) {
        if (quote) {
          if (escape) escape = false;
          else if (c == '\\' && quote == '"') escape = true;
          else if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '[' || c == '{') {
          ++depth;
        } else if (c == ']' || c == '}') {
          --depth;
        }
      }
    }
    bool balanced() const { return depth <= 0 && !quote; }
  };

  static void skip_space(const std::string& s, size_t& pos) {
    while (pos < s.size() && (s[pos] == ' ' || s[pos] == '\t')) ++pos;
  }

  static bool quoted(const std::string& s, size_t& pos, std::string& out, int number, std::string& error) {
    const char q = s[pos++];
    out.clear();
    while (pos < s.size()) {
      const char c = s[pos++];
      if (q == '\'' && c == '\'') {
        if (pos < s.size() && s[pos] == '\'') {
          out += '\'';
          ++pos;
          continue;
        }
        return true;
      }
      if (q == '"' && c == '"') return true;
      if (q == '"' && c == '\\') {
        if (pos >= s.size()) break;
        const char e = s[pos++];
        switch (e) {
          case 'n': out += '\n'; break;
          case 't': out += '\t'; break;
          case '0': out += '\0'; break;
          default: out += e; break;
        }
        continue;
      }
      out += c;
    }
    return error = at(number, "unterminated quoted string"), false;
  }

  static bool scalar(const std::string& text, Node& out, int number, std::string& error) {
    out.kind = Node::Kind::scalar;
    out.line = number;
    if (!text.empty() && (text.front() == '"' || text.front() == '\'')) {
      size_t pos = 0;
      if (!quoted(text, pos, out.scalar, number, error)) return false;
      skip_space(text, pos);
      if (pos != text.size()) return error = at(number, "text after a quoted string"), false;
      return true;
    }
    out.scalar = text;
    return true;
  }

  bool flow(const std::string& s, size_t& pos, Node& out, int number, int depth, std::string& error) {
    if (depth > max_depth) return error = at(number, "nested too deeply"), false;
    skip_space(s, pos);
    out.line = number;
    if (pos >= s.size()) return error = at(number, "missing value"), false;
    const char open = s[pos];
    if (open == '[' || open == '{') {
      const bool seq = open == '[';
      const char close = seq ? ']' : '}';
      out.kind = seq ? Node::Kind::sequence : Node::Kind::mapping;
      ++pos;
      skip_space(s, pos);
      if (pos < s.size() && s[pos] == close) {
        ++pos;
        return true;
      }
      while (true) {
        if (seq) {
          Node item;
          if (!flow(s, pos, item, number, depth + 1, error)) return false;
          out.items.push_back(std::move(item));
        } else {
          Node key;
          if (!flow_scalar(s, pos, key, number, true, error)) return false;
          skip_space(s, pos);
          if (pos >= s.size() || s[pos] != ':') return error = at(number, "expected ':' in a flow mapping"), false;
          ++pos;
          Node value;
          if (!flow(s, pos, value, number, depth + 1, error)) return false;
          out.keys.push_back(key.scalar);
          out.values.push_back(std::move(value));
        }
        skip_space(s, pos);
        if (pos >= s.size()) return error = at(number, "unterminated flow collection"), false;
        if (s[pos] == ',') {
          ++pos;
          skip_space(s, pos);
          if (pos < s.size() && s[pos] == close) {  // a trailing comma
            ++pos;
            return true;
          }
          continue;
        }
        if (s[pos] == close) {
          ++pos;
          return true;
        }
        return error = at(number, std::string("unexpected '") + s[pos] + "' in a flow collection"), false;
      }
    }
    return flow_scalar(s, pos, out, number, false, error);
  }

  static bool flow_scalar(const std::string& s, size_t& pos, Node& out, int number, bool key, std::string& error) {
    skip_space(s, pos);
    out.kind = Node::Kind::scalar;
    out.line = number;
    if (pos < s.size() && (s[pos] == '"' || s[pos] == '\'')) return quoted(s, pos, out.scalar, number, error);
    const size_t start = pos;
    while (pos < s.size() && s[pos] != ',' && s[pos] != ']' && s[pos] != '}' && s[pos] != '[' && s[pos] != '{') {
      if (key && s[pos] == ':') break;
      if (!key && s[pos] == ':' && (pos + 1 == s.size() || s[pos + 1] == ' ')) break;
      ++pos;
    }
    if (pos < s.size() && (s[pos] == '[' || s[pos] == '{')) return error = at(number, "unexpected bracket"), false;
    size_t end = pos;
    while (end > start && (s[end - 1] == ' ' || s[end - 1] == '\t')) --end;
    out.scalar = s.substr(start, end - start);
    return true;
  }

  std::vector<Line> lines_;
  size_t i_ = 0;
};

}  // namespace

bool parse(std::string_view text, Node& root, std::string& error) {
  std::vector<Line> lines;
  size_t pos = 0;
  int number = 0;
  while (pos <= text.size()) {
    const size_t nl = text.find('\n', pos);
    const size_t end = nl == std::string_view::npos ? text.size() : nl;
    std::string_view raw = text.substr(pos, end - pos);
    ++number;
    pos = end + 1;
    int indent = 0;
    while (size_t(indent) < raw.size() && raw[size_t(indent)] == ' ') ++indent;
    if (size_t(indent) < raw.size() && raw[size_t(indent)] == '\t')
      return error = at(number, "tab in indentation"), false;
    std::string content;
    strip(raw.substr(size_t(indent)), content);
    if (content.empty()) {
      if (nl == std::string_view::npos) break;
      continue;
    }
    if (content == "---" || content.rfind("--- ", 0) == 0) {
      if (!lines.empty()) return error = at(number, "more than one YAML document"), false;
      continue;
    }
    if (content == "...") break;
    lines.push_back(Line{indent, std::move(content), number});
    if (nl == std::string_view::npos) break;
  }
  Parser p(std::move(lines));
  return p.document(root, error);
}

}  // namespace furrow::hal::import::yaml
