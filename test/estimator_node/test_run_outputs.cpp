// RunOutputs as a VINS-Fusion user meets it: vio.csv in VINS-Fusion's column
// layout beside trajectory_tum.txt, and a fallback folder when the config's
// output_path cannot be written.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "e2vins/system/pipeline_outputs.h"

namespace e2vins {
namespace {

std::string makeTempDir() {
  char pattern[] = "/tmp/e2vins_run_outputs_XXXXXX";
  const char* dir = mkdtemp(pattern);
  EXPECT_NE(dir, nullptr);
  return dir ? dir : "";
}

void removeTree(const std::string& dir) {
  if (!dir.empty()) {
    EXPECT_EQ(std::system(("rm -rf '" + dir + "'").c_str()), 0);
  }
}

bool isFile(const std::string& path) {
  struct stat info;
  return stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

std::vector<std::string> readLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::string field;
  std::stringstream stream(line);
  while (std::getline(stream, field, separator)) fields.push_back(field);
  if (!line.empty() && line.back() == separator) fields.push_back("");  // getline drops a last empty field
  return fields;
}

class RunOutputsTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = makeTempDir(); }
  void TearDown() override { removeTree(dir_); }
  // A path that no one, root included, can create: its parent is a file.
  std::string unwritable() {
    const std::string file = dir_ + "/a_file";
    std::ofstream(file) << "not a folder\n";
    return file + "/output";
  }
  std::string dir_;
};

TEST_F(RunOutputsTest, VioCsvHasVinsFusionColumnsAndTheTrajectoryPoses) {
  std::vector<TimedPose> poses;
  std::vector<Eigen::Vector3d> velocities;
  for (int k = 0; k < 5; ++k) {
    TimedPose pose;
    pose.t = 1403636579.763555527 + 0.05 * k;
    pose.p = Eigen::Vector3d(1.5 + k, -2.25 * k, 0.125);
    // w differs from x, y, z: a swapped order shows
    pose.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 + 0.2 * k, Eigen::Vector3d(1, 2, 3).normalized()));
    poses.push_back(pose);
    velocities.emplace_back(0.5 * k, -1.0, 2.0);
  }
  {
    RunOutputs outputs(dir_);
    for (size_t k = 0; k < poses.size(); ++k) {
      outputs.writePose(poses[k]);
      outputs.writeVio(std::llround(poses[k].t * 1e9), poses[k], velocities[k]);
    }
    EXPECT_EQ(outputs.vioRowsWritten(), poses.size());
  }
  const std::vector<std::string> vio = readLines(dir_ + "/vio.csv");
  const std::vector<std::string> tum = readLines(dir_ + "/trajectory_tum.txt");
  ASSERT_EQ(vio.size(), poses.size()) << "no header line, one row per pose";
  ASSERT_EQ(tum.size(), poses.size());
  for (size_t k = 0; k < poses.size(); ++k) {
    const std::vector<std::string> f = split(vio[k], ',');
    // t_ns, px, py, pz, qw, qx, qy, qz, vx, vy, vz, and the trailing comma VINS-Fusion writes
    ASSERT_EQ(f.size(), 12u) << vio[k];
    EXPECT_EQ(f[11], "") << vio[k];
    EXPECT_EQ(f[0].find_first_not_of("0123456789"), std::string::npos) << "integer nanoseconds: " << f[0];
    std::vector<double> v;
    for (size_t i = 0; i < 11; ++i) v.push_back(std::stod(f[i]));
    const std::vector<std::string> t = split(tum[k], ' ');  // t tx ty tz qx qy qz qw
    ASSERT_EQ(t.size(), 8u);
    EXPECT_NEAR(v[0] * 1e-9, std::stod(t[0]), 1e-6);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(v[1 + i], std::stod(t[1 + i]), 1e-9);
    EXPECT_NEAR(v[4], std::stod(t[7]), 1e-9) << "qw";
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(v[5 + i], std::stod(t[4 + i]), 1e-9) << "q xyz";
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(v[8 + i], velocities[k][i], 1e-9) << "velocity (world)";
  }
}

TEST_F(RunOutputsTest, WritableOutputPathIsUsedWithoutANote) {
  std::string note = "stale";
  const auto outputs = openRunOutputsWithFallback(dir_ + "/out", {dir_ + "/fallback"}, &note);
  EXPECT_EQ(outputs->dir(), dir_ + "/out");
  EXPECT_EQ(note, "");
  EXPECT_TRUE(isFile(dir_ + "/out/vio.csv"));
}

TEST_F(RunOutputsTest, UnwritableOutputPathFallsBackWithOneLineNamingBoth) {
  const std::string wanted = unwritable();
  const std::string fallback = dir_ + "/fallback/e2vins_output";
  std::string note;
  const auto outputs = openRunOutputsWithFallback(wanted, {dir_ + "/a_file/also_not", fallback}, &note);
  EXPECT_EQ(outputs->dir(), fallback);
  EXPECT_NE(note.find(wanted), std::string::npos) << note;
  EXPECT_NE(note.find(fallback), std::string::npos) << note;
  EXPECT_EQ(note.find('\n'), std::string::npos) << note;
  for (const char* name : {"trajectory_tum.txt", "vio.csv", "timing.csv", "weights.csv", "init_attempts.csv"})
    EXPECT_TRUE(isFile(fallback + "/" + name)) << name;
}

TEST_F(RunOutputsTest, NoWritableFolderThrowsNamingEach) {
  const std::string wanted = unwritable();
  const std::string other = dir_ + "/a_file/other";
  try {
    openRunOutputsWithFallback(wanted, {other}, nullptr);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(wanted), std::string::npos) << what;
    EXPECT_NE(what.find(other), std::string::npos) << what;
  }
}

TEST(DefaultOutputFallbacks, RosHomeThenHomeThenTmp) {
  const char* old_ros_home = std::getenv("ROS_HOME");
  const char* old_home = std::getenv("HOME");
  const std::string saved_ros_home = old_ros_home ? old_ros_home : "", saved_home = old_home ? old_home : "";
  setenv("ROS_HOME", "/some/ros_home", 1);
  std::vector<std::string> dirs = defaultOutputFallbacks();
  ASSERT_EQ(dirs.size(), 2u);
  EXPECT_EQ(dirs[0], "/some/ros_home/e2vins_output");
  EXPECT_EQ(dirs[1], "/tmp/e2vins_output");
  unsetenv("ROS_HOME");
  setenv("HOME", "/home/someone", 1);
  dirs = defaultOutputFallbacks();
  ASSERT_EQ(dirs.size(), 2u);
  EXPECT_EQ(dirs[0], "/home/someone/.ros/e2vins_output");
  if (old_ros_home) setenv("ROS_HOME", saved_ros_home.c_str(), 1);
  if (old_home) setenv("HOME", saved_home.c_str(), 1); else unsetenv("HOME");
}

}  // namespace
}  // namespace e2vins
