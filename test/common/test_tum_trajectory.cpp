// The one TUM trajectory reader: comments and blank lines, the pose layout
// (t tx ty tz qx qy qz qw), and each malformed line reported by its number.
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "e2vins/common/tum_trajectory.h"

namespace e2vins {
namespace {

std::vector<TimedPose> parse(const std::string& text) {
  std::istringstream in(text);
  return parseTumTrajectory(in, "poses.txt");
}

// The message of the error parsing text throws, "" when it parses.
std::string errorOf(const std::string& text) {
  try {
    parse(text);
  } catch (const TumFormatError& e) {
    return e.what();
  }
  return "";
}

TEST(TumTrajectory, SkipsCommentsAndBlankLinesAndReadsThePoseLayout) {
  const std::vector<TimedPose> poses = parse(
      "# t tx ty tz qx qy qz qw\n"
      "\n"
      "   \t\n"
      "1403636579.763555527 1.5 -2.25 3 0 0 0 1\n"
      "  # indented comment\n"
      "1403636579.813555527,4,5,6,0,0,0.6,0.8\r\n"
      "1403636579.9 7 8 9 0 0 0 2\n");
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_DOUBLE_EQ(poses[0].t, 1403636579.763555527);
  EXPECT_EQ(poses[0].p, Eigen::Vector3d(1.5, -2.25, 3.0));
  EXPECT_DOUBLE_EQ(poses[0].q.w(), 1.0);
  EXPECT_EQ(poses[1].p, Eigen::Vector3d(4.0, 5.0, 6.0));
  EXPECT_DOUBLE_EQ(poses[1].q.z(), 0.6);  // x y z w order in the file
  EXPECT_DOUBLE_EQ(poses[1].q.w(), 0.8);
  EXPECT_DOUBLE_EQ(poses[2].q.w(), 1.0);  // normalised
  EXPECT_DOUBLE_EQ(poses[2].q.norm(), 1.0);
}

TEST(TumTrajectory, EmptyInputHasNoPoses) { EXPECT_TRUE(parse("# only a comment\n\n").empty()); }

TEST(TumTrajectory, ReportsAMalformedLineByItsNumber) {
  const std::string good = "# header\n1 0 0 0 0 0 0 1\n";
  EXPECT_NE(errorOf(good + "2 0 0 0 0 0 1\n").find("poses.txt:3: expected 8 fields"), std::string::npos);
  EXPECT_NE(errorOf(good + "\n2 0 0 0 0 0 0 1 9\n").find("poses.txt:4: expected 8 fields"), std::string::npos);
  EXPECT_NE(errorOf(good + "2 0 0 x 0 0 0 1\n").find("poses.txt:3: not a number: 'x'"), std::string::npos);
  EXPECT_NE(errorOf(good + "2 0 0 1.5e 0 0 0 1\n").find("poses.txt:3: not a number"), std::string::npos);
  EXPECT_NE(errorOf(good + "2 0 nan 0 0 0 0 1\n").find("poses.txt:3: NaN or infinite"), std::string::npos);
  EXPECT_NE(errorOf(good + "2 0 0 0 0 0 0 0\n").find("poses.txt:3: zero quaternion"), std::string::npos);
  EXPECT_NE(errorOf(good + "1 0 0 0 0 0 0 1\n").find("poses.txt:3: time not increasing"), std::string::npos);
  EXPECT_EQ(errorOf(good + "2 0 0 0 0 0 0 1\n"), "");
}

TEST(TumTrajectory, MissingFileIsNamed) {
  try {
    readTumTrajectory("/nonexistent/groundtruth.txt");
    FAIL() << "no error";
  } catch (const TumFormatError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/groundtruth.txt: cannot open");
  }
}

}  // namespace
}  // namespace e2vins
