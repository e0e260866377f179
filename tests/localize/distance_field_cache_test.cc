#include "core/localize/distance_field_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>

#include "core/model/builtin_models.h"

namespace palletdock {
namespace {

constexpr double kResolution = 0.01;
constexpr double kMargin = 0.3;

// One block of `depth` x `width` m: a field of known size.
PalletModel OneBlock(const std::string& name, double depth, double width) {
  return *PalletModel::Create(name, false, {{0.5 * depth, 0.0, depth, width}});
}

TEST(DistanceFieldCacheTest, FieldSizeIsKnownBeforeBuilding) {
  const PalletModel block = OneBlock("b", 1.0, 2.0);
  // (1.0 + 0.6) / 0.01 + 1 = 161 columns, (2.0 + 0.6) / 0.01 + 1 = 261 rows,
  // four orientations of 4-byte floats.
  EXPECT_EQ(ModelDistanceField::BytesFor(block, kResolution, kMargin), 161u * 261u * 16u);
  EXPECT_EQ(ModelDistanceField(block, kResolution, kMargin).bytes(), 161u * 261u * 16u);
}

TEST(DistanceFieldCacheTest, ModelsDifferingOnlyInNameShareOneField) {
  DistanceFieldCache cache(64u << 20);
  const auto a = cache.Get(OneBlock("a", 1.0, 1.0), kResolution, kMargin, nullptr);
  const auto b = cache.Get(OneBlock("b", 1.0, 1.0), kResolution, kMargin, nullptr);
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(cache.entries(), 1u);
}

TEST(DistanceFieldCacheTest, KeepsWithinItsBudgetDroppingTheLeastRecentlyUsed) {
  const size_t one = ModelDistanceField::BytesFor(OneBlock("x", 1.0, 1.0), kResolution, kMargin);
  DistanceFieldCache cache(3 * one + one / 2);  // room for three
  const PalletModel first = OneBlock("first", 1.0, 1.0);
  const auto kept = cache.Get(first, kResolution, kMargin, nullptr);
  for (int i = 1; i < 10; ++i) {
    // Same size, other geometry: y shifted.
    const PalletModel other = *PalletModel::Create("m", false, {{0.5, 0.001 * i, 1.0, 1.0}});
    cache.Get(other, kResolution, kMargin, nullptr);
    cache.Get(first, kResolution, kMargin, nullptr);  // keeps `first` recently used
    EXPECT_LE(cache.bytes(), cache.capacity());
  }
  EXPECT_EQ(cache.entries(), 3u);
  EXPECT_EQ(cache.Get(first, kResolution, kMargin, nullptr).get(), kept.get());
  cache.SetCapacity(one);
  EXPECT_EQ(cache.entries(), 1u);
  cache.SetCapacity(0);
  EXPECT_EQ(cache.bytes(), 0u);
  // A field larger than the budget is built and used, not kept.
  EXPECT_NE(cache.Get(first, kResolution, kMargin, nullptr), nullptr);
  EXPECT_EQ(cache.entries(), 0u);
}

TEST(DistanceFieldCacheTest, ABuildStopsWhenCancelledAndKeepsNothing) {
  DistanceFieldCache cache(64u << 20);
  int asked = 0;
  const auto field =
      cache.Get(OneBlock("big", 5.0, 5.0), kResolution, kMargin, [&asked] { return ++asked > 10; });
  EXPECT_EQ(field, nullptr);
  EXPECT_EQ(asked, 11);  // once per grid row until told to stop
  EXPECT_EQ(cache.entries(), 0u);
}

TEST(DistanceFieldCacheTest, ALongBuildHoldsUpNoOtherModel) {
  DistanceFieldCache cache(256u << 20);
  std::atomic<bool> release{false};
  std::atomic<bool> building{false};
  // A build that waits on its first row until released.
  auto slow = std::async(std::launch::async, [&] {
    return cache.Get(OneBlock("slow", 5.0, 5.0), kResolution, kMargin, [&] {
      building = true;
      while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      return false;
    });
  });
  while (!building) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const PalletModel euro = *BuiltinModel("euro");
  auto other = std::async(std::launch::async,
                          [&] { return cache.Get(euro, kResolution, kMargin, nullptr); });
  // The other model's field comes while the slow build still waits.
  ASSERT_EQ(other.wait_for(std::chrono::seconds(20)), std::future_status::ready);
  EXPECT_NE(other.get(), nullptr);
  release = true;
  EXPECT_NE(slow.get(), nullptr);
}

}  // namespace
}  // namespace palletdock
