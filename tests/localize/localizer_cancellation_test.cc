// Interrupting a running localization through its CancelCheck.
#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <thread>
#include <vector>

#include "core/localize/localizer.h"
#include "core/model/builtin_models.h"
#include "tests/localize/scene_fixture.h"

namespace palletdock {
namespace {

// Counts the localizations that got as far as filtering their points.
class CountingFilter : public PointFilter {
 public:
  StatusOr<std::vector<bool>> KeepBeams(const AveragedScan& scan) const override {
    ++calls;
    return std::vector<bool>(scan.ranges.size(), true);
  }
  mutable std::atomic<int> calls{0};
};

class LocalizerCancellationTest : public ::testing::Test {
 protected:
  LocalizeRequest Request(std::uint64_t seed, SceneKind kind = SceneKind::kClean) {
    const GeneratedScene scene = *GenerateScene(kind, seed, options_);
    return SimulatedRequest(scene, options_, seed);
  }
  SceneGeneratorOptions options_;
  PalletModel euro_ = *BuiltinModel("euro");
  Localizer localizer_{LocalizerOptions{}};
};

TEST_F(LocalizerCancellationTest, PreCancelledTokenReturnsCancelledWithoutSearching) {
  LocalizeRequest request = Request(3);
  auto filter = std::make_shared<CountingFilter>();
  request.point_filter = filter;
  std::vector<long> asked;
  const StatusOr<LocalizeResult> r = localizer_.Localize(request, euro_, [&](long evaluations) {
    asked.push_back(evaluations);
    return true;
  });
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
  EXPECT_NE(r.status().message().find("cancelled"), std::string::npos);
  // Asked once, before any work: not even the point filter ran.
  EXPECT_EQ(asked, std::vector<long>{0});
  EXPECT_EQ(filter->calls.load(), 0);
}

TEST_F(LocalizerCancellationTest, BadInputIsStillInvalidArgumentWhenCancelled) {
  LocalizeRequest request = Request(3);
  request.search.radius = -1.0;
  const StatusOr<LocalizeResult> r = localizer_.Localize(request, euro_, [](long) { return true; });
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

TEST_F(LocalizerCancellationTest, TokenFlippedFromAnotherThreadStopsTheSearch) {
  for (std::uint64_t seed : {4, 9, 17}) {
    const LocalizeRequest request = Request(seed, SceneKind::kAdjacent);
    const StatusOr<LocalizeResult> full = localizer_.Localize(request, euro_);
    ASSERT_TRUE(full.ok());
    const long total = full->diagnostics.energy_evaluations;
    ASSERT_GT(total, 1000);
    const long threshold = total / 4;

    // The localizing thread reports when it has done `threshold`
    // evaluations and waits until the other thread has flipped the flag:
    // where the search stops is then fixed by counts, not by timing.
    std::atomic<bool> flag{false};
    std::promise<void> reached;
    bool reported = false;
    std::thread canceller([&, future = reached.get_future()]() mutable {
      future.wait();
      flag = true;
    });
    long last_asked = -1, stopped_at = -1;
    int asked_after_stop = 0;
    bool monotonic = true;
    const StatusOr<LocalizeResult> r = localizer_.Localize(request, euro_, [&](long evaluations) {
      if (stopped_at >= 0) ++asked_after_stop;
      monotonic = monotonic && evaluations >= last_asked;
      last_asked = evaluations;
      if (evaluations >= threshold && !reported) {
        reported = true;
        reached.set_value();
        while (!flag) std::this_thread::yield();
      }
      if (flag) stopped_at = evaluations;
      return flag.load();
    });
    if (!reported) reached.set_value();
    canceller.join();
    ASSERT_FALSE(r.ok()) << "seed " << seed;
    EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
    EXPECT_TRUE(monotonic);
    // It stopped at the first check after the flip, past the threshold and
    // well before the uncancelled search's end, and never asked again.
    EXPECT_GE(stopped_at, threshold);
    EXPECT_LT(stopped_at, total / 2) << "seed " << seed;
    EXPECT_EQ(asked_after_stop, 0);
    EXPECT_NE(r.status().message().find(std::to_string(stopped_at)), std::string::npos)
        << r.status().message();
  }
}

TEST_F(LocalizerCancellationTest, MonteCarloUncertaintyIsAskedBetweenSamplesAndStops) {
  const LocalizeRequest request = Request(3);
  LocalizerOptions with_mc;
  with_mc.uncertainty.monte_carlo = true;
  with_mc.uncertainty.monte_carlo_samples = 400;
  const Localizer mc_localizer(with_mc);
  long plain_asks = 0, mc_asks = 0;
  // The first localization on a model builds its distance field, which asks
  // too (after every grid row): built here, so the counts compare searches.
  ASSERT_TRUE(localizer_.Localize(request, euro_).ok());
  const auto plain = localizer_.Localize(request, euro_, [&](long) { return ++plain_asks < 0; });
  const auto full = mc_localizer.Localize(request, euro_, [&](long) { return ++mc_asks < 0; });
  ASSERT_TRUE(plain.ok() && full.ok());
  ASSERT_TRUE(full->accepted);
  ASSERT_TRUE(full->pallets.front().monte_carlo_covariance.has_value());
  // Thousands of samples take seconds: each one asks first.
  EXPECT_GE(mc_asks, plain_asks + 400);

  // A stop asked for during the samples (past every check of the run
  // without them) ends the localization there.
  long asks = 0, asked_after_stop = 0;
  bool stopped = false;
  const auto cancelled = mc_localizer.Localize(request, euro_, [&](long) {
    if (stopped) ++asked_after_stop;
    stopped = stopped || ++asks >= plain_asks + 10;
    return stopped;
  });
  ASSERT_FALSE(cancelled.ok());
  EXPECT_EQ(cancelled.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(asked_after_stop, 0);
}

TEST_F(LocalizerCancellationTest, ATokenThatNeverCancelsChangesNothing) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    LocalizeRequest request = Request(seed, seed % 2 ? SceneKind::kClean : SceneKind::kAdjacent);
    if (seed == 6) request.prior.reset();  // detection
    int asked = 0;
    const auto plain = localizer_.Localize(request, euro_);
    const auto checked = localizer_.Localize(request, euro_, [&](long) {
      ++asked;
      return false;
    });
    ASSERT_TRUE(plain.ok() && checked.ok());
    EXPECT_GT(asked, 10);
    EXPECT_EQ(plain->accepted, checked->accepted);
    EXPECT_EQ(plain->diagnostics.energy_evaluations, checked->diagnostics.energy_evaluations);
    ASSERT_EQ(plain->pallets.size(), checked->pallets.size());
    for (size_t i = 0; i < plain->pallets.size(); ++i) {
      EXPECT_EQ(plain->pallets[i].pose.x, checked->pallets[i].pose.x);
      EXPECT_EQ(plain->pallets[i].pose.y, checked->pallets[i].pose.y);
      EXPECT_EQ(plain->pallets[i].pose.theta, checked->pallets[i].pose.theta);
    }
  }
}

}  // namespace
}  // namespace palletdock
