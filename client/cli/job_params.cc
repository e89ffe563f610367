#include "client/cli/job_params.h"

#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"

namespace orchard::cli {

nlohmann::json ParseParamValue(const std::string& text) {
  nlohmann::json value = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) return text;
  return value;
}

absl::Status BuildJobParameters(const std::vector<std::string>& params,
                                const std::string& params_file, nlohmann::json* out) {
  *out = nlohmann::json::object();
  if (!params_file.empty()) {
    std::ifstream in(params_file, std::ios::binary);
    if (!in) return absl::NotFoundError(absl::StrCat("cannot read ", params_file));
    std::ostringstream text;
    text << in.rdbuf();
    nlohmann::json file = nlohmann::json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
    if (file.is_discarded()) {
      return absl::InvalidArgumentError(absl::StrCat(params_file, ": not valid JSON"));
    }
    if (!file.is_object()) {
      return absl::InvalidArgumentError(
          absl::StrCat(params_file, ": expected a JSON object of options, got ", file.type_name()));
    }
    *out = std::move(file);
  }
  for (const std::string& p : params) {
    const size_t eq = p.find('=');
    if (eq == std::string::npos) {
      return absl::InvalidArgumentError(absl::StrCat("--param '", p, "' is not key=value"));
    }
    const std::string key = p.substr(0, eq);
    if (key.empty())
      return absl::InvalidArgumentError(absl::StrCat("--param '", p, "' has no key"));
    (*out)[key] = ParseParamValue(p.substr(eq + 1));
  }
  return absl::OkStatus();
}

}  // namespace orchard::cli
