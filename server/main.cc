// orchardd: wiring only. Store, jobs, service core, gRPC and REST front ends.
#include <fcntl.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include "CLI/CLI.hpp"
#include "absl/strings/str_cat.h"
#include "geometry/rig_calibration.h"
#include "server/api/admin_token.h"
#include "server/api/grpc_services.h"
#include "server/api/metrics.h"
#include "server/api/rest_server.h"
#include "server/api/service_core.h"
#include "server/bag/sensor_profile.h"
#include "server/bag/sensor_profile_file.h"
#include "server/jobs/job_queue.h"
#include "server/jobs/localize_job.h"
#include "server/server_config.h"
#include "server/store/blob_store.h"
#include "server/store/sqlite_store.h"
#include "spdlog/sinks/stdout_color_sinks.h"
#include "spdlog/spdlog.h"

namespace orchard::server {
namespace {

int Fail(const absl::Status& s) {
  std::cerr << "orchardd: " << s.message() << std::endl;
  return 1;
}

// One server per data dir: an exclusive lock held for the process's life.
absl::Status LockDataDir(const std::string& dir) {
  std::string path = absl::StrCat(dir, "/orchardd.lock");
  int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (fd < 0 || flock(fd, LOCK_EX | LOCK_NB) != 0) {
    return absl::FailedPreconditionError(
        absl::StrCat("data dir ", dir, " is in use by another orchardd (", path, ")"));
  }
  return absl::OkStatus();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::shared_ptr<grpc::ServerCredentials> GrpcCredentials(const ServerConfig& c) {
  if (c.tls_cert.empty()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions opts;
  opts.pem_key_cert_pairs.push_back({ReadFile(c.tls_key), ReadFile(c.tls_cert)});
  return grpc::SslServerCredentials(opts);
}

std::string DefaultWebRoot(const char* argv0) {
  std::filesystem::path exe = std::filesystem::weakly_canonical(argv0);
  std::filesystem::path installed = exe.parent_path() / ".." / "share" / "orchard" / "web";
  if (std::filesystem::exists(installed / "index.html")) return installed.string();
  return ORCHARD_SOURCE_WEB_ROOT;
}

int Run(const ServerConfig& config, const char* argv0) {
  if (absl::Status s = config.Validate(); !s.ok()) return Fail(s);
  spdlog::set_default_logger(spdlog::stderr_color_mt("orchardd"));
  spdlog::set_level(spdlog::level::from_str(config.log_level));
  std::error_code ec;
  std::filesystem::create_directories(config.data_dir, ec);
  if (ec) return Fail(absl::UnavailableError(absl::StrCat("cannot create ", config.data_dir)));
  if (absl::Status s = LockDataDir(config.data_dir); !s.ok()) return Fail(s);

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  auto store = store::SqliteStore::Open(config.data_dir + "/orchard.db");
  if (!store.ok()) return Fail(store.status());
  spdlog::info("database {} at schema version {}", config.data_dir + "/orchard.db",
               (*store)->schema_version());
  auto blobs = store::BlobStore::Open(config.data_dir);
  if (!blobs.ok()) return Fail(blobs.status());
  auto admin = api::EnsureAdminToken(store->get(), config.data_dir);
  if (!admin.ok()) return Fail(admin.status());
  if (*admin) {
    std::cout << "admin token (also in " << config.data_dir << "/admin.token): " << **admin
              << std::endl;
  }

  jobs::JobQueueOptions qopts;
  qopts.workers = config.workers;
  qopts.stage_delay_ms = config.job_stage_delay_ms;
  qopts.time_limit_s = config.job_time_limit_s;
  jobs::JobQueue queue(store->get(), &*blobs, qopts);
  jobs::LocalizeJobConfig localize;
  if (!config.calibration.empty()) {
    auto profile = bag::LoadSensorProfile(config.calibration);
    if (!profile.ok()) return Fail(profile.status());
    auto rig = geometry::LoadRigCalibration(config.calibration);
    if (!rig.ok()) return Fail(rig.status());
    localize.profile = *profile;
    localize.calibration = *rig;
  }
  queue.Register(store::JobKind::kLocalize,
                 [localize](jobs::JobContext& ctx) { return jobs::RunLocalizeJob(ctx, localize); });

  api::ServiceLimits limits;
  limits.max_upload_bytes = config.max_upload_bytes;
  limits.min_free_disk_bytes = config.min_free_disk_bytes;
  api::ServiceCore core(store->get(), &*blobs, &queue, limits);
  api::Metrics metrics;
  store::Store* st = store->get();
  metrics.SetCollectCallback([st](api::Metrics& m) {
    auto counts = st->CountJobsByState();
    if (!counts.ok()) return;
    for (auto s : {store::JobState::kQueued, store::JobState::kRunning, store::JobState::kSucceeded,
                   store::JobState::kFailed, store::JobState::kCancelled}) {
      double n = 0;
      for (const auto& [state, c] : *counts) {
        if (state == s) n = static_cast<double>(c);
      }
      m.SetJobCount(store::ToString(s), n);
    }
  });

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int grpc_port = 0;
  builder.AddListeningPort(config.grpc_addr, GrpcCredentials(config), &grpc_port);
  builder.SetMaxReceiveMessageSize(4 << 20);
  auto services = api::MakeGrpcServices(&core, &metrics);
  for (auto& s : services) builder.RegisterService(s.get());
  std::unique_ptr<grpc::Server> grpc_server = builder.BuildAndStart();
  if (!grpc_server || grpc_port == 0) {
    return Fail(absl::UnavailableError(absl::StrCat("cannot listen on ", config.grpc_addr)));
  }
  grpc_server->GetHealthCheckService()->SetServingStatus(false);
  std::string grpc_host, http_host;
  int ignored_port = 0, http_port = 0;
  SplitHostPort(config.grpc_addr, &grpc_host, &ignored_port).IgnoreError();
  SplitHostPort(config.http_addr, &http_host, &http_port).IgnoreError();

  api::RestOptions ropts;
  ropts.web_root = config.web_root.empty() ? DefaultWebRoot(argv0) : config.web_root;
  ropts.tls_cert = config.tls_cert;
  ropts.tls_key = config.tls_key;
  api::RestServer rest(&core, &metrics, ropts);
  absl::StatusOr<int> bound = rest.Bind(http_host, http_port);
  if (!bound.ok()) return Fail(bound.status());
  std::thread rest_thread([&rest] { rest.Serve(); });

  if (absl::Status s = queue.Start(); !s.ok()) {
    rest.Stop();
    rest_thread.join();
    return Fail(s);
  }
  grpc_server->GetHealthCheckService()->SetServingStatus(true);
  std::cout << "grpc listening on " << grpc_host << ":" << grpc_port << std::endl;
  std::cout << "http listening on " << http_host << ":" << *bound << std::endl;
  spdlog::info("orchardd ready: data dir {}, {} worker(s), dashboard http://{}:{}/",
               config.data_dir, config.workers, http_host, *bound);

  int sig = 0;
  sigwait(&signals, &sig);
  spdlog::info("signal {}: shutting down (running jobs checkpoint at their next stage)", sig);
  grpc_server->GetHealthCheckService()->SetServingStatus(false);
  rest.Stop();
  rest_thread.join();
  grpc_server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
  queue.Stop();
  spdlog::info("orchardd stopped");
  return 0;
}

}  // namespace
}  // namespace orchard::server

int main(int argc, char** argv) {
  orchard::server::ServerConfig c;
  CLI::App app{"orchardd: the Orchard4D mapping server (gRPC + REST/JSON + dashboard + jobs)"};
  app.set_config("--config", "", "read options from an INI/TOML file (keys = long flag names)");
  app.add_option("--data-dir", c.data_dir, "database and stored bags live here")->required();
  app.add_option("--grpc-addr", c.grpc_addr, "gRPC listen address (port 0: pick a free one)")
      ->capture_default_str();
  app.add_option("--http-addr", c.http_addr, "REST/dashboard listen address (port 0: pick one)")
      ->capture_default_str();
  app.add_option("--workers", c.workers,
                 "job worker threads (the jobs of one orchard run one at a time, in order)")
      ->capture_default_str();
  app.add_option("--max-upload-bytes", c.max_upload_bytes, "largest accepted bag")
      ->capture_default_str();
  app.add_option("--min-free-disk-bytes", c.min_free_disk_bytes,
                 "refuse uploads that would leave less free disk than this")
      ->capture_default_str();
  app.add_option("--tls-cert", c.tls_cert, "PEM certificate: serve gRPC and HTTP over TLS");
  app.add_option("--tls-key", c.tls_key, "PEM private key for --tls-cert");
  app.add_option("--web-root", c.web_root, "dashboard files (default: the built-in copy)");
  app.add_option("--log-level", c.log_level, "trace|debug|info|warn|error")->capture_default_str();
  app.add_option("--calibration", c.calibration,
                 "rig calibration (rig.yaml format) for bags without camera_info or /tf_static");
  app.add_option("--job-time-limit-s", c.job_time_limit_s,
                 "a job running longer than this fails, naming the limit (0: no limit)")
      ->capture_default_str();
  app.add_option("--job-stage-delay-ms", c.job_stage_delay_ms,
                 "testing aid: sleep this long at every job stage boundary")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return orchard::server::Run(c, argv[0]);
}
