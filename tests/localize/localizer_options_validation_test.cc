#include <gtest/gtest.h>

#include <cmath>
#include <string>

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

// The message names the option, its range as declared and the value; an
// open bound itself and a non-finite value are out of range.
TEST(LocalizerOptionsValidationTest, MessagesGiveTheRangeAndTheValue) {
  const auto message = [](void (*change)(LocalizerOptions&)) {
    LocalizerOptions options;
    change(options);
    std::string error;
    return options.IsValid(&error) ? std::string("ok") : error;
  };
  EXPECT_EQ(message([](LocalizerOptions& o) { o.acceptance.min_match_ratio = 0.0; }),
            "acceptance.min_match_ratio: must be in (0, 1], not 0");
  EXPECT_EQ(message([](LocalizerOptions& o) { o.acceptance.min_match_ratio = 1.0; }), "ok");
  EXPECT_EQ(message([](LocalizerOptions& o) { o.refinement.face_end_sigma = 0.1; }),
            "refinement.face_end_sigma: must be in [0, 0.1) m, not 0.1");
  EXPECT_EQ(message([](LocalizerOptions& o) { o.range_sigma = std::nan(""); }),
            "range_sigma: must be > 0 m, not NaN");
  EXPECT_EQ(message([](LocalizerOptions& o) { o.genetic.stall_tolerance = HUGE_VAL; }),
            "genetic.stall_tolerance: must be >= 0, not Infinity");
  EXPECT_EQ(message([](LocalizerOptions& o) { o.max_attempts = 1001; }),
            "max_attempts: must be in [1, 1000], not 1001");
  EXPECT_EQ(message([](LocalizerOptions& o) { o.candidates.max_pallets = 1000; }), "ok");
}

}  // namespace
}  // namespace palletdock
