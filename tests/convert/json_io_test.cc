#include "proto/convert/json_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "palletdock/v1/localize.pb.h"
#include "palletdock/v1/scan.pb.h"
#include "tests/support/temp_dir.h"

namespace palletdock {
namespace {

namespace fs = std::filesystem;

TEST(QuoteNonFiniteNumbersTest, QuotesBareNonFiniteWords) {
  EXPECT_EQ(QuoteNonFiniteNumbers(R"({"ranges": [1.5, NaN, Infinity, -Infinity, -2]})"),
            R"({"ranges": [1.5, "NaN", "Infinity", "-Infinity", -2]})");
  EXPECT_EQ(QuoteNonFiniteNumbers(R"({"stamp": NaN})"), R"({"stamp": "NaN"})");
}

TEST(QuoteNonFiniteNumbersTest, NullIsANoReturnOnlyInBeamLists) {
  EXPECT_EQ(QuoteNonFiniteNumbers(R"({"ranges": [null, 1, null], "intensities": [null]})"),
            R"({"ranges": ["NaN", 1, "NaN"], "intensities": ["NaN"]})");
  EXPECT_EQ(QuoteNonFiniteNumbers(R"({"prior": null, "scans": [null]})"),
            R"({"prior": null, "scans": [null]})");
  // A list nested in a beam list's sibling object is not a beam list.
  EXPECT_EQ(QuoteNonFiniteNumbers(R"({"scans": [{"ranges": [null]}, {"x": [null]}]})"),
            R"({"scans": [{"ranges": ["NaN"]}, {"x": [null]}]})");
}

TEST(QuoteNonFiniteNumbersTest, LeavesStringsAlone) {
  const std::string json =
      R"({"model": "NaN Infinity null", "note": "a \"NaN\" here", "kind": "ranges", "x": [null]})";
  EXPECT_EQ(QuoteNonFiniteNumbers(json), json);
  // "ranges" as a value, not a key, does not make the next list a beam list.
  EXPECT_EQ(QuoteNonFiniteNumbers(R"(["ranges", [null]])"), R"(["ranges", [null]])");
}

TEST(QuoteNonFiniteNumbersTest, SurvivesTruncatedText) {
  EXPECT_EQ(QuoteNonFiniteNumbers(R"({"ranges": [NaN, "unterminated)"),
            R"({"ranges": ["NaN", "unterminated)");
  EXPECT_EQ(QuoteNonFiniteNumbers("\"\\"), "\"\\");
  EXPECT_EQ(QuoteNonFiniteNumbers("]]}}-"), "]]}}-");
}

TEST(JsonToMessageTest, NonFiniteRangesBecomeNoReturnsInPlace) {
  v1::LaserScan scan;
  ASSERT_TRUE(
      JsonToMessage(R"({"ranges": [1.0, NaN, null, Infinity, -Infinity, 2.5]})", &scan).ok());
  ASSERT_EQ(scan.ranges_size(), 6);
  EXPECT_EQ(scan.ranges(0), 1.0);
  EXPECT_TRUE(std::isnan(scan.ranges(1)));
  EXPECT_TRUE(std::isnan(scan.ranges(2)));
  EXPECT_TRUE(std::isinf(scan.ranges(3)) && scan.ranges(3) > 0);
  EXPECT_TRUE(std::isinf(scan.ranges(4)) && scan.ranges(4) < 0);
  EXPECT_EQ(scan.ranges(5), 2.5);
}

TEST(JsonToMessageTest, UnknownFieldsAreNamedWithTheirPath) {
  v1::LocalizeRequest request;
  Status s = JsonToMessage(R"({"scans": [], "bogus": 1})", &request);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("bogus: unknown field", 0), 0u) << s.message();

  s = JsonToMessage(R"({"scans": [{"ranges": [1]}, {"rangez": [1]}]})", &request);
  EXPECT_EQ(s.message().rfind("scans[1].rangez: unknown field", 0), 0u) << s.message();

  s = JsonToMessage(R"({"prior": {"x": 1, "y": 2, "theta": 0, "z": 3}})", &request);
  EXPECT_EQ(s.message().rfind("prior.z: unknown field", 0), 0u) << s.message();
}

TEST(JsonToMessageTest, WrongTypesAreNamedWithTheirPath) {
  v1::LocalizeRequest request;
  Status s = JsonToMessage(R"({"scans": [{"ranges": [1, "far"]}]})", &request);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("scans[0].ranges[1]: ", 0), 0u) << s.message();
  EXPECT_NE(s.message().find("expected a number"), std::string::npos) << s.message();

  s = JsonToMessage(R"({"model": 7})", &request);
  EXPECT_EQ(s.message().rfind("model: ", 0), 0u) << s.message();
  EXPECT_NE(s.message().find("expected a string"), std::string::npos) << s.message();
}

TEST(JsonToMessageTest, WrongStructureIsNamedWithItsPath) {
  struct Case {
    const char* json;
    const char* message;
  };
  const Case cases[] = {
      {R"({"prior": 5})", "prior: invalid value 5 (expected an object)"},
      {R"({"prior": [1]})", "prior: expected a single value, not a list"},
      {R"({"model": {"name": "euro"}})", "model: expected a value, not an object"},
      {R"({"scans": [{"ranges": [{}]}]})", "scans[0].ranges: expected a value, not an object"},
      {R"({"scans": [{"angle_min": 1, "angle_min": 2}]})",
       "scans[0].angle_min: given more than once"},
  };
  for (const Case& c : cases) {
    v1::LocalizeRequest request;
    const Status s = JsonToMessage(c.json, &request);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << c.json;
    EXPECT_EQ(s.message(), c.message) << c.json;
  }
}

TEST(JsonToMessageTest, BrokenSyntaxIsMalformedJson) {
  v1::LocalizeRequest request;
  for (const char* text : {R"({"scans": )", "", "not json", R"({"scans": [}])", "[1, 2]"}) {
    const Status s = JsonToMessage(text, &request);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << text;
    EXPECT_EQ(s.message().rfind("malformed JSON", 0), 0u) << text << " -> " << s.message();
  }
}

class ReadFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeUniqueTempDir(std::string("palletdock_json_io_") +
                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ReadFileTest, MissingFileIsNotFoundNamingThePath) {
  v1::LaserScan scan;
  const std::string path = (dir_ / "absent.json").string();
  const Status s = ReadJsonFile(path, &scan);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_EQ(s.message(), path + ": no such file");
}

TEST_F(ReadFileTest, OversizedFileIsRefusedBeforeReading) {
  const fs::path path = dir_ / "huge.json";
  std::ofstream(path) << "{}";
  fs::resize_file(path, kMaxJsonFileBytes + 1);  // sparse: no 64 MiB written
  v1::LaserScan scan;
  const Status s = ReadJsonFile(path.string(), &scan);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind(path.string() + ": file of ", 0), 0u) << s.message();
  EXPECT_NE(s.message().find("more than the limit"), std::string::npos) << s.message();
}

TEST_F(ReadFileTest, ADirectoryIsNotARegularFile) {
  v1::LaserScan scan;
  const Status s = ReadJsonFile(dir_.string(), &scan);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), dir_.string() + ": not a regular file");
}

TEST_F(ReadFileTest, ErrorsInsideTheFileArePrefixedWithThePath) {
  const fs::path path = dir_ / "scan.json";
  std::ofstream(path) << R"({"angle_min": -1, "ranges": [1], "colour": "red"})";
  v1::LaserScan scan;
  const Status s = ReadJsonFile(path.string(), &scan);
  EXPECT_EQ(s.message().rfind(path.string() + ": colour: unknown field", 0), 0u) << s.message();
}

TEST(MessageToJsonTest, SnakeCaseNamesAndZerosThatArePresent) {
  v1::LaserScan scan;
  scan.set_angle_min(0.0);
  scan.set_range_max(30.0);
  scan.add_ranges(std::nan(""));
  EXPECT_EQ(MessageToJson(scan), R"({"angle_min":0,"range_max":30,"ranges":["NaN"]})");
}

}  // namespace
}  // namespace palletdock
