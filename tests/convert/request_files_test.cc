#include "proto/convert/request_files.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "proto/convert/json_io.h"
#include "tests/support/temp_dir.h"

namespace palletdock {
namespace {

namespace fs = std::filesystem;

// A well-formed scan of 7 beams; `extra` is spliced into the object.
std::string ScanJson(const std::string& ranges = "[2.0, 2.1, 2.2, 2.3, 2.2, 2.1, 2.0]",
                     const std::string& extra = "") {
  return R"({"angle_min": -0.3, "angle_increment": 0.1, "range_min": 0.05, "range_max": 30.0,
             "ranges": )" +
         ranges + extra + "}";
}

constexpr char kPrior[] = R"("prior": {"x": 2.5, "y": 0.1, "theta": 0.2})";

class RequestFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeUniqueTempDir(
        "palletdock_request_files_" +
        std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
    return path.string();
  }

  // Reads `text` as a request file and expects a clear error: the code, and a
  // message that starts with the file's path followed by `field_start`.
  void ExpectError(const std::string& text, const std::string& field_start,
                   StatusCode code = StatusCode::kInvalidArgument) {
    const std::string path = Write("request.json", text);
    const StatusOr<LocalizeFile> file = ReadLocalizeRequestFile(path);
    ASSERT_FALSE(file.ok()) << text;
    EXPECT_EQ(file.status().code(), code) << file.status().ToString();
    EXPECT_EQ(file.status().message().rfind(path + ": " + field_start, 0), 0u)
        << "expected '" << path << ": " << field_start << "...', got '" << file.status().message()
        << "'";
  }

  fs::path dir_;
};

TEST_F(RequestFilesTest, ConventionsExampleIsRead) {
  const std::string path =
      Write("ok.json", "{\"scans\": [" + ScanJson() + ", " + ScanJson() + "], " + kPrior +
                           R"(, "search": {"radius": 1.0, "angle": 1.5708},
                                                    "model": "euro"})");
  const StatusOr<LocalizeFile> file = ReadLocalizeRequestFile(path);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  EXPECT_EQ(file->request->scans.size(), 2u);
  EXPECT_EQ(file->request->scans[0].ranges.size(), 7u);
  ASSERT_TRUE(file->request->prior.has_value());
  EXPECT_EQ(file->request->prior->theta, 0.2);
  EXPECT_EQ(file->request->search.angle, 1.5708);
  EXPECT_EQ(file->model_name, "euro");
  EXPECT_EQ(file->model.name(), "euro");
  EXPECT_EQ(file->model.blocks().size(), 9u);
}

TEST_F(RequestFilesTest, ModelDefaultsToEuroAndPriorIsOptional) {
  const StatusOr<LocalizeFile> file =
      ReadLocalizeRequestFile(Write("detect.json", "{\"scans\": [" + ScanJson() + "]}"));
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  EXPECT_EQ(file->model_name, "euro");
  EXPECT_FALSE(file->request->prior.has_value());
}

TEST_F(RequestFilesTest, WrittenRequestReadsBackTheSame) {
  LocalizeRequest request;
  LaserScan scan;
  scan.angle_min = -2.356194490192345;
  scan.angle_increment = 0.008726646259971648;
  scan.range_min = 0.1;
  scan.range_max = 25.0;
  for (int i = 0; i < 541; ++i) scan.ranges.push_back(i % 50 == 7 ? NAN : 1.0 + 0.01 * i);
  scan.stamp = 12.5;
  request.scans = {scan, scan};
  request.prior = Pose2d{3.0, -0.5, -2.5};
  request.search = {0.5, 0.25};
  const std::string path = Write("written.json", LocalizeRequestToJson(request, "gma_48x40"));
  const StatusOr<LocalizeFile> file = ReadLocalizeRequestFile(path);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  EXPECT_EQ(file->model_name, "gma_48x40");
  ASSERT_EQ(file->request->scans.size(), 2u);
  const LaserScan& back = file->request->scans[1];
  EXPECT_EQ(back.angle_min, scan.angle_min);
  EXPECT_EQ(back.angle_increment, scan.angle_increment);
  ASSERT_EQ(back.ranges.size(), scan.ranges.size());
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    if (std::isnan(scan.ranges[i]))
      EXPECT_TRUE(std::isnan(back.ranges[i])) << i;
    else
      EXPECT_EQ(back.ranges[i], scan.ranges[i]) << i;
  }
  EXPECT_EQ(*back.stamp, 12.5);
  EXPECT_EQ(file->request->prior->theta, -2.5);
  EXPECT_EQ(file->request->search.radius, 0.5);
  EXPECT_EQ(file->request->search.angle, 0.25);
}

TEST_F(RequestFilesTest, NonFiniteAndNullRangesAreNoReturns) {
  const StatusOr<LocalizeFile> file = ReadLocalizeRequestFile(
      Write("nan.json", "{\"scans\": [" +
                            ScanJson("[2.0, NaN, null, Infinity, -Infinity, 2.1, 2.0]",
                                     R"(, "intensities": [1, null, 3, 4, 5, NaN, 7])") +
                            "]}"));
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  const LaserScan& scan = file->request->scans[0];
  ASSERT_EQ(scan.ranges.size(), 7u);  // nothing dropped: beam i keeps its angle
  ASSERT_EQ(scan.intensities.size(), 7u);
  EXPECT_TRUE(scan.IsReturn(0));
  for (int i = 1; i <= 4; ++i) EXPECT_FALSE(scan.IsReturn(i)) << i;
  EXPECT_TRUE(scan.IsReturn(5));
  EXPECT_EQ(scan.ranges[5], 2.1);
}

TEST_F(RequestFilesTest, MalformedJson) {
  ExpectError("{\"scans\": [" + ScanJson(), "malformed JSON");
  ExpectError("", "malformed JSON");
  ExpectError("[" + ScanJson() + "]", "malformed JSON");
}

TEST_F(RequestFilesTest, UnknownFields) {
  ExpectError("{\"scans\": [" + ScanJson() + "], \"priors\": {}}", "priors: unknown field");
  ExpectError(
      "{\"scans\": [" + ScanJson() + ", " + ScanJson("[1,1,1,1,1,1,1]", R"(, "time": 3)") + "]}",
      "scans[1].time: unknown field");
  ExpectError(
      R"({"scans": [)" + ScanJson() + R"(], "prior": {"x": 1, "y": 0, "theta": 0, "yaw": 0}})",
      "prior.yaw: unknown field");
  ExpectError("{\"scans\": [" + ScanJson() + "], " + kPrior + R"(, "search": {"radius_m": 1}})",
              "search.radius_m: unknown field");
}

// Protobuf reports the last problem it met; the message names the first.
TEST_F(RequestFilesTest, AProblemInEveryScanIsNamedInTheFirst) {
  std::string scans;
  for (int i = 0; i < 10; ++i)
    scans += (i ? ", " : "") + ScanJson("[1,1,1,1,1,1,1]", R"(, "frame": "laser")");
  ExpectError("{\"scans\": [" + scans + "]}", "scans[0].frame: unknown field");
  ExpectError("{\"scans\": [" + ScanJson() + ", " +
                  ScanJson("[1,1,1,1,1,1,1]", R"(, "header": {"frame": "laser"})") + ", " +
                  ScanJson("[1,1,1,1,1,1,1]", R"(, "header": {"frame": "laser"})") + "]}",
              "scans[1].header.frame: unknown field");
  ExpectError("{\"scans\": [" + ScanJson() + ", " + ScanJson("[1,1,\"far\",1,1,1,1]") + ", " +
                  ScanJson("[1,1,\"far\",1,1,1,1]") + "]}",
              "scans[1].ranges[2]: invalid value");
}

TEST_F(RequestFilesTest, ScansFromDifferentFramesAreRefused) {
  ExpectError("{\"scans\": [" + ScanJson("[1,1,1,1,1,1,1]", R"(, "header": {"frame_id": "a"})") +
                  ", " + ScanJson("[1,1,1,1,1,1,1]", R"(, "header": {"frame_id": "b"})") + "]}",
              "scans[1].header.frame_id: 'b' differs from scans[0]'s 'a'");
}

TEST_F(RequestFilesTest, WrongTypes) {
  ExpectError(R"({"scans": [)" + ScanJson("[2.0, \"far\", 2, 2, 2, 2, 2]") + "]}",
              "scans[0].ranges[1]: ");
  ExpectError(R"({"scans": [7]})", "scans[0]: invalid value 7 (expected an object)");
  ExpectError("{\"scans\": [" + ScanJson() + R"(], "model": ["euro"]})",
              "model: expected a single value, not a list");
}

TEST_F(RequestFilesTest, MissingOrEmptyScans) {
  ExpectError(R"({"model": "euro"})", "scans: ");
  ExpectError(R"({"scans": []})", "scans: ");
  ExpectError(R"({"scans": [)" + ScanJson("[]") + "]}", "scans[0].ranges: ");
}

TEST_F(RequestFilesTest, MissingScanGeometryField) {
  ExpectError(
      R"({"scans": [{"angle_min": -0.3, "range_min": 0.05, "range_max": 30, "ranges": [1]}]})",
      "scans[0].angle_increment: missing");
  ExpectError(
      R"({"scans": [{"angle_increment": 0.1, "range_min": 0.05, "range_max": 30, "ranges": [1]}]})",
      "scans[0].angle_min: missing");
}

TEST_F(RequestFilesTest, MismatchedIntensities) {
  ExpectError(
      R"({"scans": [)" + ScanJson("[1, 1, 1, 1, 1, 1, 1]", R"(, "intensities": [1, 2])") + "]}",
      "scans[0].intensities: ");
}

TEST_F(RequestFilesTest, NonPositiveIncrement) {
  for (const char* increment : {"0", "-0.1"}) {
    ExpectError(std::string(R"({"scans": [{"angle_min": -0.3, "angle_increment": )") + increment +
                    R"(, "range_min": 0.05, "range_max": 30, "ranges": [1, 2]}]})",
                "scans[0].angle_increment: ");
  }
}

TEST_F(RequestFilesTest, ScansOfDifferentGeometry) {
  ExpectError("{\"scans\": [" + ScanJson() + ", " + ScanJson("[1, 1, 1]") + "]}",
              "scans[1].ranges: ");
  ExpectError("{\"scans\": [" + ScanJson() + R"(, {"angle_min": -0.2, "angle_increment": 0.1,
              "range_min": 0.05, "range_max": 30.0, "ranges": [1, 1, 1, 1, 1, 1, 1]}]})",
              "scans[1].angle_min: ");
}

TEST_F(RequestFilesTest, TooManyScans) {
  std::string scans;
  for (int i = 0; i <= kMaxScansPerRequest; ++i) scans += (i ? ", " : "") + ScanJson();
  ExpectError("{\"scans\": [" + scans + "]}", "scans: " + std::to_string(kMaxScansPerRequest + 1));
}

TEST_F(RequestFilesTest, BadPrior) {
  const std::string scans = "\"scans\": [" + ScanJson() + "]";
  ExpectError("{" + scans + R"(, "prior": {"x": NaN, "y": 0, "theta": 0}})", "prior.x: ");
  ExpectError("{" + scans + R"(, "prior": {"x": 1, "y": Infinity, "theta": 0}})", "prior.y: ");
  ExpectError("{" + scans + R"(, "prior": {"x": 1, "y": 0, "theta": NaN}})", "prior.theta: ");
  ExpectError("{" + scans + R"(, "prior": {"x": 1, "y": 0}})", "prior.theta: missing");
}

TEST_F(RequestFilesTest, BadSearch) {
  const std::string head = "{\"scans\": [" + ScanJson() + "], " + kPrior;
  ExpectError(head + R"(, "search": {"radius": -1.0}})", "search.radius: ");
  ExpectError(head + R"(, "search": {"radius": 0}})", "search.radius: ");
  ExpectError(head + R"(, "search": {"angle": NaN}})", "search.angle: ");
  ExpectError("{\"scans\": [" + ScanJson() + R"(], "search": {"radius": 1}})",
              "search: given without a prior");
}

TEST_F(RequestFilesTest, UnknownModelName) {
  ExpectError("{\"scans\": [" + ScanJson() + R"(], "model": "chep"})",
              "model: unknown pallet model 'chep' (built-in models: euro, half_euro, gma_48x40",
              StatusCode::kNotFound);
  ExpectError("{\"scans\": [" + ScanJson() + R"(], "model": ""})", "model: empty");
}

TEST_F(RequestFilesTest, MissingModelFile) {
  ExpectError("{\"scans\": [" + ScanJson() + R"(], "model": "models/none.json"})",
              "model: model file " + (dir_ / "models/none.json").string() + ": no such file",
              StatusCode::kNotFound);
}

TEST_F(RequestFilesTest, InvalidModelFile) {
  const std::string model = Write("models/bad.json", R"({"name": "bad", "symmetric_half_turn": true,
      "blocks": [{"x": 0.05, "y": 0, "depth": 0.1, "width": 0}]})");
  ExpectError("{\"scans\": [" + ScanJson() + R"(], "model": "models/bad.json"})",
              "model: " + model + ": blocks[0].width: ");
}

TEST_F(RequestFilesTest, ModelFileRelativeToTheRequestFile) {
  Write("models/row.json", R"({"name": "row", "symmetric_half_turn": false,
      "blocks": [{"x": 0.05, "y": -0.3, "depth": 0.1, "width": 0.1},
                 {"x": 0.05, "y": 0.3, "depth": 0.1, "width": 0.1}]})");
  const std::string path =
      Write("request.json", "{\"scans\": [" + ScanJson() + R"(], "model": "models/row.json"})");
  const StatusOr<LocalizeFile> file = ReadLocalizeRequestFile(path);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  EXPECT_EQ(file->model_name, "models/row.json");
  EXPECT_EQ(file->model.name(), "row");
  EXPECT_EQ(file->model.blocks().size(), 2u);
}

TEST_F(RequestFilesTest, OversizedFile) {
  const std::string path = Write("huge.json", "{}");
  fs::resize_file(path, kMaxJsonFileBytes + 1);  // sparse, so the test writes nothing large
  const StatusOr<LocalizeFile> file = ReadLocalizeRequestFile(path);
  ASSERT_FALSE(file.ok());
  EXPECT_EQ(file.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(file.status().message(), path + ": file of " + std::to_string(kMaxJsonFileBytes + 1) +
                                         " bytes, more than the limit of " +
                                         std::to_string(kMaxJsonFileBytes));
}

TEST_F(RequestFilesTest, MissingRequestFile) {
  const std::string path = (dir_ / "nowhere.json").string();
  const StatusOr<LocalizeFile> file = ReadLocalizeRequestFile(path);
  ASSERT_FALSE(file.ok());
  EXPECT_EQ(file.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(file.status().message(), path + ": no such file");
}

}  // namespace
}  // namespace palletdock
