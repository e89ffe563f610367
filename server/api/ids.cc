#include "server/api/ids.h"

#include <cctype>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace orchard::api {

std::string FormatId(char prefix, int64_t id) { return absl::StrCat(std::string(1, prefix), id); }

absl::StatusOr<int64_t> ParseId(char prefix, absl::string_view text, absl::string_view what) {
  absl::string_view digits = text;
  if (!digits.empty() && (digits[0] == prefix || digits[0] == std::tolower(prefix))) {
    digits.remove_prefix(1);
  }
  int64_t id = 0;
  if (digits.empty() || !absl::SimpleAtoi(digits, &id) || id <= 0 ||
      digits.find_first_not_of("0123456789") != absl::string_view::npos) {
    return absl::InvalidArgumentError(absl::StrCat(
        "malformed ", what, " id '", text, "' (expected ", std::string(1, prefix), "<number>)"));
  }
  return id;
}

std::string UploadName(int64_t id) { return absl::StrCat("uploads/", FormatId('U', id)); }

absl::StatusOr<int64_t> ParseUploadName(absl::string_view name) {
  if (!absl::StartsWith(name, "uploads/")) {
    return absl::InvalidArgumentError(
        absl::StrCat("malformed upload resource name '", name, "' (expected uploads/U<number>)"));
  }
  return ParseId('U', name.substr(8), "upload");
}

absl::Status ValidateOrchardName(absl::string_view name) {
  if (name.empty()) return absl::InvalidArgumentError("orchard name is required");
  if (name.size() > 64) return absl::InvalidArgumentError("orchard name is longer than 64");
  for (char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) {
      return absl::InvalidArgumentError(absl::StrCat(
          "orchard name '", name, "' may only hold letters, digits, '.', '_' and '-'"));
    }
  }
  return absl::OkStatus();
}

absl::Status ValidateDate(absl::string_view date) {
  static constexpr int kDays[] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  auto bad = [&] {
    return absl::InvalidArgumentError(
        absl::StrCat("date '", date, "' is not a calendar date YYYY-MM-DD"));
  };
  if (date.size() != 10 || date[4] != '-' || date[7] != '-') return bad();
  int y = 0, m = 0, d = 0;
  if (!absl::SimpleAtoi(date.substr(0, 4), &y) || !absl::SimpleAtoi(date.substr(5, 2), &m) ||
      !absl::SimpleAtoi(date.substr(8, 2), &d)) {
    return bad();
  }
  bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  if (y < 1970 || m < 1 || m > 12 || d < 1 || d > kDays[m - 1] || (m == 2 && d == 29 && !leap)) {
    return bad();
  }
  return absl::OkStatus();
}

absl::Status ValidateRowName(absl::string_view row) {
  if (row.size() > 64) return absl::InvalidArgumentError("row name is longer than 64");
  for (char c : row) {
    if (!std::isprint(static_cast<unsigned char>(c))) {
      return absl::InvalidArgumentError("row name holds non-printable characters");
    }
  }
  return absl::OkStatus();
}

absl::Status ValidateTreeId(absl::string_view id) {
  if (id.empty()) return absl::InvalidArgumentError("tree id is required");
  if (id.size() > 64) return absl::InvalidArgumentError("tree id is longer than 64");
  for (char c : id) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) {
      return absl::InvalidArgumentError(
          absl::StrCat("tree id '", id, "' may only hold letters, digits, '.', '_' and '-'"));
    }
  }
  return absl::OkStatus();
}

absl::Status ValidateFileName(absl::string_view file_name) {
  if (file_name.empty()) return absl::InvalidArgumentError("file_name is required");
  if (file_name.size() > 255) return absl::InvalidArgumentError("file_name is longer than 255");
  if (file_name.find('/') != absl::string_view::npos ||
      file_name.find('\0') != absl::string_view::npos || file_name == "." || file_name == "..") {
    return absl::InvalidArgumentError(
        absl::StrCat("file_name '", file_name, "' must be a plain file name, not a path"));
  }
  return absl::OkStatus();
}

}  // namespace orchard::api
