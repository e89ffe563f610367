#include "client/cli/tree_csv.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace orchard::cli {
namespace {

enum class Column { kId, kRow, kX, kY, kZ, kLat, kLon };

std::optional<Column> ColumnByName(const std::string& raw) {
  const std::string name = absl::AsciiStrToLower(raw);
  static const std::map<std::string, Column> kNames = {
      {"tree_id", Column::kId}, {"id", Column::kId},   {"tree", Column::kId},
      {"row", Column::kRow},    {"x", Column::kX},     {"y", Column::kY},
      {"z", Column::kZ},        {"lat", Column::kLat}, {"latitude", Column::kLat},
      {"lon", Column::kLon},    {"lng", Column::kLon}, {"longitude", Column::kLon},
  };
  auto it = kNames.find(name);
  if (it == kNames.end()) return std::nullopt;
  return it->second;
}

// Splits one line into fields: commas separate, double quotes quote ("" is a
// quote inside a quoted field); fields are trimmed outside quotes.
absl::StatusOr<std::vector<std::string>> SplitLine(std::string_view line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false, was_quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      if (!absl::StripAsciiWhitespace(field).empty()) {
        return absl::InvalidArgumentError("a quote in the middle of a field");
      }
      field.clear();
      quoted = was_quoted = true;
    } else if (c == ',') {
      fields.push_back(was_quoted ? field : std::string(absl::StripAsciiWhitespace(field)));
      field.clear();
      was_quoted = false;
    } else {
      field += c;
    }
  }
  if (quoted) return absl::InvalidArgumentError("an unterminated quoted field");
  fields.push_back(was_quoted ? field : std::string(absl::StripAsciiWhitespace(field)));
  return fields;
}

std::optional<double> ParseNumber(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

bool LooksLikeHeader(const std::vector<std::string>& fields) {
  // A data line has numbers from the third column on; a header has names,
  // some of which are known (so that a bad number is reported as one).
  bool names = false, known = false;
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i >= 2 && !fields[i].empty() && !ParseNumber(fields[i])) names = true;
    if (ColumnByName(fields[i])) known = true;
  }
  return names && known;
}

bool ValidTreeId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) {
      return false;
    }
  }
  return true;
}

const char* ColumnLabel(Column c) {
  switch (c) {
    case Column::kId:
      return "tree_id";
    case Column::kRow:
      return "row";
    case Column::kX:
      return "x";
    case Column::kY:
      return "y";
    case Column::kZ:
      return "z";
    case Column::kLat:
      return "lat";
    case Column::kLon:
      return "lon";
  }
  return "?";
}

}  // namespace

absl::StatusOr<std::vector<CsvTree>> ParseTreeCsv(std::string_view text, bool latlon,
                                                  const std::string& source) {
  auto error = [&](int line, const std::string& why) {
    return absl::InvalidArgumentError(line > 0 ? absl::StrCat(source, ":", line, ": ", why)
                                               : absl::StrCat(source, ": ", why));
  };
  std::vector<Column> columns;  // the layout, once known
  std::map<std::string, int> first_line_of;
  std::vector<CsvTree> out;
  int line_no = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view raw = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
    if (line_no == 1 && raw.substr(0, 3) == "\xEF\xBB\xBF") raw.remove_prefix(3);  // UTF-8 BOM
    const absl::string_view trimmed =
        absl::StripAsciiWhitespace(absl::string_view(raw.data(), raw.size()));
    if (trimmed.empty() || trimmed.front() == '#') continue;
    absl::StatusOr<std::vector<std::string>> fields = SplitLine(raw);
    if (!fields.ok()) return error(line_no, std::string(fields.status().message()));

    if (columns.empty()) {
      if (LooksLikeHeader(*fields)) {
        std::map<Column, int> seen;
        for (const std::string& name : *fields) {
          std::optional<Column> c = ColumnByName(name);
          if (!c) {
            return error(line_no, absl::StrCat("unknown column '", name,
                                               "' (expected tree_id,row,x,y[,z] or "
                                               "tree_id,row,lat,lon)"));
          }
          if (!seen.emplace(*c, 1).second) {
            return error(line_no, absl::StrCat("column '", name, "' appears twice"));
          }
          columns.push_back(*c);
        }
        const bool has_xy = seen.count(Column::kX) || seen.count(Column::kY);
        const bool has_ll = seen.count(Column::kLat) || seen.count(Column::kLon);
        if (!seen.count(Column::kId)) return error(line_no, "the header has no tree_id column");
        if (has_xy && has_ll) {
          return error(line_no, "the header has both x/y and lat/lon columns; use one");
        }
        if (has_xy && (!seen.count(Column::kX) || !seen.count(Column::kY))) {
          return error(line_no, "the header needs both x and y");
        }
        if (has_ll && (!seen.count(Column::kLat) || !seen.count(Column::kLon))) {
          return error(line_no, "the header needs both lat and lon");
        }
        if (!has_xy && !has_ll) return error(line_no, "the header has no x,y or lat,lon columns");
        if (has_ll && seen.count(Column::kZ)) {
          return error(line_no, "a lat/lon layout has no z column");
        }
        if (latlon && has_xy) {
          return error(line_no, "--latlon was given but the header names x,y columns");
        }
        continue;
      }
      if (fields->size() == 5 && !latlon) {
        columns = {Column::kId, Column::kRow, Column::kX, Column::kY, Column::kZ};
      } else if (fields->size() == 4) {
        columns = latlon
                      ? std::vector<Column>{Column::kId, Column::kRow, Column::kLat, Column::kLon}
                      : std::vector<Column>{Column::kId, Column::kRow, Column::kX, Column::kY};
      } else {
        return error(line_no, absl::StrCat(fields->size(), " columns; expected tree_id,row,x,y[,z]",
                                           latlon ? " (4 columns with --latlon: "
                                                    "tree_id,row,lat,lon)"
                                                  : " or, with --latlon, tree_id,row,lat,lon"));
      }
    }

    if (fields->size() != columns.size()) {
      return error(
          line_no,
          absl::StrCat(fields->size(), " columns; expected ", columns.size(), " (",
                       absl::StrJoin(columns, ",",
                                     [](std::string* o, Column c) { o->append(ColumnLabel(c)); }),
                       ")"));
    }
    CsvTree tree;
    tree.line = line_no;
    for (size_t i = 0; i < columns.size(); ++i) {
      const std::string& f = (*fields)[i];
      const Column c = columns[i];
      if (c == Column::kId) {
        tree.id = f;
        continue;
      }
      if (c == Column::kRow) {
        tree.row = f;
        continue;
      }
      if (f.empty()) {
        if (c == Column::kZ) continue;
        return error(line_no, absl::StrCat(ColumnLabel(c), " is empty"));
      }
      std::optional<double> v = ParseNumber(f);
      if (!v) return error(line_no, absl::StrCat(ColumnLabel(c), " '", f, "' is not a number"));
      switch (c) {
        case Column::kX:
          tree.x = v;
          break;
        case Column::kY:
          tree.y = v;
          break;
        case Column::kZ:
          tree.z = v;
          break;
        case Column::kLat:
          if (*v < -90 || *v > 90) {
            return error(line_no, absl::StrCat("lat ", f, " is not within [-90, 90] degrees"));
          }
          tree.lat = v;
          break;
        case Column::kLon:
          if (*v < -180 || *v > 180) {
            return error(line_no, absl::StrCat("lon ", f, " is not within [-180, 180] degrees"));
          }
          tree.lon = v;
          break;
        default:
          break;
      }
    }
    if (tree.id.empty()) return error(line_no, "tree_id is empty");
    if (!ValidTreeId(tree.id)) {
      return error(line_no, absl::StrCat("tree_id '", tree.id,
                                         "' must be 1-64 letters, digits, '.', '_' or '-'"));
    }
    if (tree.row.size() > 64) return error(line_no, "row is longer than 64 characters");
    auto [it, inserted] = first_line_of.emplace(tree.id, line_no);
    if (!inserted) {
      return error(line_no, absl::StrCat("tree_id '", tree.id, "' repeats line ", it->second));
    }
    out.push_back(std::move(tree));
  }
  if (out.empty()) return error(0, "no trees (an empty file or a header only)");
  return out;
}

absl::StatusOr<std::vector<CsvTree>> ReadTreeCsvFile(const std::string& path, bool latlon) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read ", path));
  std::ostringstream text;
  text << in.rdbuf();
  return ParseTreeCsv(text.str(), latlon, path);
}

}  // namespace orchard::cli
