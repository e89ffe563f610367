#include "tests/integration/server_test.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "client/cli/sha256_file.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace orchard::integration {

void ServerTest::SetUp() {
  server_ = std::make_unique<ServerProcess>(ServerArgs());
  const absl::Status started = server_->Start();
  ASSERT_TRUE(started.ok()) << started;
  api_ = std::make_unique<ApiClient>(server_->Channel(), server_->admin_token());
}

void ServerTest::TearDown() {
  if (HasFailure() && server_ != nullptr) {
    std::cerr << "---- orchardd log ----\n" << server_->Log() << "----------------------\n";
  }
  api_.reset();
  server_.reset();
}

void ServerTest::RestartServer() {
  api_.reset();
  const absl::Status restarted = server_->Restart();
  ASSERT_TRUE(restarted.ok()) << restarted;
  api_ = std::make_unique<ApiClient>(server_->Channel(), server_->admin_token());
}

ApiClient ServerTest::Client(const std::string& token) const {
  return ApiClient(server_->Channel(), token);
}

std::string ServerTest::MakeBag(const std::string& name, const TestBagOptions& options) {
  const std::string path = scratch_.File(name);
  WriteTestBag(path, options);
  return path;
}

httplib::Result ServerTest::RestGet(const std::string& path, const std::string& token) const {
  httplib::Client client(server_->http_host(), server_->http_port());
  client.set_read_timeout(30, 0);
  httplib::Headers headers;
  if (!token.empty()) headers.emplace("Authorization", "Bearer " + token);
  return client.Get(path.c_str(), headers);
}

bool ServerTest::HealthServing() const {
  auto stub = grpc::health::v1::Health::NewStub(server_->Channel());
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::health::v1::HealthCheckRequest request;
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status s = stub->Check(&context, request, &response);
  return s.ok() && response.status() == grpc::health::v1::HealthCheckResponse::SERVING;
}

int CountStoredCopies(const std::string& dir, int64_t size, const std::string& sha256) {
  int copies = 0;
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec);
       it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    if (!it->is_regular_file(ec) || static_cast<int64_t>(it->file_size(ec)) != size) continue;
    auto sha = cli::Sha256File(it->path().string());
    if (sha.ok() && *sha == sha256) ++copies;
  }
  return copies;
}

std::string StatusText(const grpc::Status& s) {
  return std::to_string(static_cast<int>(s.error_code())) + ": " + s.error_message();
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace orchard::integration
