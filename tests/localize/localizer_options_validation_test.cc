#include <gtest/gtest.h>

#include "core/localize/localizer.h"
#include "core/model/builtin_models.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scanner.h"

namespace palletdock {
namespace {

// Invalid options are refused in every build type (an assert was compiled
// out of release builds, which then ran with them): Localize answers
// InvalidArgument naming the option, before any work.
TEST(LocalizerOptionsValidationTest, InvalidOptionsAreAnErrorNamingTheOption) {
  LocalizerOptions options;
  options.genetic.population_size = 1;
  const Localizer localizer(options);
  EXPECT_EQ(localizer.options_status().code(), StatusCode::kInvalidArgument);
  Scene scene;
  scene.pallets.push_back({*BuiltinModel("euro"), {2.5, 0.0, 0.0}});
  const StatusOr<std::vector<LaserScan>> scans = SimulateScans(scene, SickS3000(), 2, 1);
  ASSERT_TRUE(scans.ok());
  LocalizeRequest request;
  request.scans = *scans;
  request.prior = Pose2d{2.5, 0.0, 0.0};
  const StatusOr<LocalizeResult> r = localizer.Localize(request, *BuiltinModel("euro"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("genetic.population_size"), std::string::npos)
      << r.status().message();
  // Valid options: the same request is answered.
  EXPECT_TRUE(Localizer(LocalizerOptions{}).options_status().ok());
  EXPECT_TRUE(Localizer(LocalizerOptions{}).Localize(request, *BuiltinModel("euro")).ok());
}

}  // namespace
}  // namespace palletdock
