#include "proto/convert/path_adapter.h"

#include <cmath>
#include <vector>

#include "proto/convert/json_io.h"

namespace palletdock {

v1::Posture PostureToProto(const Posture& posture) {
  v1::Posture p;
  p.set_x(posture.x);
  p.set_y(posture.y);
  p.set_theta(posture.theta);
  p.set_kappa(posture.kappa);
  return p;
}

StatusOr<Posture> PostureFromProto(const v1::Posture& posture) {
  if (!posture.has_x()) return Status::InvalidArgument("x: missing");
  if (!posture.has_y()) return Status::InvalidArgument("y: missing");
  if (!posture.has_theta()) return Status::InvalidArgument("theta: missing");
  if (!posture.has_kappa()) return Status::InvalidArgument("kappa: missing");
  return Posture{posture.x(), posture.y(), posture.theta(), posture.kappa()};
}

v1::Path PathToProto(const Path& path, const Posture& goal, double sample_step,
                     const VelocityProfile* profile) {
  v1::Path out;
  Posture start = path.start();
  if (!path.empty()) start.kappa = path.segments().front().a;
  *out.mutable_start() = PostureToProto(start);
  *out.mutable_goal() = PostureToProto(goal);
  for (const CurvatureSegment& segment : path.segments()) {
    v1::PathSegment* s = out.add_segments();
    for (double k : {segment.a, segment.b, segment.c, segment.d}) s->add_kappa(k);
    s->set_length(segment.length);
  }
  for (const PathSample& sample : path.Sample(sample_step)) {
    v1::PathSample* s = out.add_samples();
    s->set_s(sample.s);
    s->set_x(sample.posture.x);
    s->set_y(sample.posture.y);
    s->set_theta(sample.posture.theta);
    s->set_kappa(sample.posture.kappa);
    if (profile) s->set_speed(profile->SpeedAt(sample.s));
  }
  if (profile) out.set_duration(profile->Duration());
  return out;
}

StatusOr<Path> PathFromProto(const v1::Path& path) {
  if (!path.has_start()) return Status::InvalidArgument("start: missing");
  StatusOr<Posture> start = PostureFromProto(path.start());
  if (!start.ok()) return start.status().WithContext("start");
  std::vector<CurvatureSegment> segments;
  for (int i = 0; i < path.segments_size(); ++i) {
    const v1::PathSegment& s = path.segments(i);
    const std::string field = "segments[" + std::to_string(i) + "]";
    if (s.kappa_size() != 4)
      return Status::InvalidArgument(field + ".kappa: expected 4 coefficients, got " +
                                     std::to_string(s.kappa_size()));
    if (!s.has_length()) return Status::InvalidArgument(field + ".length: missing");
    if (!(std::isfinite(s.length()) && s.length() > 0.0))
      return Status::InvalidArgument(field + ".length: must be a positive number");
    const CurvatureSegment segment{s.kappa(0), s.kappa(1), s.kappa(2), s.kappa(3), s.length()};
    if (!segment.IsFinite()) return Status::InvalidArgument(field + ".kappa: not finite");
    segments.push_back(segment);
  }
  return Path(*start, std::move(segments));
}

std::string PathToJson(const v1::Path& path) { return MessageToJson(path); }

}  // namespace palletdock
