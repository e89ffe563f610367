#pragma once

#include <google/protobuf/message.h>
#include <google/protobuf/timestamp.pb.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace orchard::cli {

// Human output: left-aligned columns under an upper-case header.
class Table {
 public:
  explicit Table(std::vector<std::string> header) : header_(std::move(header)) {}

  void AddRow(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  bool empty() const { return rows_.empty(); }
  void Print(std::ostream& out) const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

// Machine output: one JSON document on `out`, indented, newline-terminated.
void PrintJson(const nlohmann::json& document, std::ostream& out);

// A protobuf message (e.g. a google.protobuf.Struct) in protobuf's JSON mapping.
nlohmann::json ProtoToJson(const google::protobuf::Message& message);

// RFC 3339 UTC ("2024-06-12T08:30:00Z"); empty for an unset timestamp.
std::string FormatTimestamp(const google::protobuf::Timestamp& t);

// "12.3 MB" style sizes and "0.47" style fractions for tables.
std::string FormatBytes(int64_t bytes);
std::string FormatDouble(double value, int precision);

}  // namespace orchard::cli
