#include "proto/convert/scan_adapter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "proto/convert/json_io.h"

namespace palletdock {
namespace {

// Same value, NaN equal to NaN: the round trip must keep no-returns in place.
bool SameDouble(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

TEST(ScanAdapterTest, RoundTripThroughJsonIsExact) {
  LaserScan scan;
  scan.angle_min = -1.6580627893946132;
  scan.angle_increment = 0.0043633231299858239;  // 0.25 deg
  scan.range_min = 0.05;
  scan.range_max = 30.0;
  scan.ranges = {2.31,
                 1.0 / 3.0,
                 std::numeric_limits<double>::quiet_NaN(),
                 std::numeric_limits<double>::infinity(),
                 0.0,
                 29.999999999999996};
  scan.intensities = {100, 0, 0, 0, 12.5, 7};
  scan.stamp = 1765800000.25;

  v1::LaserScan proto;
  ASSERT_TRUE(JsonToMessage(MessageToJson(ScanToProto(scan)), &proto).ok());
  const StatusOr<LaserScan> back = ScanFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->angle_min, scan.angle_min);
  EXPECT_EQ(back->angle_increment, scan.angle_increment);
  EXPECT_EQ(back->range_min, scan.range_min);
  EXPECT_EQ(back->range_max, scan.range_max);
  ASSERT_EQ(back->ranges.size(), scan.ranges.size());
  for (size_t i = 0; i < scan.ranges.size(); ++i)
    EXPECT_TRUE(SameDouble(back->ranges[i], scan.ranges[i])) << i;
  EXPECT_EQ(back->intensities, scan.intensities);
  ASSERT_TRUE(back->stamp.has_value());
  EXPECT_EQ(*back->stamp, *scan.stamp);
}

TEST(ScanAdapterTest, OptionalFieldsStayAbsent) {
  LaserScan scan;
  scan.angle_increment = 0.01;
  scan.range_max = 10.0;
  scan.ranges = {1.0};
  const std::string json = MessageToJson(ScanToProto(scan));
  EXPECT_EQ(json.find("stamp"), std::string::npos) << json;
  EXPECT_EQ(json.find("intensities"), std::string::npos) << json;
  v1::LaserScan proto;
  ASSERT_TRUE(JsonToMessage(json, &proto).ok());
  const StatusOr<LaserScan> back = ScanFromProto(proto);
  ASSERT_TRUE(back.ok());
  EXPECT_FALSE(back->stamp.has_value());
  EXPECT_TRUE(back->intensities.empty());
  EXPECT_EQ(back->angle_min, 0.0);  // present as 0, not defaulted
}

TEST(ScanAdapterTest, EveryGeometryFieldIsRequired) {
  for (const char* field : {"angle_min", "angle_increment", "range_min", "range_max"}) {
    v1::LaserScan proto;
    proto.set_angle_min(-1.0);
    proto.set_angle_increment(0.01);
    proto.set_range_min(0.05);
    proto.set_range_max(30.0);
    proto.add_ranges(1.0);
    proto.GetReflection()->ClearField(&proto, proto.GetDescriptor()->FindFieldByName(field));
    const StatusOr<LaserScan> scan = ScanFromProto(proto);
    ASSERT_FALSE(scan.ok()) << field;
    EXPECT_EQ(scan.status().message(), std::string(field) + ": missing");
  }
}

// A sensor_msgs/LaserScan of 5 beams as rosbridge prints a ROS 2 message
// (float32 fields widened to double); `header` and `extra` are spliced in.
std::string RosScan(const std::string& angle_max = "0.2000000029802322",
                    const std::string& header =
                        R"({"stamp": {"sec": 1765800000, "nanosec": 250000000},
                            "frame_id": "laser"})",
                    const std::string& extra = "") {
  return R"({"header": )" + header + R"(, "angle_min": -0.20000000298023224,
             "angle_max": )" +
         angle_max + R"(, "angle_increment": 0.10000000149011612,
             "time_increment": 6.94444e-05, "scan_time": 0.04, "range_min": 0.05000000074505806,
             "range_max": 30.0, "ranges": [2.0, null, 2.2, 2.1, 2.0],
             "intensities": [100.0, 0.0, 90.0, 95.0, 99.0])" +
         extra + "}";
}

StatusOr<LaserScan> ParseScan(const std::string& json) {
  v1::LaserScan proto;
  PALLETDOCK_RETURN_IF_ERROR(JsonToMessage(json, &proto));
  return ScanFromProto(proto);
}

TEST(ScanAdapterTest, AcceptsAWholeRos2LaserScan) {
  const StatusOr<LaserScan> scan = ParseScan(RosScan());
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  ASSERT_EQ(scan->ranges.size(), 5u);
  EXPECT_TRUE(std::isnan(scan->ranges[1]));  // rosbridge's null for an inf no-return
  EXPECT_EQ(scan->intensities.size(), 5u);
  ASSERT_TRUE(scan->stamp.has_value());
  EXPECT_NEAR(*scan->stamp, 1765800000.25, 1e-6);
  EXPECT_NEAR(scan->BeamAngle(4), 0.2, 1e-7);
}

TEST(ScanAdapterTest, AcceptsARos1HeaderWithSeq) {
  const StatusOr<LaserScan> scan =
      ParseScan(RosScan("0.2000000029802322",
                        R"({"seq": 42, "stamp": {"secs": 1765800000, "nsecs": 500000000},
                            "frame_id": "base_laser"})"));
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  EXPECT_NEAR(*scan->stamp, 1765800000.5, 1e-6);
}

TEST(ScanAdapterTest, AngleMaxMayBeTheLastBeamOrOnePast) {
  EXPECT_TRUE(ParseScan(RosScan("0.2")).ok());
  // pointcloud_to_laserscan's convention: one increment past the last beam.
  EXPECT_TRUE(ParseScan(RosScan("0.3000000044703484")).ok());
  EXPECT_TRUE(ParseScan(RosScan("0.1")).ok());
}

TEST(ScanAdapterTest, AngleMaxThatDoesNotFitTheRangesIsRefused) {
  // The 5 ranges of a scan that claims to span -0.2 .. 0.6 rad (9 beams).
  const StatusOr<LaserScan> scan = ParseScan(RosScan("0.6"));
  ASSERT_FALSE(scan.ok());
  EXPECT_EQ(scan.status().message().rfind("angle_max: 0.6 rad, but angle_min + (n-1) * "
                                          "angle_increment = 0.2 rad for the n = 5 ranges",
                                          0),
            0u)
      << scan.status().message();
  // Degrees where radians belong: 11.46 deg is 0.2 rad.
  EXPECT_FALSE(ParseScan(RosScan("11.459156")).ok());
  EXPECT_FALSE(ParseScan(RosScan("\"NaN\"")).ok());
}

TEST(ScanAdapterTest, HeaderStampMustBeWellFormed) {
  const struct {
    const char* header;
    const char* message;
  } cases[] = {
      {R"({"stamp": {"sec": 1, "secs": 1}})",
       "header.stamp: give sec (ROS 2) or secs (ROS 1), not both"},
      {R"({"stamp": {"sec": 1, "nanosec": 1000000000}})",
       "header.stamp.nanosec: must be in [0, 999999999] (got 1000000000)"},
      {R"({"stamp": {"secs": 1, "nsecs": -1}})",
       "header.stamp.nsecs: must be in [0, 999999999] (got -1)"},
      {R"({"stamp": {"sec": -5}})", "header.stamp.sec: must be >= 0 (got -5)"},
      {R"({"stamp": {"nanosec": 5}})", "header.stamp.sec: missing"},
  };
  for (const auto& c : cases) {
    const StatusOr<LaserScan> scan = ParseScan(RosScan("0.2", c.header));
    ASSERT_FALSE(scan.ok()) << c.header;
    EXPECT_EQ(scan.status().message(), c.message);
  }
  const StatusOr<LaserScan> unknown = ParseScan(RosScan("0.2", R"({"stampp": {}})"));
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().message().rfind("header.stampp: unknown field", 0), 0u)
      << unknown.status().message();
}

TEST(ScanAdapterTest, StampAndHeaderStampMustAgree) {
  EXPECT_TRUE(ParseScan(RosScan("0.2", R"({"stamp": {"sec": 10, "nanosec": 500000000}})",
                                R"(, "stamp": 10.5)"))
                  .ok());
  const StatusOr<LaserScan> scan =
      ParseScan(RosScan("0.2", R"({"stamp": {"sec": 10}})", R"(, "stamp": 11.0)"));
  ASSERT_FALSE(scan.ok());
  EXPECT_EQ(scan.status().message(),
            "stamp: 11.000000 s differs from header.stamp (10.000000 s); give one of them");
}

// RosScan() with `from` replaced by `to`.
std::string RosScanWith(const std::string& from, const std::string& to) {
  std::string json = RosScan();
  const size_t at = json.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return json.replace(at, from.size(), to);
}

TEST(ScanAdapterTest, TimingFieldsAreChecked) {
  EXPECT_EQ(ParseScan(RosScanWith("6.94444e-05", R"("Infinity")")).status().message(),
            "time_increment: must be finite (seconds)");
  EXPECT_EQ(
      ParseScan(RosScanWith(R"("scan_time": 0.04)", R"("scan_time": -0.04)")).status().message(),
      "scan_time: must be finite and >= 0 (seconds)");
}

}  // namespace
}  // namespace palletdock
