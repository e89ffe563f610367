// Copyright 2024 Orchard4D authors.

#include "server/bag/simple_yaml.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace orchard::bag {
namespace {

using ::testing::HasSubstr;

TEST(SimpleYamlTest, FlattensNestedMappings) {
  absl::StatusOr<FlatConfig> config = ParseSimpleYaml(
      "%YAML 1.2\n"
      "---\n"
      "lidar:   # the LiDAR\n"
      "  model: OS-0-128\n"
      "  points_topic: /ouster/points   # after the driver\n"
      "  beams:\n"
      "    count: 128\n"
      "lidar-x: 1\n"
      "camera:\n"
      "  topic: '/spinnaker/image_raw'\n"
      "  note: \"a # is not a comment here\"\n"
      "  intrinsics_by_session:\n"
      "    2024-06-12: [1408.32, 1407.65,\n"
      "                 1249.03, 1032.24]\n"
      "  distortion: [-0.0233, 0.0227]\n"
      "  list:\n"
      "    - a\n"
      "    - b\n"
      "top: {a: 1, b: 2}\n"
      "text: |\n"
      "  line one\n"
      "  line two\n"
      "empty:\n"
      "last: it's\r\n");
  ASSERT_TRUE(config.ok()) << config.status();
  const FlatConfig& c = *config;
  EXPECT_EQ(c.at("lidar.model"), "OS-0-128");
  EXPECT_EQ(c.at("lidar.points_topic"), "/ouster/points");
  EXPECT_EQ(c.at("lidar.beams.count"), "128");
  EXPECT_EQ(c.count("lidar"), 0u);  // a mapping, not a value
  EXPECT_EQ(c.count("lidar.beams"), 0u);
  EXPECT_EQ(c.at("camera.topic"), "/spinnaker/image_raw");
  EXPECT_EQ(c.at("camera.note"), "a # is not a comment here");
  EXPECT_EQ(c.at("camera.intrinsics_by_session.2024-06-12"),
            "[1408.32, 1407.65, 1249.03, 1032.24]");
  EXPECT_EQ(c.at("camera.distortion"), "[-0.0233, 0.0227]");
  EXPECT_EQ(c.at("camera.list"), "");  // sequences of items are skipped
  EXPECT_EQ(c.at("top"), "{a: 1, b: 2}");
  EXPECT_EQ(c.at("text"), "line one\nline two");
  EXPECT_EQ(c.at("empty"), "");
  EXPECT_EQ(c.at("last"), "it's");
}

TEST(SimpleYamlTest, RejectsWhatItCannotRead) {
  EXPECT_THAT(ParseSimpleYaml("a: 1\nnot a pair\n").status().message(), HasSubstr("line 2"));
  EXPECT_THAT(ParseSimpleYaml("a:\n\tb: 1\n").status().message(), HasSubstr("tabs"));
  EXPECT_FALSE(ParseSimpleYaml("a: \"open\n").ok());
  EXPECT_FALSE(ParseSimpleYaml("a: [1, 2\n").ok());
}

TEST(SimpleYamlTest, EmptyTextIsEmptyConfig) {
  absl::StatusOr<FlatConfig> config = ParseSimpleYaml("# nothing\n\n");
  ASSERT_TRUE(config.ok());
  EXPECT_TRUE(config->empty());
}

}  // namespace
}  // namespace orchard::bag
