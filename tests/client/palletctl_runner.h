#ifndef PALLETDOCK_TESTS_CLIENT_PALLETCTL_RUNNER_H_
#define PALLETDOCK_TESTS_CLIENT_PALLETCTL_RUNNER_H_

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/ray_cast.h"
#include "core/geometry/segment2d.h"
#include "core/scan/laser_scan.h"
#include "tests/support/temp_dir.h"

namespace palletdock {

// A scan of `segments` seen from the origin, noise free, so that a scene's
// truth is known exactly: `beams` beams from `angle_min` in steps of
// `increment`, ranges rounded to multiples of `unit` when it is positive (a
// real scanner's interface unit).
inline LaserScan CastScan(const std::vector<Segment2d>& segments, double angle_min,
                          double increment, int beams, double unit = 0.0) {
  LaserScan scan;
  scan.angle_min = angle_min;
  scan.angle_increment = increment;
  scan.range_min = 0.05;
  scan.range_max = 30.0;
  for (int i = 0; i < beams; ++i) {
    const double a = scan.BeamAngle(i);
    std::optional<double> hit =
        IntersectSegments({Eigen::Vector2d::Zero(), {std::cos(a), std::sin(a)}}, segments);
    if (hit && unit > 0.0) hit = std::round(*hit / unit) * unit;
    scan.ranges.push_back(hit ? *hit : std::nan(""));
  }
  return scan;
}

// What a user or a script sees of one palletctl run.
struct Outcome {
  int exit_status = -1;
  std::string out;
  std::string err;
};

inline std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A fixture with a fresh directory per test and a way to run the built
// palletctl (PALLETCTL_PATH) with arguments, capturing its output.
class PalletctlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ =
        MakeUniqueTempDir(std::string("palletctl_") + info->test_suite_name() + "_" + info->name());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  Outcome Palletctl(const std::string& args) {
    const std::filesystem::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string command = std::string("'") + PALLETCTL_PATH + "' " + args + " > '" +
                                out.string() + "' 2> '" + err.string() + "'";
    const int status = std::system(command.c_str());
    Outcome run;
    run.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = ReadAll(out);
    run.err = ReadAll(err);
    return run;
  }

  std::filesystem::path dir_;
};

}  // namespace palletdock

#endif  // PALLETDOCK_TESTS_CLIENT_PALLETCTL_RUNNER_H_
