#include "proto/convert/localize_adapter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "palletdock/v1/sim.pb.h"
#include "proto/convert/json_io.h"
#include "proto/convert/request_files.h"

namespace palletdock {
namespace {

LaserScan SmallScan(double first_range) {
  LaserScan scan;
  scan.angle_min = -0.5;
  scan.angle_increment = 0.25;
  scan.range_min = 0.05;
  scan.range_max = 20.0;
  scan.ranges = {first_range, 2.0, std::nan(""), 3.0, 4.0};
  return scan;
}

TEST(LocalizeAdapterTest, RequestRoundTripThroughJson) {
  LocalizeRequest request;
  request.scans = {SmallScan(1.0), SmallScan(1.5)};
  request.prior = Pose2d{2.5, 0.1, 0.2};
  request.search = {0.75, 0.5};

  v1::LocalizeRequest proto;
  ASSERT_TRUE(JsonToMessage(LocalizeRequestToJson(request, "half_euro"), &proto).ok());
  EXPECT_EQ(proto.model(), "half_euro");
  const StatusOr<LocalizeRequest> back = RequestFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->scans.size(), 2u);
  EXPECT_EQ(back->scans[1].ranges[0], 1.5);
  EXPECT_TRUE(std::isnan(back->scans[0].ranges[2]));
  ASSERT_TRUE(back->prior.has_value());
  EXPECT_EQ(back->prior->x, 2.5);
  EXPECT_EQ(back->prior->y, 0.1);
  EXPECT_EQ(back->prior->theta, 0.2);
  EXPECT_EQ(back->search.radius, 0.75);
  EXPECT_EQ(back->search.angle, 0.5);
}

TEST(LocalizeAdapterTest, DetectionRequestHasNoPriorAndNoSearch) {
  LocalizeRequest request;
  request.scans = {SmallScan(1.0)};
  const std::string json = LocalizeRequestToJson(request, "euro");
  EXPECT_EQ(json.find("prior"), std::string::npos) << json;
  EXPECT_EQ(json.find("search"), std::string::npos) << json;
  v1::LocalizeRequest proto;
  ASSERT_TRUE(JsonToMessage(json, &proto).ok());
  const StatusOr<LocalizeRequest> back = RequestFromProto(proto);
  ASSERT_TRUE(back.ok());
  EXPECT_FALSE(back->prior.has_value());
}

TEST(LocalizeAdapterTest, UnsetSearchFieldsTakeTheConventionDefaults) {
  v1::LocalizeRequest proto;
  ASSERT_TRUE(
      JsonToMessage(R"({"prior": {"x": 1, "y": 0, "theta": 0}, "search": {"radius": 0.3}})", &proto)
          .ok());
  const StatusOr<LocalizeRequest> request = RequestFromProto(proto);
  ASSERT_TRUE(request.ok());
  EXPECT_EQ(request->search.radius, 0.3);
  EXPECT_NEAR(request->search.angle, M_PI / 2, 1e-15);
}

TEST(LocalizeAdapterTest, StructuralErrorsNameTheField) {
  struct Case {
    const char* json;
    const char* message_start;
  };
  const Case cases[] = {
      {R"({"scans": [{"angle_min": 0, "angle_increment": 0.1, "range_min": 0, "range_max": 1},
                     {"angle_min": 0, "range_min": 0, "range_max": 1}]})",
       "scans[1].angle_increment: missing"},
      {R"({"prior": {"x": 1, "theta": 0}})", "prior.y: missing"},
      {R"({"prior": {}})", "prior.x: missing"},
      {R"({"search": {"radius": 1}})", "search: given without a prior"},
  };
  for (const Case& c : cases) {
    v1::LocalizeRequest proto;
    ASSERT_TRUE(JsonToMessage(c.json, &proto).ok()) << c.json;
    const StatusOr<LocalizeRequest> request = RequestFromProto(proto);
    ASSERT_FALSE(request.ok()) << c.json;
    EXPECT_EQ(request.status().message().rfind(c.message_start, 0), 0u)
        << request.status().message();
  }
}

LocalizedPallet Pallet(double x, double match) {
  LocalizedPallet p;
  p.pose = {x, -0.25, 0.125};
  // Distinct entries so that a transposed or column-major copy shows.
  p.covariance << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  p.covariance *= 1e-6;
  p.match_ratio = match;
  return p;
}

TEST(LocalizeAdapterTest, AcceptedResultCarriesTheBestPallet) {
  LocalizeResult result;
  result.accepted = true;
  result.pallets = {Pallet(2.5, 0.93), Pallet(4.0, 0.85)};
  result.diagnostics.elapsed_seconds = 0.0017;

  v1::LocalizeResult proto;
  const std::string line = LocalizeResultToJsonLine("scene-0001.json", result);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  ASSERT_TRUE(JsonToMessage(line, &proto).ok()) << line;
  EXPECT_EQ(proto.file(), "scene-0001.json");
  EXPECT_TRUE(proto.accepted());
  EXPECT_EQ(proto.pose().x(), 2.5);
  EXPECT_EQ(proto.pose().y(), -0.25);
  EXPECT_EQ(proto.pose().theta(), 0.125);
  ASSERT_EQ(proto.covariance_size(), 9);
  for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(proto.covariance(i), (i + 1) * 1e-6) << i;
  EXPECT_EQ(proto.match_ratio(), 0.93);
  EXPECT_DOUBLE_EQ(proto.elapsed_ms(), 1.7);
  ASSERT_EQ(proto.pallets_size(), 2);
  EXPECT_EQ(proto.pallets(1).pose().x(), 4.0);
  EXPECT_EQ(proto.pallets(1).match_ratio(), 0.85);
  EXPECT_EQ(proto.pallets(1).covariance_size(), 9);
  EXPECT_TRUE(proto.reason().empty());
  EXPECT_EQ(line.find("\"reason\""), std::string::npos) << line;
}

TEST(LocalizeAdapterTest, RejectedResultHasReasonButNoPose) {
  LocalizeResult result;
  result.accepted = false;
  result.reason = "best match ratio 0.42 below 0.80";
  result.diagnostics.elapsed_seconds = 0.25;
  const std::string line = LocalizeResultToJsonLine("empty.json", result);
  for (const char* absent : {"\"pose\"", "\"covariance\"", "\"match_ratio\"", "\"pallets\""})
    EXPECT_EQ(line.find(absent), std::string::npos) << absent << " in " << line;
  EXPECT_NE(line.find("\"accepted\":false"), std::string::npos) << line;
  v1::LocalizeResult proto;
  ASSERT_TRUE(JsonToMessage(line, &proto).ok());
  EXPECT_EQ(proto.reason(), result.reason);
  EXPECT_DOUBLE_EQ(proto.elapsed_ms(), 250.0);
}

// How the real pallet departed from its model reaches the JSON line, for an
// accepted pallet and for the best rejected candidate alike.
TEST(LocalizeAdapterTest, ModelDeviationIsReportedPerRowAndPerBlock) {
  ModelDeviation deviation;
  deviation.row_offsets = {0.0, 0.04, 0.075};
  deviation.width_scale = 0.025;
  deviation.block_scale = -0.1;
  deviation.block_dx = {0.0, 0.0, 0.0, 0.01, -0.005, 0.0, 0.02, 0.0, -0.015};
  deviation.block_dy = {0.0, 0.0, 0.0, -0.02, 0.0, 0.005, 0.0, 0.015, 0.0};
  LocalizeResult accepted;
  accepted.accepted = true;
  accepted.pallets = {Pallet(2.5, 0.93)};
  accepted.pallets[0].deviation = deviation;
  LocalizeResult rejected;
  rejected.reason = "no pallet accepted";
  rejected.best_rejected = RejectedCandidate{};
  rejected.best_rejected->deviation = deviation;
  v1::LocalizeResult a, r;
  ASSERT_TRUE(JsonToMessage(LocalizeResultToJsonLine("a.json", accepted), &a).ok());
  ASSERT_TRUE(JsonToMessage(LocalizeResultToJsonLine("r.json", rejected), &r).ok());
  ASSERT_EQ(a.pallets_size(), 1);
  const v1::LocalizedPallet& p = a.pallets(0);
  const v1::RejectedCandidate& c = r.best_rejected();
  EXPECT_EQ(p.width_scale(), 0.025);
  EXPECT_EQ(c.block_scale(), -0.1);
  ASSERT_EQ(p.row_offsets_size(), 3);
  EXPECT_EQ(p.row_offsets(2), 0.075);
  ASSERT_EQ(p.block_dx_size(), 9);
  ASSERT_EQ(c.block_dy_size(), 9);
  for (int b = 0; b < 9; ++b) {
    EXPECT_EQ(p.block_dx(b), deviation.block_dx[b]) << b;
    EXPECT_EQ(p.block_dy(b), deviation.block_dy[b]) << b;
    EXPECT_EQ(c.block_dx(b), deviation.block_dx[b]) << b;
    EXPECT_EQ(c.block_dy(b), deviation.block_dy[b]) << b;
  }
}

TEST(LocalizeAdapterTest, MonteCarloCovarianceIsReportedWhenComputed) {
  LocalizedPallet pallet = Pallet(1.0, 0.9);
  pallet.monte_carlo_covariance = Eigen::Matrix3d::Identity() * 4e-4;
  const v1::LocalizedPallet proto = PalletToProto(pallet);
  ASSERT_EQ(proto.covariance_size(), 9);
  EXPECT_EQ(proto.covariance(0), 4e-4);
  EXPECT_EQ(proto.covariance(1), 0.0);
  EXPECT_EQ(proto.covariance(8), 4e-4);
}

TEST(LocalizeAdapterTest, SceneTruthIsAParseableSceneTruth) {
  const uint64_t seed = (uint64_t{1} << 63) + 5;  // beyond a double's exact integers
  const std::string json =
      SceneTruthToJson("adjacent", seed, "euro", "s3000", {{3.0, 0.1, 0.2}, {3.1, 1.3, 0.0}});
  v1::SceneTruth truth;
  ASSERT_TRUE(JsonToMessage(json, &truth).ok()) << json;
  EXPECT_EQ(truth.kind(), "adjacent");
  EXPECT_EQ(truth.seed(), seed);
  EXPECT_EQ(truth.model(), "euro");
  EXPECT_EQ(truth.scanner(), "s3000");
  ASSERT_EQ(truth.pallets_size(), 2);
  EXPECT_EQ(truth.pallets(0).x(), 3.0);
  EXPECT_EQ(truth.pallets(1).y(), 1.3);
  EXPECT_TRUE(truth.pallets(1).has_theta());  // a zero heading is written, not dropped
  EXPECT_FALSE(truth.note().empty());

  ASSERT_TRUE(JsonToMessage(SceneTruthToJson("empty", 7, "euro", "s3000", {}), &truth).ok());
  EXPECT_EQ(truth.pallets_size(), 0);
}

}  // namespace
}  // namespace palletdock
