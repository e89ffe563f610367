#pragma once

#include <gtest/gtest.h>
#include <httplib.h>

#include <memory>
#include <string>
#include <vector>

#include "tests/integration/api_client.h"
#include "tests/integration/server_process.h"
#include "tests/integration/test_bags.h"

namespace orchard::integration {

// A fixture with a fresh orchardd per test (own data dir), an admin client,
// and a scratch directory for bags.
class ServerTest : public ::testing::Test {
 protected:
  // Extra orchardd arguments for this fixture.
  virtual std::vector<std::string> ServerArgs() const { return {}; }

  void SetUp() override;
  void TearDown() override;

  // Restart (SIGTERM, start) and reconnect the admin client.
  void RestartServer();
  // A client with another token ("" for none).
  ApiClient Client(const std::string& token) const;
  // Writes a test bag into the scratch dir.
  std::string MakeBag(const std::string& name, const TestBagOptions& options = {});
  std::string ScratchFile(const std::string& name) const { return scratch_.File(name); }
  // GET/POST on the REST port with an optional bearer token.
  httplib::Result RestGet(const std::string& path, const std::string& token) const;
  // gRPC health check of the whole server, no token.
  bool HealthServing() const;

  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<ApiClient> api_;

 private:
  TempDir scratch_;
};

// Files under `dir` whose size is `size` and SHA-256 is `sha256`.
int CountStoredCopies(const std::string& dir, int64_t size, const std::string& sha256);

// "CODE: message" for assertion output.
std::string StatusText(const grpc::Status& s);

// Lower-cased copy.
std::string Lower(std::string s);

}  // namespace orchard::integration
