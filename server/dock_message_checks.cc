#include "server/dock_message_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <tuple>
#include <utility>

#include "proto/convert/encoded_image_size.h"
#include "proto/convert/image_decoding.h"
#include "proto/convert/path_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "proto/convert/scan_adapter.h"
#include "server/request_limits.h"

namespace palletdock::server {
namespace {

// Images kept per session for matching to scans: a few camera frames
// cover the time between two localizations' scans at any camera rate.
constexpr size_t kImagesKept = 4;

// Odometry postures and the LIDAR's mounting in bounds a real truck keeps:
// finite but huge values (x = 1e62) are no posture and would go on into the
// controller, the logs and the fleet page.
constexpr double kMaxOdometryCoordinate = 1e6;  // m: 1000 km from the odometry origin
constexpr double kMaxOdometryHeading = 1e4;     // rad: an unwrapped heading of ~1600 turns
constexpr double kMaxCurvature = 1e3;           // 1/m: a 1 mm turning radius

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", v);
  return text;
}

Status CheckOdometryPosture(const Posture& p) {
  for (const auto& [value, bound, field, unit] :
       {std::tuple{p.x, kMaxOdometryCoordinate, "odometry.posture.x", "m"},
        std::tuple{p.y, kMaxOdometryCoordinate, "odometry.posture.y", "m"},
        std::tuple{p.theta, kMaxOdometryHeading, "odometry.posture.theta", "rad"},
        std::tuple{p.kappa, kMaxCurvature, "odometry.posture.kappa", "1/m"}})
    if (Status s = CheckBound(value, bound, field, unit); !s.ok()) return s;
  return Status::Ok();
}

}  // namespace

int64_t DecodedImageBytes(const CameraCalibration& calibration) {
  return static_cast<int64_t>(calibration.image_width) * calibration.image_height * 3;
}

Status CheckBound(double value, double bound, const std::string& field, const char* unit) {
  if (std::abs(value) <= bound) return Status::Ok();
  return Status::InvalidArgument(field + ": " + Number(value) + " is outside [-" + Number(bound) +
                                 ", " + Number(bound) + "] " + unit);
}

size_t ImagesKept(const CameraCalibration& calibration, const RequestLimits& limits) {
  const int64_t image_bytes = DecodedImageBytes(calibration);
  const int64_t fit = image_bytes > 0 ? limits.max_session_image_bytes / image_bytes : 1;
  return static_cast<size_t>(std::clamp<int64_t>(fit, 1, kImagesKept));
}

StatusOr<StampedImage> PrepareDockImage(const v1::DockImage& image,
                                        const std::optional<CameraCalibration>& calibration,
                                        const RequestLimits& limits, ImageMemoryBudget* budget) {
  if (!calibration)
    return Status::InvalidArgument(
        "image: the stream's start message gave no calibration (start.calibration)");
  if (!image.has_stamp() || !std::isfinite(image.stamp()))
    return Status::InvalidArgument("image.stamp: missing");
  const std::string& data = image.image().data();
  if (data.size() > static_cast<size_t>(limits.max_stream_image_bytes))
    return Status::InvalidArgument(
        "image.image.data: " + std::to_string(data.size()) + " bytes, more than the limit of " +
        std::to_string(limits.max_stream_image_bytes) + " (limits.max_stream_image_bytes)");
  auto wrong_size = [&](int64_t width, int64_t height) {
    return Status::InvalidArgument(
        "image.image: " + std::to_string(width) + " x " + std::to_string(height) +
        " pixels, but start.calibration is for " + std::to_string(calibration->image_width) +
        " x " + std::to_string(calibration->image_height));
  };
  // The size the message states, before anything is decoded.
  if (image.image().encoding().empty() && !data.empty()) {
    StatusOr<ImageSize> stated = EncodedImageSize(data);
    if (!stated.ok()) return stated.status().WithPrefix("image.image.data: ");
    if (stated->width != calibration->image_width || stated->height != calibration->image_height)
      return wrong_size(stated->width, stated->height);
  } else if (!image.image().encoding().empty() &&
             (image.image().width() != calibration->image_width ||
              image.image().height() != calibration->image_height)) {
    return wrong_size(image.image().width(), image.image().height());
  }
  std::shared_ptr<ImageMemoryBudget::Reservation> reservation;
  if (budget != nullptr) {
    reservation = budget->TryReserve(DecodedImageBytes(*calibration));
    if (!reservation) return StampedImage{image.stamp(), nullptr};
  }
  StatusOr<cv::Mat> bgr = DecodeImage(image.image(), ImageLimitsOf(limits));
  if (!bgr.ok()) return bgr.status().WithPrefix("image.");
  if (bgr->cols != calibration->image_width || bgr->rows != calibration->image_height)
    return wrong_size(bgr->cols, bgr->rows);
  StampedImage stamped;
  stamped.stamp = image.stamp();
  // The reservation lasts as long as the pixels, wherever they are held.
  stamped.bgr = std::shared_ptr<const cv::Mat>(new cv::Mat(std::move(bgr).value()),
                                               [reservation](const cv::Mat* mat) mutable {
                                                 delete mat;
                                                 reservation.reset();
                                               });
  return stamped;
}

StatusOr<Posture> PrepareOdometry(const v1::Odometry& odometry) {
  if (!odometry.has_stamp() || !std::isfinite(odometry.stamp()))
    return Status::InvalidArgument("odometry.stamp: missing");
  StatusOr<Posture> posture = PostureFromProto(odometry.posture());
  if (!posture.ok()) return posture.status().WithPrefix("odometry.posture.");
  if (!posture->IsFinite()) return Status::InvalidArgument("odometry.posture.x: not finite");
  if (Status s = CheckOdometryPosture(*posture); !s.ok()) return s;
  if (odometry.has_command_delay() &&
      !(std::isfinite(odometry.command_delay()) && odometry.command_delay() >= 0.0 &&
        odometry.command_delay() <= 1.0))
    return Status::InvalidArgument("odometry.command_delay: must be in [0, 1] seconds");
  return posture;
}

StatusOr<LaserScan> PrepareDockScan(const v1::LaserScan& scan, const RequestLimits& limits) {
  PALLETDOCK_RETURN_IF_ERROR(CheckBeamLimits(scan, ScanLimitsOf(limits), "scan"));
  StatusOr<LaserScan> translated = ScanFromProto(scan);
  if (!translated.ok()) return translated.status().WithPrefix("scan.");
  if (Status s = ValidateScan(*translated); !s.ok()) return s.WithContext("scan");
  return translated;
}

}  // namespace palletdock::server
