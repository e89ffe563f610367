#include "server/api/page_token.h"

#include <gtest/gtest.h>

namespace orchard::api {
namespace {

TEST(PageTokenTest, RoundTripBoundToRequest) {
  std::string t = EncodePageToken("sessions:farm", 42);
  EXPECT_EQ(*DecodePageToken(t, "sessions:farm"), 42);
  EXPECT_EQ(DecodePageToken(t, "sessions:other").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(*DecodePageToken("", "x"), 0);
  EXPECT_FALSE(DecodePageToken("garbage!!", "x").ok());
}

TEST(PageTokenTest, PageSizeDefaultsAndClamps) {
  EXPECT_EQ(*PageSize(0, 100, 1000), 100);
  EXPECT_EQ(*PageSize(5, 100, 1000), 5);
  EXPECT_EQ(*PageSize(5000, 100, 1000), 1000);
  EXPECT_FALSE(PageSize(-1, 100, 1000).ok());
}

}  // namespace
}  // namespace orchard::api
