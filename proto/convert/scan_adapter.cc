#include "proto/convert/scan_adapter.h"

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "core/geometry/angle.h"

namespace palletdock {
namespace {

std::string Format(const char* format, double value) {
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

// The header's stamp in seconds, nullopt when the header has none.
StatusOr<std::optional<double>> HeaderStamp(const v1::RosHeader& header) {
  if (!header.has_stamp()) return std::optional<double>();
  const v1::RosTime& time = header.stamp();
  if (time.has_sec() && time.has_secs())
    return Status::InvalidArgument("header.stamp: give sec (ROS 2) or secs (ROS 1), not both");
  if (time.has_nanosec() && time.has_nsecs())
    return Status::InvalidArgument("header.stamp: give nanosec (ROS 2) or nsecs (ROS 1), not both");
  const bool ros1 = time.has_secs() || time.has_nsecs();
  const char* sec_name = ros1 ? "secs" : "sec";
  const char* nano_name = ros1 ? "nsecs" : "nanosec";
  if (!(time.has_sec() || time.has_secs()))
    return Status::InvalidArgument(std::string("header.stamp.") + sec_name + ": missing");
  const long long sec = ros1 ? time.secs() : time.sec();
  const long long nano = ros1 ? time.nsecs() : time.nanosec();
  if (sec < 0)
    return Status::InvalidArgument(std::string("header.stamp.") + sec_name +
                                   ": must be >= 0 (got " + std::to_string(sec) + ")");
  if (nano < 0 || nano >= 1000000000)
    return Status::InvalidArgument(std::string("header.stamp.") + nano_name +
                                   ": must be in [0, 999999999] (got " + std::to_string(nano) +
                                   ")");
  return std::optional<double>(static_cast<double>(sec) + 1e-9 * static_cast<double>(nano));
}

// How far angle_max may be from angle_min + (n-1) angle_increment. One
// increment, because ROS drivers disagree on whether angle_max is the last
// beam's angle or one past it (pointcloud_to_laserscan sizes its ranges with
// ceil((max - min) / increment)); both give the same beam angles, which ROS
// always computes as angle_min + i angle_increment. Beyond that the ranges
// and the angles do not belong together (a truncated or merged scan, or
// degrees for radians). The absolute part covers float32 rounding: ROS
// carries these fields as float32.
constexpr double kAngleMaxSlackRad = 1e-5;

}  // namespace

StatusOr<LaserScan> ScanFromProto(const v1::LaserScan& scan) {
  if (!scan.has_angle_min()) return Status::InvalidArgument("angle_min: missing");
  if (!scan.has_angle_increment()) return Status::InvalidArgument("angle_increment: missing");
  if (!scan.has_range_min()) return Status::InvalidArgument("range_min: missing");
  if (!scan.has_range_max()) return Status::InvalidArgument("range_max: missing");
  // Core's check gives the range only; beyond 2 pi the angle is most often
  // in degrees, as angle_max's check below says too.
  if (std::isfinite(scan.angle_min()) && std::abs(scan.angle_min()) > 2.0 * kPi)
    return Status::InvalidArgument("angle_min: " + Format("%.7g", scan.angle_min()) +
                                   " is not an angle in [-2 pi, 2 pi] rad (degrees? " +
                                   Format("%.7g", scan.angle_min()) + " deg is " +
                                   Format("%.7g", DegToRad(scan.angle_min())) + " rad)");
  LaserScan out;
  out.angle_min = scan.angle_min();
  out.angle_increment = scan.angle_increment();
  out.range_min = scan.range_min();
  out.range_max = scan.range_max();
  out.ranges.assign(scan.ranges().begin(), scan.ranges().end());
  out.intensities.assign(scan.intensities().begin(), scan.intensities().end());
  if (scan.has_stamp()) out.stamp = scan.stamp();

  if (scan.has_angle_max() && !scan.ranges().empty() && std::isfinite(out.angle_min) &&
      std::isfinite(out.angle_increment)) {
    const double last_beam =
        out.angle_min + static_cast<double>(scan.ranges_size() - 1) * out.angle_increment;
    const double tolerance = std::abs(out.angle_increment) + kAngleMaxSlackRad;
    if (!std::isfinite(scan.angle_max()) || std::abs(scan.angle_max() - last_beam) > tolerance)
      return Status::InvalidArgument(
          "angle_max: " + Format("%.7g", scan.angle_max()) + " rad, but angle_min + (n-1) * " +
          "angle_increment = " + Format("%.7g", last_beam) +
          " rad for the n = " + std::to_string(scan.ranges_size()) +
          " ranges given (more than one increment apart): the ranges do not fit the angles "
          "(a truncated or merged scan, or angles in degrees?)");
  }
  if (scan.has_time_increment() && !std::isfinite(scan.time_increment()))
    return Status::InvalidArgument("time_increment: must be finite (seconds)");
  if (scan.has_scan_time() && !(std::isfinite(scan.scan_time()) && scan.scan_time() >= 0.0))
    return Status::InvalidArgument("scan_time: must be finite and >= 0 (seconds)");
  if (scan.has_header()) {
    StatusOr<std::optional<double>> stamp = HeaderStamp(scan.header());
    if (!stamp.ok()) return stamp.status();
    if (stamp->has_value()) {
      // 1 us: both are the same instant written two ways; a double of a
      // present-day Unix time resolves about 0.2 us.
      if (out.stamp && !(std::abs(*out.stamp - **stamp) <= 1e-6))
        return Status::InvalidArgument("stamp: " + Format("%.6f", *out.stamp) +
                                       " s differs from header.stamp (" + Format("%.6f", **stamp) +
                                       " s); give one of them");
      out.stamp = **stamp;
    }
  }
  return out;
}

v1::LaserScan ScanToProto(const LaserScan& scan) {
  v1::LaserScan proto;
  proto.set_angle_min(scan.angle_min);
  proto.set_angle_increment(scan.angle_increment);
  proto.set_range_min(scan.range_min);
  proto.set_range_max(scan.range_max);
  proto.mutable_ranges()->Add(scan.ranges.begin(), scan.ranges.end());
  proto.mutable_intensities()->Add(scan.intensities.begin(), scan.intensities.end());
  if (scan.stamp) proto.set_stamp(*scan.stamp);
  return proto;
}

}  // namespace palletdock
