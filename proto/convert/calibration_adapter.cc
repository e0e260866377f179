#include "proto/convert/calibration_adapter.h"

#include "proto/convert/json_io.h"

namespace palletdock {
namespace {

// The fixed-length lists of numbers each have their count
// (extrinsic_covariance only when given).
Status CheckCounts(const v1::CameraCalibration& proto) {
  struct Expected {
    int size;
    int count;
    const char* name;
  };
  const int covariance = proto.extrinsic_covariance_size();
  const Expected lists[] = {{proto.camera_matrix_size(), 9, "camera_matrix"},
                            {proto.rotation_size(), 9, "rotation"},
                            {proto.translation_size(), 3, "translation"},
                            {covariance == 0 ? 36 : covariance, 36, "extrinsic_covariance"}};
  for (const Expected& list : lists) {
    if (list.size != list.count)
      return Status::InvalidArgument(std::string(list.name) + ": expected " +
                                     std::to_string(list.count) + " numbers, got " +
                                     std::to_string(list.size));
  }
  return Status::Ok();
}

}  // namespace

StatusOr<CameraCalibration> CalibrationFromProto(const v1::CameraCalibration& proto) {
  if (!proto.has_image_width()) return Status::InvalidArgument("image_width: missing");
  if (!proto.has_image_height()) return Status::InvalidArgument("image_height: missing");
  if (Status counts = CheckCounts(proto); !counts.ok()) return counts;
  CameraCalibration c;
  c.image_width = proto.image_width();
  c.image_height = proto.image_height();
  for (int i = 0; i < 9; ++i) {
    c.camera_matrix(i / 3, i % 3) = proto.camera_matrix(i);
    c.rotation(i / 3, i % 3) = proto.rotation(i);
  }
  for (int i = 0; i < 3; ++i) c.translation[i] = proto.translation(i);
  c.dist_coeffs.assign(proto.dist_coeffs().begin(), proto.dist_coeffs().end());
  if (proto.has_reprojection_rms()) c.reprojection_rms = proto.reprojection_rms();
  if (proto.has_extrinsic_rms()) c.extrinsic_rms = proto.extrinsic_rms();
  if (proto.extrinsic_covariance_size() == 36) {
    Eigen::Matrix<double, 6, 6> cov;
    for (int i = 0; i < 36; ++i) cov(i / 6, i % 6) = proto.extrinsic_covariance(i);
    c.extrinsic_covariance = cov;
  }
  PALLETDOCK_RETURN_IF_ERROR(c.Validate());
  return c;
}

v1::CameraCalibration CalibrationToProto(const CameraCalibration& c) {
  v1::CameraCalibration proto;
  proto.set_image_width(c.image_width);
  proto.set_image_height(c.image_height);
  for (int i = 0; i < 9; ++i) proto.add_camera_matrix(c.camera_matrix(i / 3, i % 3));
  for (double d : c.dist_coeffs) proto.add_dist_coeffs(d);
  for (int i = 0; i < 9; ++i) proto.add_rotation(c.rotation(i / 3, i % 3));
  for (int i = 0; i < 3; ++i) proto.add_translation(c.translation[i]);
  if (c.reprojection_rms) proto.set_reprojection_rms(*c.reprojection_rms);
  if (c.extrinsic_rms) proto.set_extrinsic_rms(*c.extrinsic_rms);
  if (c.extrinsic_covariance) {
    for (int i = 0; i < 36; ++i)
      proto.add_extrinsic_covariance((*c.extrinsic_covariance)(i / 6, i % 6));
  }
  return proto;
}

StatusOr<CameraCalibration> ReadCalibrationFile(const std::string& path) {
  v1::CameraCalibration proto;
  PALLETDOCK_RETURN_IF_ERROR(ReadJsonFile(path, &proto));
  StatusOr<CameraCalibration> c = CalibrationFromProto(proto);
  if (!c.ok()) return c.status().WithContext(path);
  return c;
}

std::string CalibrationToJson(const CameraCalibration& calibration) {
  return MessageToJson(CalibrationToProto(calibration));
}

}  // namespace palletdock
