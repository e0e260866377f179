#include "core/localize/localize_request.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/localize/localizer.h"
#include "core/model/builtin_models.h"
#include "tests/localize/scene_fixture.h"

namespace palletdock {
namespace {

LocalizeRequest CleanRequest(std::uint64_t seed) {
  const SceneGeneratorOptions options;
  const GeneratedScene scene = *GenerateScene(SceneKind::kClean, seed, options);
  return SimulatedRequest(scene, options, seed);
}

TEST(ValidatedLocalizeRequestTest, CheckRefusesWhatValidateLocalizeRequestRefuses) {
  LocalizeRequest request = CleanRequest(3);
  ASSERT_TRUE(ValidatedLocalizeRequest::Check(request).ok());
  request.search.radius = -1.0;
  const StatusOr<ValidatedLocalizeRequest> checked = ValidatedLocalizeRequest::Check(request);
  ASSERT_FALSE(checked.ok());
  EXPECT_EQ(checked.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(checked.status().message(), ValidateLocalizeRequest(request).message());
  EXPECT_NE(checked.status().message().find("search.radius"), std::string::npos);
}

TEST(ValidatedLocalizeRequestTest, WithPointFilterChangesTheFilterAlone) {
  const StatusOr<ValidatedLocalizeRequest> checked =
      ValidatedLocalizeRequest::Check(CleanRequest(4));
  ASSERT_TRUE(checked.ok());
  const ValidatedLocalizeRequest plain = checked->WithPointFilter(nullptr);
  EXPECT_EQ(plain->point_filter, nullptr);
  EXPECT_EQ(plain->scans.size(), (*checked)->scans.size());
  EXPECT_EQ(plain->prior->x, (*checked)->prior->x);
  EXPECT_EQ(plain->search.radius, (*checked)->search.radius);
}

// The request checked where it entered is localized exactly as the plain
// one that Localize checks itself.
TEST(ValidatedLocalizeRequestTest, ACheckedRequestIsAnsweredAsThePlainOne) {
  const LocalizeRequest request = CleanRequest(13);
  const StatusOr<ValidatedLocalizeRequest> checked = ValidatedLocalizeRequest::Check(request);
  ASSERT_TRUE(checked.ok());
  const Localizer localizer{LocalizerOptions{}};
  const PalletModel euro = *BuiltinModel("euro");
  const StatusOr<LocalizeResult> a = localizer.Localize(request, euro);
  const StatusOr<LocalizeResult> b = localizer.Localize(*checked, euro);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE(a->accepted);
  ASSERT_EQ(a->pallets.size(), b->pallets.size());
  EXPECT_EQ(a->pallets[0].pose.x, b->pallets[0].pose.x);
  EXPECT_EQ(a->pallets[0].pose.y, b->pallets[0].pose.y);
  EXPECT_EQ(a->pallets[0].pose.theta, b->pallets[0].pose.theta);
  EXPECT_EQ(a->diagnostics.energy_evaluations, b->diagnostics.energy_evaluations);
}

}  // namespace
}  // namespace palletdock
