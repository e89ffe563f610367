#include "client/cli/job_params.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace orchard::cli {
namespace {

TEST(JobParamsTest, ValuesAreJsonWhenTheyParseElseStrings) {
  EXPECT_EQ(ParseParamValue("false"), nlohmann::json(false));
  EXPECT_EQ(ParseParamValue("0.2"), nlohmann::json(0.2));
  EXPECT_EQ(ParseParamValue("[1, 2]"), nlohmann::json::array({1, 2}));
  EXPECT_EQ(ParseParamValue("\"7\""), nlohmann::json("7"));
  EXPECT_EQ(ParseParamValue("builtin"), nlohmann::json("builtin"));
  EXPECT_EQ(ParseParamValue("models/a.onnx"), nlohmann::json("models/a.onnx"));
  EXPECT_EQ(ParseParamValue(""), nlohmann::json(""));
}

TEST(JobParamsTest, FlagsOverrideTheFile) {
  const std::string path = ::testing::TempDir() + "/params_test.json";
  {
    std::ofstream out(path);
    out << R"({"segmentation.backend": "onnx", "fusion.depth_gating": true})";
  }
  nlohmann::json params;
  const absl::Status s =
      BuildJobParameters({"fusion.depth_gating=false", "a.b=x=y"}, path, &params);
  ASSERT_TRUE(s.ok()) << s;
  EXPECT_EQ(params, nlohmann::json({{"segmentation.backend", "onnx"},
                                    {"fusion.depth_gating", false},
                                    {"a.b", "x=y"}}));
  std::remove(path.c_str());
}

TEST(JobParamsTest, BadInput) {
  nlohmann::json out;
  EXPECT_EQ(BuildJobParameters({"novalue"}, "", &out).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildJobParameters({"=1"}, "", &out).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildJobParameters({}, "/nonexistent.json", &out).code(), absl::StatusCode::kNotFound);
  const std::string path = ::testing::TempDir() + "/params_list.json";
  {
    std::ofstream out(path);
    out << "[1, 2]";
  }
  const absl::Status list = BuildJobParameters({}, path, &out);
  EXPECT_EQ(list.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(list.message().find("expected a JSON object"), absl::string_view::npos);
  std::remove(path.c_str());
  ASSERT_TRUE(BuildJobParameters({}, "", &out).ok());
  EXPECT_TRUE(out.is_object());
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace orchard::cli
