#include "server/api/ids.h"

#include <gtest/gtest.h>

namespace orchard::api {
namespace {

TEST(IdsTest, RoundTrip) {
  EXPECT_EQ(FormatId('S', 12), "S12");
  EXPECT_EQ(*ParseId('S', "S12", "session"), 12);
  EXPECT_EQ(*ParseId('S', "12", "session"), 12);
  EXPECT_EQ(*ParseUploadName(UploadName(4)), 4);
}

TEST(IdsTest, RejectsMalformedIdsNamingThem) {
  for (const char* bad : {"", "S", "S-1", "S0", "J12", "S12x", "S1 2", "../S1"}) {
    auto r = ParseId('S', bad, "session");
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(std::string(r.status().message()).find("session"), std::string::npos);
  }
  EXPECT_FALSE(ParseUploadName("U4").ok());
  EXPECT_FALSE(ParseUploadName("uploads/../U4").ok());
}

TEST(IdsTest, Validators) {
  EXPECT_TRUE(ValidateOrchardName("farm_1.a-b").ok());
  EXPECT_FALSE(ValidateOrchardName("").ok());
  EXPECT_FALSE(ValidateOrchardName("a/b").ok());
  EXPECT_FALSE(ValidateOrchardName(std::string(65, 'a')).ok());
  EXPECT_TRUE(ValidateDate("2024-02-29").ok());
  EXPECT_FALSE(ValidateDate("2023-02-29").ok());
  EXPECT_FALSE(ValidateDate("2024-13-01").ok());
  EXPECT_FALSE(ValidateDate("24-06-12").ok());
  EXPECT_TRUE(ValidateFileName("session_0.bag").ok());
  EXPECT_FALSE(ValidateFileName("../x.bag").ok());
  EXPECT_FALSE(ValidateFileName("..").ok());
  EXPECT_FALSE(ValidateRowName(std::string("a\nb")).ok());
}

}  // namespace
}  // namespace orchard::api
