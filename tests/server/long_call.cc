#include "tests/server/long_call.h"

#include <random>

#include "core/geometry/angle.h"
#include "core/localize/localizer.h"
#include "proto/convert/localize_adapter.h"

namespace palletdock::testing {

v1::LocalizeCall LongCall() {
  std::mt19937 random(5);
  std::uniform_real_distribution<double> range(0.5, 10.0);
  LaserScan scan;
  constexpr int kBeams = 5000;
  scan.angle_min = -3.1;
  scan.angle_increment = 6.2 / kBeams;
  scan.range_min = 0.05;
  scan.range_max = 30.0;
  for (int i = 0; i < kBeams; ++i) scan.ranges.push_back(range(random));
  LocalizeRequest request;
  request.scans = {scan};
  request.prior = Pose2d{3.0, 0.0, 0.0};
  request.search = {20.0, kPi};
  v1::LocalizeCall call;
  *call.mutable_request() = RequestToProto(request, "euro");
  return call;
}

}  // namespace palletdock::testing
