#include "core/model/fork_openings.h"

#include <gtest/gtest.h>

#include "core/model/builtin_models.h"

namespace palletdock {
namespace {

// EPAL's 800 mm front: outer blocks 100 mm wide flush with the sides, so the
// forks go between y = -400 + 100 and 400 - 100 mm.
TEST(ForkOpeningsTest, EuroOpeningsLieBetweenItsOuterFrontBlocks) {
  const std::optional<ForkOpenings> o = ForkOpeningsOf(*BuiltinModel("euro"));
  ASSERT_TRUE(o.has_value());
  EXPECT_NEAR(o->min_y, -0.300, 1e-9);
  EXPECT_NEAR(o->max_y, 0.300, 1e-9);
}

TEST(ForkOpeningsTest, AFrontOfOneBlockHasNoOpenings) {
  const StatusOr<PalletModel> one =
      PalletModel::Create("post", false, {PalletBlock{0.05, 0.0, 0.1, 0.1}});
  ASSERT_TRUE(one.ok());
  EXPECT_FALSE(ForkOpeningsOf(*one).has_value());
}

}  // namespace
}  // namespace palletdock
