#include "geometry/yaml_subset.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace orchard::geometry {
namespace {

struct Line {
  int indent = 0;
  std::string text;
  int number = 0;
};

std::string StripComment(const std::string& line) {
  char quote = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) {
      return line.substr(0, i);
    }
  }
  return line;
}

std::string Unquote(std::string s) {
  s = std::string(absl::StripAsciiWhitespace(s));
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) {
    return s.substr(1, s.size() - 2);
  }
  return s;
}

// Splits a flow collection body at top-level commas.
std::vector<std::string> SplitFlow(const std::string& body) {
  std::vector<std::string> parts;
  int depth = 0;
  std::string current;
  for (const char c : body) {
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') --depth;
    if (c == ',' && depth == 0) {
      parts.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!absl::StripAsciiWhitespace(current).empty()) parts.push_back(current);
  return parts;
}

// Position of the ':' that separates a key from its value, or npos.
size_t KeyColon(const std::string& s) {
  int depth = 0;
  char quote = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote != 0) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') --depth;
    if (c == ':' && depth == 0 && (i + 1 == s.size() || s[i + 1] == ' ')) return i;
  }
  return std::string::npos;
}

absl::StatusOr<YamlNode> ParseInline(const std::string& raw) {
  const std::string s(absl::StripAsciiWhitespace(raw));
  YamlNode node;
  if (s.empty()) return node;
  if (s.front() == '[' || s.front() == '{') {
    const char close = s.front() == '[' ? ']' : '}';
    if (s.back() != close) return absl::InvalidArgumentError(absl::StrCat("unclosed ", s));
    const std::vector<std::string> parts = SplitFlow(s.substr(1, s.size() - 2));
    node.kind = s.front() == '[' ? YamlNode::Kind::kSequence : YamlNode::Kind::kMapping;
    for (const std::string& part : parts) {
      if (node.kind == YamlNode::Kind::kSequence) {
        absl::StatusOr<YamlNode> item = ParseInline(part);
        if (!item.ok()) return item.status();
        node.items.push_back(*std::move(item));
        continue;
      }
      const size_t colon = KeyColon(part);
      if (colon == std::string::npos) {
        return absl::InvalidArgumentError(absl::StrCat("flow mapping entry without key: ", part));
      }
      absl::StatusOr<YamlNode> value = ParseInline(part.substr(colon + 1));
      if (!value.ok()) return value.status();
      node.entries.emplace_back(Unquote(part.substr(0, colon)), *std::move(value));
    }
    return node;
  }
  node.kind = YamlNode::Kind::kScalar;
  node.scalar = Unquote(s);
  return node;
}

absl::StatusOr<YamlNode> ParseBlock(const std::vector<Line>& lines, size_t& pos, int indent) {
  YamlNode node;
  while (pos < lines.size() && lines[pos].indent >= indent) {
    const Line& line = lines[pos];
    if (line.indent > indent && node.kind != YamlNode::Kind::kNull) {
      return absl::InvalidArgumentError(absl::StrCat("line ", line.number, ": bad indentation"));
    }
    const int level = line.indent;
    if (line.text.rfind("- ", 0) == 0 || line.text == "-") {
      if (node.kind == YamlNode::Kind::kMapping) {
        return absl::InvalidArgumentError(absl::StrCat("line ", line.number, ": mixed block"));
      }
      node.kind = YamlNode::Kind::kSequence;
      absl::StatusOr<YamlNode> item = ParseInline(line.text.substr(1));
      if (!item.ok()) return item.status();
      node.items.push_back(*std::move(item));
      ++pos;
      continue;
    }
    const size_t colon = KeyColon(line.text);
    if (colon == std::string::npos) {
      return absl::InvalidArgumentError(absl::StrCat("line ", line.number, ": expected key"));
    }
    if (node.kind == YamlNode::Kind::kSequence) {
      return absl::InvalidArgumentError(absl::StrCat("line ", line.number, ": mixed block"));
    }
    node.kind = YamlNode::Kind::kMapping;
    const std::string key = Unquote(line.text.substr(0, colon));
    const std::string rest(absl::StripAsciiWhitespace(line.text.substr(colon + 1)));
    ++pos;
    if (!rest.empty()) {
      absl::StatusOr<YamlNode> value = ParseInline(rest);
      if (!value.ok()) return value.status();
      node.entries.emplace_back(key, *std::move(value));
    } else if (pos < lines.size() && lines[pos].indent > level) {
      absl::StatusOr<YamlNode> child = ParseBlock(lines, pos, lines[pos].indent);
      if (!child.ok()) return child.status();
      node.entries.emplace_back(key, *std::move(child));
    } else if (pos < lines.size() && lines[pos].indent == level &&
               lines[pos].text.rfind("-", 0) == 0) {
      absl::StatusOr<YamlNode> child = ParseBlock(lines, pos, level);
      if (!child.ok()) return child.status();
      node.entries.emplace_back(key, *std::move(child));
    } else {
      node.entries.emplace_back(key, YamlNode{});
    }
  }
  return node;
}

}  // namespace

const YamlNode* YamlNode::Find(const std::string& key) const {
  for (const auto& [k, v] : entries) {
    if (k == key) return &v;
  }
  return nullptr;
}

absl::StatusOr<YamlNode> ParseYaml(const std::string& text) {
  std::vector<Line> lines;
  std::istringstream stream(text);
  std::string raw;
  int number = 0;
  while (std::getline(stream, raw)) {
    ++number;
    const std::string content = StripComment(raw);
    const std::string stripped(absl::StripTrailingAsciiWhitespace(content));
    const size_t first = stripped.find_first_not_of(' ');
    if (first == std::string::npos) continue;
    if (stripped == "---" || stripped[first] == '%') continue;
    lines.push_back({static_cast<int>(first), stripped.substr(first), number});
  }
  size_t pos = 0;
  if (lines.empty()) return YamlNode{};
  absl::StatusOr<YamlNode> root = ParseBlock(lines, pos, lines[0].indent);
  if (!root.ok()) return root.status();
  if (pos != lines.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("line ", lines[pos].number, ": unexpected indentation"));
  }
  return root;
}

absl::StatusOr<YamlNode> ReadYamlFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) return absl::NotFoundError(absl::StrCat("cannot open ", path));
  std::stringstream buffer;
  buffer << file.rdbuf();
  absl::StatusOr<YamlNode> node = ParseYaml(buffer.str());
  if (!node.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", node.status().message()));
  }
  return node;
}

absl::StatusOr<double> YamlDouble(const YamlNode& node) {
  if (node.kind != YamlNode::Kind::kScalar) return absl::InvalidArgumentError("not a scalar");
  char* end = nullptr;
  const double value = std::strtod(node.scalar.c_str(), &end);
  if (end == node.scalar.c_str() || *end != '\0') {
    return absl::InvalidArgumentError(absl::StrCat("not a number: ", node.scalar));
  }
  return value;
}

absl::StatusOr<std::vector<double>> YamlDoubles(const YamlNode& node) {
  if (node.kind != YamlNode::Kind::kSequence) return absl::InvalidArgumentError("not a sequence");
  std::vector<double> values;
  for (const YamlNode& item : node.items) {
    absl::StatusOr<double> value = YamlDouble(item);
    if (!value.ok()) return value.status();
    values.push_back(*value);
  }
  return values;
}

}  // namespace orchard::geometry
