#pragma once

#include <cstdint>
#include <string>

#include "absl/status/status.h"

namespace orchard::server {

// Everything orchardd can be told, from flags or a --config file (INI/TOML,
// the same keys as the long flag names).
struct ServerConfig {
  std::string data_dir;
  std::string grpc_addr = "127.0.0.1:50051";
  std::string http_addr = "127.0.0.1:8080";
  int workers = 1;
  int64_t max_upload_bytes = int64_t{64} << 30;
  int64_t min_free_disk_bytes = int64_t{512} << 20;
  std::string tls_cert;
  std::string tls_key;
  std::string web_root;
  std::string log_level = "info";
  int job_stage_delay_ms = 0;
  // A job running longer than this fails, naming the limit (0: no limit).
  double job_time_limit_s = 6 * 3600.0;
  // Rig calibration (rig.yaml format): topics, intrinsics, extrinsic, time offset for bags that
  // do not carry them.
  std::string calibration;

  absl::Status Validate() const;
};

// Splits "HOST:PORT" (port 0 picks a free one).
absl::Status SplitHostPort(const std::string& addr, std::string* host, int* port);

}  // namespace orchard::server
