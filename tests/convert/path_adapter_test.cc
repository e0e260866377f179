#include "proto/convert/path_adapter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/planning/path_solver.h"
#include "proto/convert/json_io.h"

namespace palletdock {
namespace {

TEST(PathAdapterTest, JsonHasTheConventionsFieldsAndRoundTrips) {
  const Posture start{0, 0, 0, 0};
  const Posture goal{4.41, 0.98, 0.85, 0.1};
  const StatusOr<Path> path = PathSolver().Solve(start, goal);
  ASSERT_TRUE(path.ok());
  const StatusOr<VelocityProfile> profile = VelocityProfile::Compute(*path, {});
  ASSERT_TRUE(profile.ok());
  const v1::Path proto = PathToProto(*path, goal, 0.5, &*profile);
  const std::string json = PathToJson(proto);
  for (const char* field : {"\"start\":{\"x\":0,\"y\":0,\"theta\":0,\"kappa\":0}", "\"goal\":",
                            "\"segments\":[{\"kappa\":[0,", "\"length\":", "\"samples\":[",
                            "\"s\":0,", "\"speed\":", "\"duration\":"}) {
    EXPECT_NE(json.find(field), std::string::npos) << field << " in " << json;
  }
  // Samples every 0.5 m plus the end.
  EXPECT_EQ(proto.samples_size(), static_cast<int>(std::floor(path->Length() / 0.5)) + 2);
  EXPECT_NEAR(proto.samples(proto.samples_size() - 1).x(), 4.41, 1e-6);

  v1::Path parsed;
  ASSERT_TRUE(JsonToMessage(json, &parsed).ok());
  const StatusOr<Path> back = PathFromProto(parsed);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->segments().size(), 1u);
  EXPECT_EQ(back->segments()[0].b, path->segments()[0].b);
  EXPECT_EQ(back->segments()[0].length, path->segments()[0].length);
  EXPECT_NEAR(back->End().y, 0.98, 1e-9);
}

TEST(PathAdapterTest, BadPathsNameTheField) {
  v1::Path p;
  EXPECT_NE(PathFromProto(p).status().message().find("start"), std::string::npos);
  *p.mutable_start() = PostureToProto({0, 0, 0, 0});
  p.mutable_start()->clear_kappa();
  EXPECT_NE(PathFromProto(p).status().message().find("start: kappa: missing"), std::string::npos);
  *p.mutable_start() = PostureToProto({0, 0, 0, 0});
  v1::PathSegment* s = p.add_segments();
  s->add_kappa(0.0);
  s->set_length(1.0);
  EXPECT_NE(PathFromProto(p).status().message().find("segments[0].kappa: expected 4"),
            std::string::npos);
  for (int i = 0; i < 3; ++i) s->add_kappa(0.0);
  s->set_length(-1.0);
  EXPECT_NE(PathFromProto(p).status().message().find("segments[0].length"), std::string::npos);
  s->set_length(1.0);
  EXPECT_TRUE(PathFromProto(p).ok());
}

}  // namespace
}  // namespace palletdock
