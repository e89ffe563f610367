#include "server/api/job_parameters.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "google/protobuf/util/json_util.h"

namespace orchard::api {
namespace {

constexpr size_t kMaxKeyLength = 128;
constexpr size_t kMaxJsonBytes = 64 * 1024;

absl::Status CheckValue(const std::string& key, const google::protobuf::Value& v) {
  switch (v.kind_case()) {
    case google::protobuf::Value::kStructValue:
      return absl::InvalidArgumentError(
          absl::StrCat("parameter '", key,
                       "' holds an object; parameters are a flat object (use dotted keys such as "
                       "'segmentation.backend')"));
    case google::protobuf::Value::kNumberValue:
      if (!std::isfinite(v.number_value())) {
        return absl::InvalidArgumentError(
            absl::StrCat("parameter '", key, "' is not a finite number"));
      }
      return absl::OkStatus();
    case google::protobuf::Value::kListValue:
      for (const google::protobuf::Value& item : v.list_value().values()) {
        if (item.kind_case() == google::protobuf::Value::kStructValue) {
          return absl::InvalidArgumentError(
              absl::StrCat("parameter '", key, "' holds a list with an object in it"));
        }
        if (absl::Status s = CheckValue(key, item); !s.ok()) return s;
      }
      return absl::OkStatus();
    case google::protobuf::Value::KIND_NOT_SET:
      return absl::InvalidArgumentError(absl::StrCat("parameter '", key, "' has no value"));
    default:
      return absl::OkStatus();
  }
}

}  // namespace

absl::StatusOr<std::string> JobParametersToJson(const google::protobuf::Struct& parameters) {
  for (const auto& [key, value] : parameters.fields()) {
    if (key.empty()) return absl::InvalidArgumentError("a parameter name is empty");
    if (key.size() > kMaxKeyLength) {
      return absl::InvalidArgumentError(absl::StrCat("parameter name '", key.substr(0, 32),
                                                     "...' is longer than ", kMaxKeyLength));
    }
    if (absl::Status s = CheckValue(key, value); !s.ok()) return s;
  }
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(parameters, &json);
  if (!status.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("parameters cannot be stored as JSON: ", std::string(status.message())));
  }
  if (json.size() > kMaxJsonBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("parameters are ", json.size(), " bytes of JSON; at most ", kMaxJsonBytes));
  }
  return json;
}

}  // namespace orchard::api
