// The colour mixture's decision, learning it from images and from
// localizations, and the fallback that keeps vision from doing worse than
// LIDAR alone.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "tests/vision/appearance_fixture.h"

namespace palletdock {
namespace {

// An 8-bit OpenCV Lab pixel of chromaticity `c` at 8-bit lightness `l8`.
cv::Vec3b LabPixel(const Eigen::Vector2d& c, int l8 = 160) {
  const double scale = l8 * (100.0 / 255.0) + 16.0;
  return cv::Vec3b(static_cast<std::uint8_t>(l8),
                   cv::saturate_cast<std::uint8_t>(128.0 + c.x() * scale),
                   cv::saturate_cast<std::uint8_t>(128.0 + c.y() * scale));
}

bool IsPalletColoured(const ColourModel& model, const cv::Vec3b& lab) {
  const cv::Mat pixel(1, 1, CV_8UC3, cv::Scalar(lab[0], lab[1], lab[2]));
  cv::Mat mask;
  ClassifyPixels(pixel, model, &mask);
  return mask.at<std::uint8_t>(0, 0) != 0;
}

ColourComponent Component(double a, double b, double variance) {
  ColourComponent c;
  c.mean = Eigen::Vector2d(a, b);
  c.covariance = variance * Eigen::Matrix2d::Identity();
  return c;
}

TEST(ColourMixtureTest, BackgroundLikeThePalletIsRejectedByTheLikelihoodRatio) {
  ColourModel model;
  model.pallet = {Component(0.10, 0.40, 0.002), Component(-0.05, -0.40, 0.002)};
  // Kraft cardboard: 1.8 pallet standard deviations from the wood, inside
  // the gate of 3, but more likely cardboard.
  const Eigen::Vector2d kraft(0.18, 0.40);
  EXPECT_TRUE(IsPalletColoured(model, LabPixel(kraft)));
  model.background = {Component(0.18, 0.40, 0.0005), Component(0.0, 0.0, 0.001)};
  EXPECT_FALSE(IsPalletColoured(model, LabPixel(kraft)));
  EXPECT_TRUE(IsPalletColoured(model, LabPixel({0.10, 0.40})));
  // Both appearances are pallet.
  EXPECT_TRUE(IsPalletColoured(model, LabPixel({-0.05, -0.40})));
  // Far from every pallet colour: rejected whatever the background says.
  EXPECT_FALSE(IsPalletColoured(model, LabPixel({0.6, -0.2})));
  EXPECT_FALSE(IsPalletColoured(model, LabPixel({0.0, 0.0})));
  // ColourDistance is to the nearest pallet component.
  EXPECT_NEAR(ColourDistance(model, Eigen::Vector3d(160, LabPixel({-0.05, -0.40})[1],
                                                    LabPixel({-0.05, -0.40})[2])),
              0.0, 0.5);
}

// Two pallet looks and pallet-like cardboard, as BGR patches with noise.
TEST(ColourMixtureTest, LearnsSeveralLooksAndCardboardAsBackground) {
  const cv::Scalar pine(80, 199, 204), blue(158, 84, 13), kraft(61, 117, 173), grey(128, 132, 133);
  cv::Mat image(120, 160, CV_8UC3), mask(120, 160, CV_8UC1);
  image(cv::Rect(0, 0, 80, 60)).setTo(pine);
  image(cv::Rect(80, 0, 80, 60)).setTo(blue);
  image(cv::Rect(0, 60, 80, 60)).setTo(kraft);
  image(cv::Rect(80, 60, 80, 60)).setTo(grey);
  mask.setTo(kMaskBackground);
  mask(cv::Rect(0, 0, 160, 60)).setTo(kMaskPallet);
  cv::Mat noise(image.size(), CV_8UC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(2));
  cv::Mat noisy = image + noise;
  ColourLearningOptions options;
  options.pallet_components = 4;
  options.background_components = 4;
  options.white_balance = false;
  const StatusOr<ColourModel> model = LearnColourModel({noisy, noisy}, {mask, mask}, options);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_GE(model->pallet.size(), 2u);
  EXPECT_GE(model->background.size(), 2u);
  auto decide = [&](const cv::Scalar& bgr) {
    cv::Mat patch(1, 1, CV_8UC3, bgr), lab;
    cv::cvtColor(patch, lab, cv::COLOR_BGR2Lab);
    return IsPalletColoured(*model, lab.at<cv::Vec3b>(0, 0));
  };
  EXPECT_TRUE(decide(pine));
  EXPECT_TRUE(decide(blue));
  EXPECT_FALSE(decide(kraft));
  EXPECT_FALSE(decide(grey));
  // Reproducible: the same samples and seed give the same model.
  const StatusOr<ColourModel> again = LearnColourModel({noisy, noisy}, {mask, mask}, options);
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again->pallet.size(), model->pallet.size());
  for (size_t k = 0; k < model->pallet.size(); ++k)
    EXPECT_EQ(again->pallet[k].mean, model->pallet[k].mean);
}

TEST(ColourMixtureTest, BadLearningInputNamesTheSample) {
  cv::Mat image(40, 40, CV_8UC3, cv::Scalar(80, 199, 204)), small(20, 20, CV_8UC1);
  ColourLearningOptions options;
  options.background_components = 2;
  const StatusOr<ColourModel> model = LearnColourModel({image}, {small}, options);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.status().message().find("samples[0].mask"), std::string::npos);
  cv::Mat all_pallet(40, 40, CV_8UC1, cv::Scalar(kMaskPallet));
  const StatusOr<ColourModel> no_background = LearnColourModel({image}, {all_pallet}, options);
  ASSERT_FALSE(no_background.ok());
  EXPECT_NE(no_background.status().message().find("background pixels"), std::string::npos);
}

// The mask of a localized pallet against the renderer's own labels.
TEST(ColourCalibrationTest, PalletMaskLiesOnThePallet) {
  const CameraRenderer renderer = *CameraRenderer::Create(SimulatedForkliftCamera());
  long on_pallet = 0, labelled = 0;
  for (std::uint64_t seed = 881000; seed < 881006; ++seed) {
    const AppearanceScene s =
        MakeAppearanceScene(renderer, PalletLook::kNewPine, SceneKind::kClean, seed);
    const cv::Mat mask = PalletMask(CalibratedCamera(), *BuiltinModel("euro"), *s.scene.target);
    const cv::Mat pallet = mask == kMaskPallet;
    labelled += cv::countNonZero(pallet);
    on_pallet +=
        cv::countNonZero(pallet & (s.image.labels == static_cast<int>(PixelLabel::kPallet)));
    // No background label on the pallet.
    EXPECT_EQ(cv::countNonZero((mask == kMaskBackground) &
                               (s.image.labels == static_cast<int>(PixelLabel::kPallet))),
              0);
  }
  ASSERT_GT(labelled, 1000);
  EXPECT_GE(static_cast<double>(on_pallet) / labelled, 0.97);
}

TEST(ColourCalibrationTest, ImagesOfTheWrongSizeAndUnusableRequestsAreNamed) {
  const CameraRenderer renderer = *CameraRenderer::Create(SimulatedForkliftCamera());
  AppearanceScene s = MakeAppearanceScene(renderer, PalletLook::kBrown, SceneKind::kClean, 881100);
  const Localizer localizer{LocalizerOptions{}};
  const PalletModel euro = *BuiltinModel("euro");
  cv::Mat small(10, 10, CV_8UC3);
  StatusOr<ColourCalibrationSummary> r =
      CalibrateColour(localizer, CalibratedCamera(), euro, {{"a.json", s.request, small}}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("a.json: image: 10x10"), std::string::npos)
      << r.status().message();
  // A prior far from the pallet: nothing accepted, nothing to learn from.
  LocalizeRequest away = s.request;
  away.prior->y += 3.0;
  r = CalibrateColour(localizer, CalibratedCamera(), euro, {{"b.json", away, s.image.bgr}}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("b.json: not accepted"), std::string::npos)
      << r.status().message();
}

TEST(VisionLocalizationTest, WithoutAFilterItIsTheLocalizer) {
  const CameraRenderer renderer = *CameraRenderer::Create(SimulatedForkliftCamera());
  const AppearanceScene s =
      MakeAppearanceScene(renderer, PalletLook::kBrown, SceneKind::kBoxes, 881200);
  const Localizer localizer{LocalizerOptions{}};
  const PalletModel euro = *BuiltinModel("euro");
  const StatusOr<LocalizeResult> a = LocalizeWithVision(localizer, s.request, euro, nullptr);
  const StatusOr<LocalizeResult> b = localizer.Localize(s.request, euro);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->diagnostics.filter_use, FilterUse::kOff);
  ASSERT_EQ(a->accepted, b->accepted);
  if (a->accepted) {
    EXPECT_EQ(a->pallets[0].pose.x, b->pallets[0].pose.x);
  }
}

// A model of the wrong pallets (the shipped default on new pine, grey and
// painted pallets): whenever the answer is a fallback it is exactly LIDAR
// alone's, and it says why.
TEST(VisionLocalizationTest, AFallbackIsExactlyLidarAlone) {
  const CameraRenderer renderer = *CameraRenderer::Create(SimulatedForkliftCamera());
  const Localizer localizer{LocalizerOptions{}};
  const PalletModel euro = *BuiltinModel("euro");
  int fallbacks = 0, applied = 0;
  for (PalletLook look : {PalletLook::kNewPine, PalletLook::kGreyWood, PalletLook::kBrown}) {
    for (SceneKind kind : {SceneKind::kBoxes, SceneKind::kPipes, SceneKind::kWall}) {
      for (std::uint64_t seed = 881300; seed < 881304; ++seed) {
        const AppearanceScene s = MakeAppearanceScene(renderer, look, kind, seed);
        const std::shared_ptr<const ColourPointFilter> filter =
            *ColourPointFilter::Create(CalibratedCamera(), s.image.bgr, DefaultPalletColourModel(),
                                       ColourFilterOptions(), euro, s.scene.prior, s.scene.search);
        const StatusOr<LocalizeResult> with =
            LocalizeWithVision(localizer, s.request, euro, filter);
        ASSERT_TRUE(with.ok()) << with.status().ToString();
        EXPECT_NE(with->diagnostics.filter_use, FilterUse::kOff);
        if (with->diagnostics.filter_use != FilterUse::kFallback) {
          ++applied;
          continue;
        }
        ++fallbacks;
        const StatusOr<LocalizeResult> alone = localizer.Localize(s.request, euro);
        ASSERT_TRUE(alone.ok());
        EXPECT_FALSE(with->diagnostics.filter_fallback_reason.empty());
        EXPECT_EQ(with->diagnostics.points_removed_by_filter, 0);
        ASSERT_EQ(with->accepted, alone->accepted);
        ASSERT_EQ(with->pallets.size(), alone->pallets.size());
        for (size_t k = 0; k < alone->pallets.size(); ++k) {
          EXPECT_EQ(with->pallets[k].pose.x, alone->pallets[k].pose.x);
          EXPECT_EQ(with->pallets[k].pose.y, alone->pallets[k].pose.y);
          EXPECT_EQ(with->pallets[k].pose.theta, alone->pallets[k].pose.theta);
        }
      }
    }
  }
  std::printf("%d fallbacks, %d applied\n", fallbacks, applied);
  EXPECT_GT(fallbacks, 0);
}

TEST(VisionLocalizationTest, BadOptionsNameTheField) {
  VisionFallbackOptions options;
  options.max_removed_share = 0.0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_removed_share"), std::string::npos);
  options = VisionFallbackOptions();
  options.min_pallet_coloured_share = 2.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("min_pallet_coloured_share"), std::string::npos);
}

}  // namespace
}  // namespace palletdock
