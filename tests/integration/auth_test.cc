// API tokens: missing or wrong -> UNAUTHENTICATED/401, out of scope or role ->
// PERMISSION_DENIED/403; health checks need none.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "client/cli/sha256_file.h"
#include "tests/integration/server_test.h"

namespace orchard::integration {
namespace {

class AuthTest : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    if (HasFatalFailure()) return;
    ASSERT_TRUE(api_->CreateOrchard("alpha").ok());
    ASSERT_TRUE(api_->CreateOrchard("beta").ok());
  }

  std::string CreateToken(v1::Role role, const std::string& orchard) {
    v1::CreateTokenResponse response;
    const grpc::Status s = api_->CreateToken(role, orchard, "test", &response);
    EXPECT_TRUE(s.ok()) << StatusText(s);
    EXPECT_FALSE(response.secret().empty());
    return response.secret();
  }

  static grpc::Status ListOrchards(ApiClient& client) {
    v1::ListOrchardsResponse response;
    return client.orchards().ListOrchards(client.Context().get(), v1::ListOrchardsRequest(),
                                          &response);
  }

  static grpc::Status Counts(ApiClient& client, const std::string& orchard) {
    v1::GetCountsRequest request;
    request.set_orchard(orchard);
    request.set_group_by(v1::COUNT_GROUP_BY_SESSION);
    v1::GetCountsResponse response;
    return client.queries().GetCounts(client.Context().get(), request, &response);
  }

  static grpc::Status Upload(ApiClient& client, const std::string& orchard) {
    v1::CreateUploadRequest request;
    request.set_orchard(orchard);
    request.set_file_name("x.bag");
    request.set_size_bytes(1000);
    request.set_sha256(cli::Sha256Hex("x"));
    v1::CreateUploadResponse response;
    return client.uploads().CreateUpload(client.Context().get(), request, &response);
  }
};

TEST_F(AuthTest, MissingTokenIsUnauthenticated) {
  ApiClient anonymous = Client("");
  EXPECT_EQ(ListOrchards(anonymous).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Counts(anonymous, "alpha").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Upload(anonymous, "alpha").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  auto rest = RestGet("/v1/orchards", "");
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->status, 401);
}

TEST_F(AuthTest, WrongTokenIsUnauthenticated) {
  ApiClient wrong = Client("not-a-real-token");
  EXPECT_EQ(ListOrchards(wrong).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Upload(wrong, "alpha").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  // A real token with one character changed is just as wrong.
  std::string almost = server_->admin_token();
  almost.back() = almost.back() == 'a' ? 'b' : 'a';
  ApiClient tampered = Client(almost);
  EXPECT_EQ(ListOrchards(tampered).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  auto rest = RestGet("/v1/orchards", "not-a-real-token");
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->status, 401);
}

TEST_F(AuthTest, AdminTokenIsAccepted) {
  EXPECT_TRUE(ListOrchards(*api_).ok());
  auto rest = RestGet("/v1/orchards", server_->admin_token());
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->status, 200);
  EXPECT_THAT(rest->body, ::testing::HasSubstr("alpha"));
}

TEST_F(AuthTest, OutOfScopeTokenIsPermissionDenied) {
  ApiClient viewer = Client(CreateToken(v1::ROLE_VIEWER, "alpha"));
  EXPECT_TRUE(Counts(viewer, "alpha").ok());
  EXPECT_EQ(Counts(viewer, "beta").error_code(), grpc::StatusCode::PERMISSION_DENIED);
  auto in_scope = RestGet("/v1/orchards/alpha/counts?group_by=COUNT_GROUP_BY_TREE",
                          CreateToken(v1::ROLE_VIEWER, "alpha"));
  ASSERT_TRUE(in_scope);
  EXPECT_EQ(in_scope->status, 200) << in_scope->body;
  auto out_of_scope = RestGet("/v1/orchards/beta/counts?group_by=COUNT_GROUP_BY_TREE",
                              CreateToken(v1::ROLE_VIEWER, "alpha"));
  ASSERT_TRUE(out_of_scope);
  EXPECT_EQ(out_of_scope->status, 403);

  ApiClient uploader = Client(CreateToken(v1::ROLE_UPLOADER, "alpha"));
  EXPECT_TRUE(Upload(uploader, "alpha").ok());
  EXPECT_EQ(Upload(uploader, "beta").error_code(), grpc::StatusCode::PERMISSION_DENIED);
}

TEST_F(AuthTest, RoleTooLowIsPermissionDenied) {
  ApiClient viewer = Client(CreateToken(v1::ROLE_VIEWER, ""));
  EXPECT_TRUE(ListOrchards(viewer).ok());
  EXPECT_EQ(Upload(viewer, "alpha").error_code(), grpc::StatusCode::PERMISSION_DENIED);
  v1::ListTokensResponse tokens;
  EXPECT_EQ(viewer.tokens()
                .ListTokens(viewer.Context().get(), v1::ListTokensRequest(), &tokens)
                .error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  ApiClient uploader = Client(CreateToken(v1::ROLE_UPLOADER, ""));
  v1::CreateTokenResponse escalated;
  EXPECT_EQ(uploader.CreateToken(v1::ROLE_ADMIN, "", "escalate", &escalated).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
}

TEST_F(AuthTest, DeletedTokenIsRejected) {
  v1::CreateTokenResponse created;
  ASSERT_TRUE(api_->CreateToken(v1::ROLE_VIEWER, "", "short-lived", &created).ok());
  ApiClient holder = Client(created.secret());
  EXPECT_TRUE(ListOrchards(holder).ok());
  v1::DeleteTokenRequest request;
  request.set_id(created.token().id());
  v1::DeleteTokenResponse deleted;
  ASSERT_TRUE(api_->tokens().DeleteToken(api_->Context().get(), request, &deleted).ok());
  EXPECT_EQ(ListOrchards(holder).error_code(), grpc::StatusCode::UNAUTHENTICATED);
}

TEST_F(AuthTest, HealthChecksNeedNoToken) {
  EXPECT_TRUE(HealthServing());
  for (const char* path : {"/healthz", "/readyz"}) {
    auto r = RestGet(path, "");
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 200) << path;
  }
}

TEST_F(AuthTest, TokensAreStoredHashed) {
  const std::string secret = CreateToken(v1::ROLE_VIEWER, "");
  std::ifstream db(server_->data_dir() + "/orchard.db", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(db)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes.find(secret), std::string::npos);
  std::ifstream wal(server_->data_dir() + "/orchard.db-wal", std::ios::binary);
  const std::string wal_bytes((std::istreambuf_iterator<char>(wal)),
                              std::istreambuf_iterator<char>());
  EXPECT_EQ(wal_bytes.find(secret), std::string::npos);
}

}  // namespace
}  // namespace orchard::integration
