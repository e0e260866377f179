#include "core/vision/colour_model.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/common/option_checks.h"

namespace palletdock {
namespace {

constexpr int kMinSamplePixels = 50;
// The covariance is floored so that a model learned from very uniform
// samples still accepts sensor noise and texture.
constexpr double kMinChromaVariance = 1e-4;
// Clusters with a smaller share of their class's samples are noise (a few
// mixed pixels at a mask's edge), not an appearance.
constexpr double kMinComponentShare = 0.02;
// Chromaticities are bounded (|a*|, |b*| <= 128 over L* + 16 >= 16); a mean
// outside this is no colour and a variance beyond it no decision.
constexpr double kMaxChroma = 10.0;

double Lightness(const cv::Vec3b& lab) { return lab[0] * (100.0 / 255.0); }

Status CheckComponent(const ColourComponent& c, const std::string& field) {
  if (!(std::isfinite(c.weight) && c.weight > 0.0 && c.weight <= 1e6))
    return Status::InvalidArgument(field + ".weight: must be positive and finite");
  if (!c.mean.allFinite() || c.mean.cwiseAbs().maxCoeff() > kMaxChroma)
    return Status::InvalidArgument(field + ".mean: must be finite chromaticities in [-10, 10]");
  const Eigen::Matrix2d& s = c.covariance;
  if (!s.allFinite()) return Status::InvalidArgument(field + ".covariance: must be finite");
  if (std::abs(s(0, 1) - s(1, 0)) > 1e-9 * std::max(1.0, s.cwiseAbs().maxCoeff()))
    return Status::InvalidArgument(field + ".covariance: must be symmetric");
  // Positive definite with a condition the decision can invert: a singular
  // covariance (all samples one colour, or on a line) would accept nothing
  // or everything along its null direction.
  const Eigen::Vector2d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(s).eigenvalues();
  if (!(eig.minCoeff() > 1e-12) || eig.maxCoeff() / eig.minCoeff() > 1e10)
    return Status::InvalidArgument(field +
                                   ".covariance: singular (must be positive definite, eigenvalues "
                                   "above 1e-12 and a condition number below 1e10)");
  if (eig.maxCoeff() > kMaxChroma * kMaxChroma)
    return Status::InvalidArgument(field + ".covariance: variance larger than any chromaticity");
  return Status::Ok();
}

Status CheckClass(const std::vector<ColourComponent>& components, const std::string& name) {
  if (components.size() > 64) return Status::InvalidArgument(name + ": more than 64 components");
  for (size_t i = 0; i < components.size(); ++i) {
    PALLETDOCK_RETURN_IF_ERROR(CheckComponent(components[i], name + "[" + std::to_string(i) + "]"));
  }
  return Status::Ok();
}

// The precomputed decision of one component at one 8-bit lightness: the
// information matrix's terms and the log density's constant.
struct QuadraticTerms {
  double qa, qb, qc, constant;
};

// For each lightness 0..255 and each component: its terms. `total_weight`
// normalises the weights within the class.
std::vector<QuadraticTerms> TermsFor(const std::vector<ColourComponent>& components,
                                     double chroma_noise) {
  double total_weight = 0.0;
  for (const ColourComponent& c : components) total_weight += c.weight;
  std::vector<QuadraticTerms> terms(256 * components.size());
  for (int l = 0; l < 256; ++l) {
    const double noise = chroma_noise / (l * (100.0 / 255.0) + 16.0);
    for (size_t k = 0; k < components.size(); ++k) {
      const Eigen::Matrix2d s =
          components[k].covariance + noise * noise * Eigen::Matrix2d::Identity();
      const Eigen::Matrix2d info = s.inverse();
      terms[l * components.size() + k] = {
          info(0, 0), 2.0 * info(0, 1), info(1, 1),
          std::log(components[k].weight / total_weight) - 0.5 * std::log(s.determinant())};
    }
  }
  return terms;
}

}  // namespace

Status ColourModel::Validate() const {
  if (pallet.empty()) return Status::InvalidArgument("pallet: needs at least one component");
  PALLETDOCK_RETURN_IF_ERROR(CheckClass(pallet, "pallet"));
  PALLETDOCK_RETURN_IF_ERROR(CheckClass(background, "background"));
  if (!(std::isfinite(gate) && gate > 0.0 && gate <= 100.0))
    return Status::InvalidArgument("gate: must be in (0, 100]");
  if (!(std::isfinite(min_log_ratio) && std::abs(min_log_ratio) <= 100.0))
    return Status::InvalidArgument("min_log_ratio: must be in [-100, 100]");
  if (!(std::isfinite(min_lightness) && min_lightness >= 0.0 && min_lightness < 100.0))
    return Status::InvalidArgument("min_lightness: must be in [0, 100)");
  if (!(std::isfinite(chroma_noise) && chroma_noise >= 0.0 && chroma_noise <= 100.0))
    return Status::InvalidArgument("chroma_noise: must be in [0, 100]");
  return Status::Ok();
}

ColourModel DefaultPalletColourModel() {
  ColourModel model;
  ColourComponent wood;
  wood.name = "simulated wood";
  wood.mean = Eigen::Vector2d(0.1331, 0.4122);
  wood.covariance << 0.000962, 0.000106, 0.000106, 0.001757;
  model.pallet.push_back(wood);
  return model;
}

Eigen::Vector2d Chromaticity(const cv::Vec3b& lab) {
  const double scale = 1.0 / (Lightness(lab) + 16.0);
  return {(lab[1] - 128.0) * scale, (lab[2] - 128.0) * scale};
}

cv::Scalar GreyWorldGains(const cv::Mat& bgr, int stride) {
  double sum[3] = {0.0, 0.0, 0.0};
  for (int v = 0; v < bgr.rows; v += stride) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(v);
    for (int u = 0; u < bgr.cols; u += stride) {
      for (int c = 0; c < 3; ++c) sum[c] += row[u][c];
    }
  }
  const double grey = (sum[0] + sum[1] + sum[2]) / 3.0;
  cv::Scalar gains(1.0, 1.0, 1.0);
  for (int c = 0; c < 3; ++c) gains[c] = sum[c] > 0.0 ? grey / sum[c] : 1.0;
  return gains;
}

cv::Mat BalancedLab(const cv::Mat& bgr, const cv::Scalar& gains) {
  cv::Mat balanced, lab;
  cv::multiply(bgr, gains, balanced);
  cv::cvtColor(balanced, lab, cv::COLOR_BGR2Lab);
  return lab;
}

bool ColourLearningOptions::IsValid(std::string* error) const {
  if (pallet_components < 1 || pallet_components > 16)
    return OptionError(error, "pallet_components: must be in [1, 16]");
  if (background_components < 0 || background_components > 32)
    return OptionError(error, "background_components: must be in [0, 32]");
  if (!(std::isfinite(gate) && gate > 0.0 && gate <= 100.0))
    return OptionError(error, "gate: must be in (0, 100]");
  if (!(std::isfinite(min_log_ratio) && std::abs(min_log_ratio) <= 100.0))
    return OptionError(error, "min_log_ratio: must be in [-100, 100]");
  if (max_samples_per_class < 1000)
    return OptionError(error, "max_samples_per_class: must be >= 1000");
  return true;
}

namespace {

// Mean and covariance of each k-means cluster of `samples` (at most `k`),
// clusters below kMinComponentShare dropped.
std::vector<ColourComponent> FitMixture(const std::vector<Eigen::Vector2d>& samples, int k,
                                        std::uint64_t seed, const std::string& name) {
  k = std::max(1, std::min(k, static_cast<int>(samples.size()) / 20));
  std::vector<int> labels(samples.size(), 0);
  if (k > 1) {
    cv::Mat data(static_cast<int>(samples.size()), 2, CV_32F);
    for (size_t i = 0; i < samples.size(); ++i) {
      data.at<float>(static_cast<int>(i), 0) = static_cast<float>(samples[i].x());
      data.at<float>(static_cast<int>(i), 1) = static_cast<float>(samples[i].y());
    }
    // k-means draws its initial centres from the thread's OpenCV generator:
    // seeded here and restored after, so learning is reproducible and leaves
    // the caller's generator as it was.
    cv::RNG& rng = cv::theRNG();
    const std::uint64_t saved = rng.state;
    rng.state = seed ? seed : 1;
    cv::Mat cluster_labels, centres;
    cv::kmeans(data, k, cluster_labels,
               cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-6), 3,
               cv::KMEANS_PP_CENTERS, centres);
    rng.state = saved;
    for (size_t i = 0; i < samples.size(); ++i)
      labels[i] = cluster_labels.at<int>(static_cast<int>(i));
  }
  std::vector<ColourComponent> components;
  for (int c = 0; c < k; ++c) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    long n = 0;
    for (size_t i = 0; i < samples.size(); ++i) {
      if (labels[i] != c) continue;
      mean += samples[i];
      ++n;
    }
    if (n < 3 || n < kMinComponentShare * samples.size()) continue;
    mean /= static_cast<double>(n);
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (size_t i = 0; i < samples.size(); ++i) {
      if (labels[i] == c) cov += (samples[i] - mean) * (samples[i] - mean).transpose();
    }
    cov /= static_cast<double>(n - 1);
    cov += kMinChromaVariance * Eigen::Matrix2d::Identity();
    ColourComponent component;
    component.name = k > 1 ? name + " " + std::to_string(components.size() + 1) : name;
    component.weight = static_cast<double>(n) / samples.size();
    component.mean = mean;
    component.covariance = cov;
    components.push_back(component);
  }
  return components;
}

// Every `step`-th of `samples`, so that at most `limit` remain.
std::vector<Eigen::Vector2d> Subsample(std::vector<Eigen::Vector2d> samples, int limit) {
  if (static_cast<int>(samples.size()) <= limit) return samples;
  std::vector<Eigen::Vector2d> kept;
  const double step = static_cast<double>(samples.size()) / limit;
  for (int i = 0; i < limit; ++i) kept.push_back(samples[static_cast<size_t>(i * step)]);
  return kept;
}

}  // namespace

StatusOr<ColourModel> LearnColourModel(const std::vector<cv::Mat>& images,
                                       const std::vector<cv::Mat>& masks,
                                       const ColourLearningOptions& options) {
  if (std::string error; !options.IsValid(&error)) return Status::InvalidArgument(error);
  if (images.empty()) return Status::InvalidArgument("images: no samples given");
  if (images.size() != masks.size()) return Status::InvalidArgument("masks: must be one per image");
  const bool with_background = options.background_components > 0;
  const double min_lightness = ColourModel().min_lightness;
  std::vector<Eigen::Vector2d> pallet, background;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string name = "samples[" + std::to_string(i) + "]";
    if (images[i].empty() || images[i].type() != CV_8UC3)
      return Status::InvalidArgument(name + ".image: must be an 8-bit colour image");
    if (masks[i].type() != CV_8UC1 || masks[i].size() != images[i].size())
      return Status::InvalidArgument(name + ".mask: must be 8-bit, one channel, the image's size");
    const cv::Scalar gains =
        options.white_balance ? GreyWorldGains(images[i]) : cv::Scalar(1, 1, 1);
    const cv::Mat lab = BalancedLab(images[i], gains);
    // Pixels on a region's border mix with the other class.
    cv::Mat inner, outer;
    cv::erode((masks[i] != kMaskBackground) & (masks[i] != kMaskIgnore), inner, kernel);
    if (with_background) cv::erode(masks[i] == kMaskBackground, outer, kernel);
    for (int v = 0; v < lab.rows; ++v) {
      // Background is plentiful: every third pixel of every third row.
      const bool background_row = with_background && v % 3 == 0;
      for (int u = 0; u < lab.cols; ++u) {
        const bool is_pallet = inner.at<std::uint8_t>(v, u) != 0;
        const bool is_background = background_row && u % 3 == 0 && outer.at<std::uint8_t>(v, u);
        if (!is_pallet && !is_background) continue;
        const cv::Vec3b& p = lab.at<cv::Vec3b>(v, u);
        if (Lightness(p) < min_lightness) continue;
        (is_pallet ? pallet : background).push_back(Chromaticity(p));
      }
    }
  }
  if (static_cast<int>(pallet.size()) < kMinSamplePixels)
    return Status::InvalidArgument("masks: fewer than 50 usable pallet pixels in all samples");
  if (with_background && static_cast<int>(background.size()) < kMinSamplePixels)
    return Status::InvalidArgument("masks: fewer than 50 usable background pixels in all samples");
  ColourModel model;
  model.gate = options.gate;
  model.min_log_ratio = options.min_log_ratio;
  model.white_balance = options.white_balance;
  model.pallet = FitMixture(Subsample(std::move(pallet), options.max_samples_per_class),
                            options.pallet_components, options.seed, "pallet");
  if (with_background)
    model.background = FitMixture(Subsample(std::move(background), options.max_samples_per_class),
                                  options.background_components, options.seed + 1, "background");
  PALLETDOCK_RETURN_IF_ERROR(model.Validate());
  return model;
}

StatusOr<ColourModel> LearnColourModel(const std::vector<cv::Mat>& images,
                                       const std::vector<cv::Mat>& masks, bool white_balance,
                                       double gate) {
  ColourLearningOptions options;
  options.white_balance = white_balance;
  options.gate = gate;
  return LearnColourModel(images, masks, options);
}

double ColourDistance(const ColourModel& model, const Eigen::Vector3d& lab) {
  const double scale = 1.0 / (lab.x() * (100.0 / 255.0) + 16.0);
  const Eigen::Vector2d c((lab.y() - 128.0) * scale, (lab.z() - 128.0) * scale);
  const double noise = model.chroma_noise * scale;
  double best = std::numeric_limits<double>::infinity();
  for (const ColourComponent& k : model.pallet) {
    const Eigen::Vector2d d = c - k.mean;
    const Eigen::Matrix2d s = k.covariance + noise * noise * Eigen::Matrix2d::Identity();
    best = std::min(best, d.dot(s.inverse() * d));
  }
  return std::sqrt(best);
}

void ClassifyPixels(const cv::Mat& lab, const ColourModel& model, cv::Mat* mask) {
  mask->create(lab.size(), CV_8UC1);
  const double gate2 = model.gate * model.gate;
  const int min_l = static_cast<int>(std::ceil(model.min_lightness * 255.0 / 100.0));
  const size_t np = model.pallet.size(), nb = model.background.size();
  const std::vector<QuadraticTerms> pallet = TermsFor(model.pallet, model.chroma_noise);
  const std::vector<QuadraticTerms> background = TermsFor(model.background, model.chroma_noise);
  double scale[256];
  for (int l = 0; l < 256; ++l) scale[l] = 1.0 / (l * (100.0 / 255.0) + 16.0);
  for (int v = 0; v < lab.rows; ++v) {
    const cv::Vec3b* in = lab.ptr<cv::Vec3b>(v);
    std::uint8_t* out = mask->ptr<std::uint8_t>(v);
    for (int u = 0; u < lab.cols; ++u) {
      const int l = in[u][0];
      out[u] = 0;
      if (l < min_l) continue;
      const double a = (in[u][1] - 128.0) * scale[l], b = (in[u][2] - 128.0) * scale[l];
      // The gate first: most pixels are far from every pallet colour.
      bool within_gate = false;
      double best_pallet = -std::numeric_limits<double>::infinity();
      const QuadraticTerms* t = &pallet[l * np];
      for (size_t k = 0; k < np; ++k) {
        const double x = a - model.pallet[k].mean.x(), y = b - model.pallet[k].mean.y();
        const double q = t[k].qa * x * x + t[k].qb * x * y + t[k].qc * y * y;
        within_gate |= q <= gate2;
        best_pallet = std::max(best_pallet, t[k].constant - 0.5 * q);
      }
      if (!within_gate) continue;
      if (nb > 0) {
        double best_background = -std::numeric_limits<double>::infinity();
        const QuadraticTerms* s = &background[l * nb];
        for (size_t k = 0; k < nb; ++k) {
          const double x = a - model.background[k].mean.x(), y = b - model.background[k].mean.y();
          best_background =
              std::max(best_background,
                       s[k].constant - 0.5 * (s[k].qa * x * x + s[k].qb * x * y + s[k].qc * y * y));
        }
        if (best_pallet - best_background < model.min_log_ratio) continue;
      }
      out[u] = 255;
    }
  }
}

}  // namespace palletdock
