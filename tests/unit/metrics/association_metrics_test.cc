#include "metrics/association_metrics.h"

#include <gtest/gtest.h>

#include "metrics/identity_resolution.h"

namespace orchard::metrics {
namespace {

TEST(AssociationMetricsTest, CountsEachKindOfLink) {
  // a0-b0 right; a1-b2 wrong (true fruits differ); a2-b1 one end unmatched; a3 and b3 are the
  // same true fruit but unlinked; a4 unmatched and unlinked.
  const std::vector<FruitLinkLabel> a = {
      {"I0", "F0"}, {"I1", "F1"}, {"I2", "F2"}, {"", "F3"}, {"", ""}};
  const std::vector<FruitLinkLabel> b = {{"I0", "F0"}, {"I2", ""}, {"I1", "F9"}, {"I7", "F3"}};
  const AssociationScore s = ScoreAssociation(a, b);
  EXPECT_EQ(s.predicted_links, 3);
  EXPECT_EQ(s.true_links, 2);  // F0, F3
  EXPECT_EQ(s.tp, 1);
  EXPECT_EQ(s.fp, 2);
  EXPECT_EQ(s.fn, 1);
  EXPECT_DOUBLE_EQ(*s.precision, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(*s.recall, 0.5);
  EXPECT_DOUBLE_EQ(*s.f1, 0.4);
}

TEST(AssociationMetricsTest, WrongLinkOfAMatchedFruitIsAlsoAMiss) {
  const std::vector<FruitLinkLabel> a = {{"I0", "F0"}, {"I1", "F1"}};
  const std::vector<FruitLinkLabel> b = {{"I1", "F0"}, {"I0", "F1"}};
  const AssociationScore s = ScoreAssociation(a, b);
  EXPECT_EQ(s.tp, 0);
  EXPECT_EQ(s.fp, 2);
  EXPECT_EQ(s.fn, 2);
  EXPECT_DOUBLE_EQ(*s.f1, 0.0);
}

TEST(AssociationMetricsTest, EmptyScoresAreUndefined) {
  const AssociationScore s = ScoreAssociation({}, {{"", "F1"}});
  EXPECT_EQ(s.predicted_links + s.true_links, 0);
  EXPECT_FALSE(s.precision.has_value());
  EXPECT_FALSE(s.recall.has_value());
  EXPECT_FALSE(s.f1.has_value());
}

EstimatedMap TwoSessions() {
  EstimatedMap map;
  map.sessions.push_back({"S1", "2024-06-12", {}});
  map.sessions.push_back({"S2", "2024-07-04", {}});
  map.sessions[0].fruits.push_back({"a", {}, {}, "", "I1"});
  map.sessions[0].fruits.push_back({"b", {}, {}, "", ""});
  map.sessions[1].fruits.push_back({"c", {}, {}, "", ""});
  map.sessions[1].fruits.push_back({"d", {}, {}, "", ""});
  return map;
}

TEST(IdentityResolutionTest, FieldsAndMembersCombine) {
  EstimatedMap map = TwoSessions();
  map.identities.push_back({"I1", {{"S1", "a"}, {"S2", "d"}}});
  map.identities.push_back({"I2", {{"S1", "b"}}});
  const absl::StatusOr<std::vector<std::vector<std::string>>> ids = ResolveIdentities(map);
  ASSERT_TRUE(ids.ok()) << ids.status();
  EXPECT_EQ((*ids)[0], (std::vector<std::string>{"I1", "I2"}));
  EXPECT_EQ((*ids)[1], (std::vector<std::string>{"", "I1"}));
}

TEST(IdentityResolutionTest, InconsistenciesAreNamed) {
  auto message = [](const EstimatedMap& map) {
    const auto r = ResolveIdentities(map);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
    return std::string(r.status().message());
  };
  EstimatedMap map = TwoSessions();
  map.identities.push_back({"I9", {{"S1", "a"}}});  // a says I1
  EXPECT_NE(message(map).find("fruit a of session S1 has identity I1"), std::string::npos);

  map = TwoSessions();
  map.identities.push_back({"I5", {{"S2", "c"}, {"S2", "d"}}});
  EXPECT_NE(message(map).find("identity I5 has two members in session S2"), std::string::npos);

  map = TwoSessions();
  map.identities.push_back({"I5", {{"S3", "c"}}});
  EXPECT_NE(message(map).find("S3"), std::string::npos);

  map = TwoSessions();
  map.identities.push_back({"I5", {{"S2", "zz"}}});
  EXPECT_NE(message(map).find("zz"), std::string::npos);

  map = TwoSessions();
  map.sessions[0].fruits[1].identity = "I1";
  EXPECT_NE(message(map).find("identity I1 has two fruits in session S1"), std::string::npos);

  map = TwoSessions();
  map.sessions[1].fruits[1].id = "c";
  EXPECT_NE(message(map).find("two fruits with the id c"), std::string::npos);

  map = TwoSessions();
  map.sessions[1].id = "S1";
  EXPECT_NE(message(map).find("two sessions"), std::string::npos);
}

}  // namespace
}  // namespace orchard::metrics
