// Copyright 2024 Orchard4D authors.

#include "server/bag/simple_yaml.h"

#include <set>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"

namespace orchard::bag {
namespace {

// Drops a comment: '#' at the start or after a blank, outside quotes.
absl::string_view StripComment(absl::string_view line) {
  char quote = '\0';
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote != '\0') {
      if (c == quote) quote = '\0';
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#' && (i == 0 || line[i - 1] == ' ')) {
      return line.substr(0, i);
    }
  }
  return line;
}

absl::StatusOr<std::string> Unquote(absl::string_view value, int line) {
  if (value.empty() || (value.front() != '"' && value.front() != '\'')) {
    return std::string(value);
  }
  const char quote = value.front();
  if (value.size() < 2 || value.back() != quote) {
    return absl::InvalidArgumentError(absl::StrCat("line ", line, ": unterminated quoted string"));
  }
  std::string out;
  const absl::string_view body = value.substr(1, value.size() - 2);
  for (size_t i = 0; i < body.size(); ++i) {
    const char c = body[i];
    if (quote == '\'' && c == '\'' && i + 1 < body.size() && body[i + 1] == '\'') {
      out.push_back('\'');
      ++i;
    } else if (quote == '"' && c == '\\' && i + 1 < body.size()) {
      const char next = body[++i];
      out.push_back(next == 'n' ? '\n' : next == 't' ? '\t' : next);
    } else {
      out.push_back(c);
    }
  }
  return out;
}

// Net bracket depth of a flow collection's text (quotes ignored).
int FlowDepth(absl::string_view text) {
  int depth = 0;
  char quote = '\0';
  for (char c : text) {
    if (quote != '\0') {
      if (c == quote) quote = '\0';
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return depth;
}

// Splits "key: value" (key possibly quoted); false when there is no key.
bool SplitKey(absl::string_view content, absl::string_view* key, absl::string_view* rest) {
  size_t search_from = 0;
  if (!content.empty() && (content.front() == '"' || content.front() == '\'')) {
    const size_t close = content.find(content.front(), 1);
    if (close == absl::string_view::npos) return false;
    search_from = close + 1;
  }
  for (size_t i = search_from; i < content.size(); ++i) {
    if (content[i] == ':' && (i + 1 == content.size() || content[i + 1] == ' ')) {
      *key = absl::StripAsciiWhitespace(content.substr(0, i));
      *rest = absl::StripAsciiWhitespace(content.substr(i + 1));
      return !key->empty();
    }
  }
  return false;
}

}  // namespace

absl::StatusOr<FlatConfig> ParseSimpleYaml(std::string_view std_text) {
  const absl::string_view text(std_text.data(), std_text.size());
  FlatConfig config;
  struct Level {
    size_t indent;
    std::string path;
  };
  std::vector<Level> levels;
  std::set<std::string> parents;     // keys that hold a mapping
  std::string* open_flow = nullptr;  // value of an unclosed [..] / {..}
  int flow_depth = 0;
  std::string* block_scalar = nullptr;  // value of a | or > scalar
  size_t block_indent = 0;

  const std::vector<absl::string_view> lines = absl::StrSplit(text, '\n');
  for (size_t n = 0; n < lines.size(); ++n) {
    const int line_number = static_cast<int>(n + 1);
    absl::string_view raw = lines[n];
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
    const size_t indent = raw.find_first_not_of(' ');
    if (block_scalar != nullptr) {
      if (indent == absl::string_view::npos || indent > block_indent) {
        if (!block_scalar->empty()) block_scalar->push_back('\n');
        absl::StrAppend(block_scalar, absl::StripAsciiWhitespace(raw));
        continue;
      }
      block_scalar = nullptr;
    }
    const absl::string_view line = absl::StripTrailingAsciiWhitespace(StripComment(raw));
    if (line.empty()) continue;
    if (open_flow != nullptr) {
      absl::StrAppend(open_flow, " ", absl::StripAsciiWhitespace(line));
      flow_depth += FlowDepth(line);
      if (flow_depth <= 0) open_flow = nullptr;
      continue;
    }
    if (line[indent] == '\t') {
      return absl::InvalidArgumentError(
          absl::StrCat("line ", line_number, ": tabs are not allowed"));
    }
    if (indent == 0 &&
        (line.front() == '%' || absl::StartsWith(line, "---") || absl::StartsWith(line, "..."))) {
      continue;  // directives and document markers
    }
    const absl::string_view content = line.substr(indent);
    if (content.front() == '-' && (content.size() == 1 || content[1] == ' ')) {
      continue;  // sequence items are not needed
    }
    absl::string_view key;
    absl::string_view rest;
    if (!SplitKey(content, &key, &rest)) {
      return absl::InvalidArgumentError(
          absl::StrCat("line ", line_number, ": expected 'key: value', got '", content, "'"));
    }
    absl::StatusOr<std::string> name = Unquote(key, line_number);
    if (!name.ok()) return name.status();
    while (!levels.empty() && levels.back().indent >= indent) {
      levels.pop_back();
    }
    if (!levels.empty()) parents.insert(levels.back().path);
    std::string path = levels.empty() ? *name : absl::StrCat(levels.back().path, ".", *name);
    if (rest.empty()) {
      config[path];  // a key with nothing (yet): null, or a mapping below
      levels.push_back({indent, std::move(path)});
      continue;
    }
    std::string& value = config[path];
    if (rest.front() == '|' || rest.front() == '>') {
      value.clear();
      block_scalar = &value;
      block_indent = indent;
      continue;
    }
    if (rest.front() == '[' || rest.front() == '{') {
      value = std::string(rest);
      flow_depth = FlowDepth(rest);
      if (flow_depth > 0) open_flow = &value;
      continue;
    }
    absl::StatusOr<std::string> scalar = Unquote(rest, line_number);
    if (!scalar.ok()) return scalar.status();
    value = *std::move(scalar);
  }
  if (open_flow != nullptr) {
    return absl::InvalidArgumentError("unterminated [ or { at end of file");
  }
  // A key that turned out to hold a mapping is not a value itself.
  for (const std::string& parent : parents) config.erase(parent);
  return config;
}

}  // namespace orchard::bag
