#ifndef PALLETDOCK_CORE_VISION_COLOUR_MODEL_H_
#define PALLETDOCK_CORE_VISION_COLOUR_MODEL_H_

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/common/status.h"

namespace palletdock {

// One Gaussian of a colour mixture over the chromaticity
// (a*, b*) / (L* + 16) of CIE L*a*b* (see ColourModel).
struct ColourComponent {
  std::string name;  // optional, for people ("new pine", "floor")
  // Share of its class (pallet or background); a class's weights need not
  // sum to one, they are normalised.
  double weight = 1.0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
};

// The pallet's colour as a statistical decision in CIE L*a*b* (the paper's "pixels
// with certain RGB characteristic", made robust). Features are the
// chromaticity (a*, b*) / (L* + 16): L* + 16 is proportional to the cube root
// of luminance, as a* and b* are in the cube-root range, so the ratio does not
// change when the light gets brighter or darker.
//
// Real sites mix pallets (new pine, used grey and brown wood, painted pools,
// plastic) and have pallet-like background (kraft cardboard), so both classes
// are mixtures. A pixel is pallet-coloured when
//   - its Mahalanobis distance to the nearest pallet component is within
//     `gate` (colours no pallet has never pass, whatever the background), and
//   - with background components, its log likelihood under the most likely
//     pallet component exceeds that under the most likely background
//     component by at least `min_log_ratio` (a likelihood-ratio test; the
//     most likely component stands for its mixture, which costs no exp()).
// Without background components the decision is the gate alone.
struct ColourModel {
  std::vector<ColourComponent> pallet;      // at least one
  std::vector<ColourComponent> background;  // may be empty
  double gate = 3.0;
  double min_log_ratio = 0.0;
  // Darker pixels (L* below this, of 100) carry no usable chromaticity.
  double min_lightness = 8.0;
  // Camera noise in a* and b* (Lab units): it enters the chromaticity divided
  // by L* + 16, so a dim pallet's pixels scatter more than the samples did.
  // The decision adds (chroma_noise / (L* + 16))^2 to every covariance at
  // each pixel's lightness.
  double chroma_noise = 3.0;
  // Whether images are grey-world balanced (GreyWorldGains) before the
  // decision; the model must have been learned the same way.
  bool white_balance = true;

  // Checks every field; errors name the field ("pallet[1].covariance: ...").
  Status Validate() const;
};

// Pallet wood as the shipped default when no model is configured: the model
// LearnColourModel gives (white-balanced, gate 3, one component, no
// background) on labelled renders of the simulator's original wood tones
// (tests/vision/fusion_fixture.h, LearnedWoodModel). Other pallets should be
// learned (palletctl calibrate colour); the localization falls back to LIDAR
// alone where it misleads (vision_localization.h).
ColourModel DefaultPalletColourModel();

// The chromaticity of an 8-bit OpenCV Lab pixel (L scaled to 0..255, a and b
// offset by 128).
Eigen::Vector2d Chromaticity(const cv::Vec3b& lab);

// Grey-world colour constancy: per-channel gains that make the image's mean
// colour grey, keeping its mean brightness. Warehouses are mostly grey floor
// and walls, so this undoes a colour-temperature shift of the light. Uses
// every `stride`-th pixel of each `stride`-th row.
cv::Scalar GreyWorldGains(const cv::Mat& bgr, int stride = 4);

// `bgr` times the gains, then to 8-bit Lab.
cv::Mat BalancedLab(const cv::Mat& bgr, const cv::Scalar& gains);

// How LearnColourModel builds its mixtures.
struct ColourLearningOptions {
  // At most this many components per class (k-means clusters of the
  // samples; clusters with under 2 % of their class's samples are dropped).
  // 0 background components: a pallet-only model decided by the gate.
  int pallet_components = 1;
  int background_components = 0;
  double gate = 3.0;
  double min_log_ratio = 0.0;
  bool white_balance = true;
  // Samples per class are subsampled evenly to at most this many (speed).
  int max_samples_per_class = 30000;
  std::uint64_t seed = 1;  // k-means initialisation

  // Checks every field; the message names the first bad one.
  bool IsValid(std::string* error) const;
};

// Mask values of LearnColourModel: pallet, background, and pixels to leave
// out (borders, anything uncertain). Any other non-zero value is pallet.
inline constexpr std::uint8_t kMaskPallet = 255;
inline constexpr std::uint8_t kMaskBackground = 0;
inline constexpr std::uint8_t kMaskIgnore = 128;

// Learns the model from labelled samples: for each 8-bit BGR image, a mask
// (CV_8UC1, the image's size) with the values above. With
// `options.white_balance`, each image is grey-world balanced first, as the
// filter does. InvalidArgument names the bad sample; fewer than 50 usable
// pallet pixels in all (or, with background components, 50 background ones)
// is an error.
StatusOr<ColourModel> LearnColourModel(const std::vector<cv::Mat>& images,
                                       const std::vector<cv::Mat>& masks,
                                       const ColourLearningOptions& options);

// The single-Gaussian, gate-only model of the original filter.
StatusOr<ColourModel> LearnColourModel(const std::vector<cv::Mat>& images,
                                       const std::vector<cv::Mat>& masks, bool white_balance,
                                       double gate = 3.0);

// Marks (255) the pixels of an 8-bit Lab image that have the model's colour.
// `model` must be valid.
void ClassifyPixels(const cv::Mat& lab, const ColourModel& model, cv::Mat* mask);

// Mahalanobis distance of an 8-bit Lab colour's chromaticity from the
// nearest pallet component, with the noise term at its lightness (as
// ClassifyPixels).
double ColourDistance(const ColourModel& model, const Eigen::Vector3d& lab);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_VISION_COLOUR_MODEL_H_
