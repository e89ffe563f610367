#include "client/cli/tree_csv.h"

#include <gtest/gtest.h>

#include <string>

namespace orchard::cli {
namespace {

std::string ErrorOf(const std::string& text, bool latlon = false) {
  absl::StatusOr<std::vector<CsvTree>> trees = ParseTreeCsv(text, latlon, "t.csv");
  EXPECT_FALSE(trees.ok()) << text;
  if (trees.ok()) return "";
  EXPECT_EQ(trees.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(trees.status().message());
}

TEST(TreeCsvTest, SimulatorHeaderWithZ) {
  auto trees = ParseTreeCsv("tree_id,row,x,y,z\nT01,R1,1.5,-2.0,0.1\nT02,R1,3,4,\n", false, "t");
  ASSERT_TRUE(trees.ok()) << trees.status();
  ASSERT_EQ(trees->size(), 2u);
  const CsvTree& a = (*trees)[0];
  EXPECT_EQ(a.line, 2);
  EXPECT_EQ(a.id, "T01");
  EXPECT_EQ(a.row, "R1");
  EXPECT_EQ(a.x, 1.5);
  EXPECT_EQ(a.y, -2.0);
  EXPECT_EQ(a.z, 0.1);
  EXPECT_FALSE(a.lat.has_value());
  EXPECT_FALSE((*trees)[1].z.has_value());  // empty z: none
}

TEST(TreeCsvTest, NoHeaderFourColumnsAreXyUnlessLatLon) {
  auto xy = ParseTreeCsv("T1,R1,10,20\n", false, "t");
  ASSERT_TRUE(xy.ok()) << xy.status();
  EXPECT_EQ((*xy)[0].x, 10.0);
  EXPECT_EQ((*xy)[0].line, 1);
  auto ll = ParseTreeCsv("T1,R1,46.1,11.2\n", true, "t");
  ASSERT_TRUE(ll.ok()) << ll.status();
  EXPECT_FALSE((*ll)[0].x.has_value());
  EXPECT_EQ((*ll)[0].lat, 46.1);
  EXPECT_EQ((*ll)[0].lon, 11.2);
}

TEST(TreeCsvTest, LatLonHeaderAnyOrderCaseCrlfCommentsAndQuotes) {
  auto trees = ParseTreeCsv(
      "\xEF\xBB\xBF# exported layout\r\nLon,Lat,Tree_ID,Row\r\n\r\n11.25,46.5,\"A-1\",\"row, "
      "1\"\r\n",
      false, "t");
  ASSERT_TRUE(trees.ok()) << trees.status();
  ASSERT_EQ(trees->size(), 1u);
  EXPECT_EQ((*trees)[0].id, "A-1");
  EXPECT_EQ((*trees)[0].row, "row, 1");
  EXPECT_EQ((*trees)[0].lat, 46.5);
  EXPECT_EQ((*trees)[0].lon, 11.25);
  EXPECT_EQ((*trees)[0].line, 4);
}

TEST(TreeCsvTest, ErrorsNameTheLine) {
  EXPECT_EQ(ErrorOf("tree_id,row,x,y\nT1,R1,1,2\nT2,R1,abc,2\n"),
            "t.csv:3: x 'abc' is not a number");
  EXPECT_EQ(ErrorOf("T1,R1,1,2\nT2,R1,1\n"), "t.csv:2: 3 columns; expected 4 (tree_id,row,x,y)");
  EXPECT_EQ(ErrorOf("T1,R1,1,2\n\nT1,R2,3,4\n"), "t.csv:3: tree_id 'T1' repeats line 1");
  EXPECT_EQ(ErrorOf("T1,R1,1,2\n,R1,3,4\n"), "t.csv:2: tree_id is empty");
  EXPECT_NE(ErrorOf("T 1,R1,1,2\n").find("t.csv:1: tree_id 'T 1' must be"), std::string::npos);
  EXPECT_EQ(ErrorOf("T1,R1,95,2\n", true), "t.csv:1: lat 95 is not within [-90, 90] degrees");
  EXPECT_EQ(ErrorOf("T1,R1,nan,2\n"), "t.csv:1: x 'nan' is not a number");
  EXPECT_EQ(ErrorOf("T1,R1,1,2\nT2,R1,\"3,4\n"), "t.csv:2: an unterminated quoted field");
  EXPECT_NE(ErrorOf("T1,R1\n").find("t.csv:1: 2 columns; expected"), std::string::npos);
  EXPECT_NE(ErrorOf("T1,R1,1,2,3\n", true).find("t.csv:1: 5 columns"), std::string::npos);
}

TEST(TreeCsvTest, HeaderErrors) {
  EXPECT_NE(
      ErrorOf("tree_id,row,x,y,height\nT1,R1,1,2,3\n").find("t.csv:1: unknown column 'height'"),
      std::string::npos);
  EXPECT_EQ(ErrorOf("tree_id,row,x,y,lat,lon\n"),
            "t.csv:1: the header has both x/y and lat/lon columns; use one");
  EXPECT_EQ(ErrorOf("tree_id,row,x\n"), "t.csv:1: the header needs both x and y");
  EXPECT_EQ(ErrorOf("tree_id,row,x,y\nT1,R1,1,2\n", true),
            "t.csv:1: --latlon was given but the header names x,y columns");
  EXPECT_EQ(ErrorOf("row,x,y\n"), "t.csv:1: the header has no tree_id column");
}

TEST(TreeCsvTest, EmptyFileOrHeaderOnlyHasNoTrees) {
  EXPECT_EQ(ErrorOf(""), "t.csv: no trees (an empty file or a header only)");
  EXPECT_EQ(ErrorOf("tree_id,row,x,y,z\n"), "t.csv: no trees (an empty file or a header only)");
}

TEST(TreeCsvTest, MissingFileIsNotFound) {
  EXPECT_EQ(ReadTreeCsvFile("/nonexistent/trees.csv", false).status().code(),
            absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace orchard::cli
