#include "server/server_config.h"

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace orchard::server {

absl::Status SplitHostPort(const std::string& addr, std::string* host, int* port) {
  size_t colon = addr.rfind(':');
  if (colon == std::string::npos || colon == 0) {
    return absl::InvalidArgumentError(absl::StrCat("address '", addr, "' is not HOST:PORT"));
  }
  *host = addr.substr(0, colon);
  if (host->size() > 2 && host->front() == '[' && host->back() == ']') {
    *host = host->substr(1, host->size() - 2);
  }
  if (!absl::SimpleAtoi(addr.substr(colon + 1), port) || *port < 0 || *port > 65535) {
    return absl::InvalidArgumentError(absl::StrCat("address '", addr, "' has a bad port"));
  }
  return absl::OkStatus();
}

absl::Status ServerConfig::Validate() const {
  if (data_dir.empty()) return absl::InvalidArgumentError("--data-dir is required");
  std::string host;
  int port = 0;
  if (absl::Status s = SplitHostPort(grpc_addr, &host, &port); !s.ok()) return s;
  if (absl::Status s = SplitHostPort(http_addr, &host, &port); !s.ok()) return s;
  if (workers < 1 || workers > 64) return absl::InvalidArgumentError("--workers must be 1..64");
  if (max_upload_bytes <= 0) return absl::InvalidArgumentError("--max-upload-bytes must be > 0");
  if (min_free_disk_bytes < 0) {
    return absl::InvalidArgumentError("--min-free-disk-bytes must be >= 0");
  }
  if (tls_cert.empty() != tls_key.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key go together");
  }
  if (!(job_time_limit_s >= 0.0)) {
    return absl::InvalidArgumentError("--job-time-limit-s must be >= 0 (0: no limit)");
  }
  if (job_stage_delay_ms < 0) {
    return absl::InvalidArgumentError("--job-stage-delay-ms must be >= 0");
  }
  return absl::OkStatus();
}

}  // namespace orchard::server
