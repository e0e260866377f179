#include "proto/convert/localize_adapter.h"

#include "proto/convert/pose_adapter.h"
#include "proto/convert/scan_adapter.h"

namespace palletdock {
namespace {

// "scans[0]" and "angle_min: missing" give "scans[0].angle_min: missing".
Status InField(const std::string& parent, const Status& status) {
  return Status(status.code(), parent + "." + status.message());
}

v1::ApproachObstruction ObstructionToProto(const ApproachObstruction& obstruction) {
  v1::ApproachObstruction proto;
  proto.set_distance(obstruction.distance);
  proto.set_width(obstruction.width);
  proto.set_lateral(obstruction.lateral);
  return proto;
}

}  // namespace

v1::LocalizeVerdict VerdictToProto(LocalizeVerdict verdict) {
  switch (verdict) {
    case LocalizeVerdict::kNothingFound:
      return v1::LOCALIZE_VERDICT_NOTHING_FOUND;
    case LocalizeVerdict::kPickable:
      return v1::LOCALIZE_VERDICT_PICKABLE;
    case LocalizeVerdict::kBlocked:
      return v1::LOCALIZE_VERDICT_BLOCKED;
    case LocalizeVerdict::kNoEntryInView:
      return v1::LOCALIZE_VERDICT_NO_ENTRY_IN_VIEW;
  }
  return v1::LOCALIZE_VERDICT_UNSPECIFIED;
}

LocalizeVerdict VerdictFromProto(v1::LocalizeVerdict verdict) {
  switch (verdict) {
    case v1::LOCALIZE_VERDICT_PICKABLE:
      return LocalizeVerdict::kPickable;
    case v1::LOCALIZE_VERDICT_BLOCKED:
      return LocalizeVerdict::kBlocked;
    case v1::LOCALIZE_VERDICT_NO_ENTRY_IN_VIEW:
      return LocalizeVerdict::kNoEntryInView;
    default:
      return LocalizeVerdict::kNothingFound;
  }
}

// The proto enum numbers the core codes in their order (kNone as
// UNSPECIFIED); localize_adapter_test checks every name against its number.
v1::RejectionCode RejectionCodeToProto(RejectionCode code) {
  return static_cast<v1::RejectionCode>(static_cast<int>(code));
}

StatusOr<LocalizeRequest> RequestFromProto(const v1::LocalizeRequest& request) {
  LocalizeRequest out;
  for (int i = 0; i < request.scans_size(); ++i) {
    StatusOr<LaserScan> scan = ScanFromProto(request.scans(i));
    if (!scan.ok()) return InField("scans[" + std::to_string(i) + "]", scan.status());
    // Scans are fused beam by beam, so they must come from one scanner; ROS
    // messages say which.
    const v1::RosHeader& first = request.scans(0).header();
    const v1::RosHeader& header = request.scans(i).header();
    if (first.has_frame_id() && header.has_frame_id() && first.frame_id() != header.frame_id())
      return Status::InvalidArgument("scans[" + std::to_string(i) + "].header.frame_id: '" +
                                     header.frame_id() + "' differs from scans[0]'s '" +
                                     first.frame_id() +
                                     "' (the scans of one request come from one scanner)");
    out.scans.push_back(std::move(scan).value());
  }
  if (request.has_prior()) {
    StatusOr<Pose2d> prior = PoseFromProto(request.prior());
    if (!prior.ok()) return InField("prior", prior.status());
    out.prior = *prior;
  }
  if (request.has_search()) {
    if (!request.has_prior())
      return Status::InvalidArgument(
          "search: given without a prior (a search window is around the prior; without one the "
          "localizer detects over the whole scan)");
    if (request.search().has_radius()) out.search.radius = request.search().radius();
    if (request.search().has_angle()) out.search.angle = request.search().angle();
  }
  return out;
}

v1::LocalizeRequest RequestToProto(const LocalizeRequest& request, const std::string& model) {
  v1::LocalizeRequest proto;
  for (const LaserScan& scan : request.scans) *proto.add_scans() = ScanToProto(scan);
  if (request.prior) {
    *proto.mutable_prior() = PoseToProto(*request.prior);
    proto.mutable_search()->set_radius(request.search.radius);
    proto.mutable_search()->set_angle(request.search.angle);
  }
  proto.set_model(model);
  return proto;
}

v1::LocalizedPallet PalletToProto(const LocalizedPallet& pallet) {
  v1::LocalizedPallet proto;
  *proto.mutable_pose() = PoseToProto(pallet.pose);
  proto.set_entry_face(std::string(EntryFaceName(pallet.entry_face)));
  const Eigen::Matrix3d& covariance =
      pallet.monte_carlo_covariance ? *pallet.monte_carlo_covariance : pallet.covariance;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) proto.add_covariance(covariance(r, c));
  }
  proto.set_match_ratio(pallet.match_ratio);
  for (const double offset : pallet.deviation.row_offsets) proto.add_row_offsets(offset);
  proto.set_width_scale(pallet.deviation.width_scale);
  proto.set_block_scale(pallet.deviation.block_scale);
  for (const double dx : pallet.deviation.block_dx) proto.add_block_dx(dx);
  for (const double dy : pallet.deviation.block_dy) proto.add_block_dy(dy);
  for (const int block : pallet.blocks_matched) proto.add_blocks_matched(block);
  return proto;
}

v1::RejectedCandidate RejectedToProto(const RejectedCandidate& candidate) {
  v1::RejectedCandidate proto;
  *proto.mutable_pose() = PoseToProto(candidate.pose);
  proto.set_match_ratio(candidate.match_ratio);
  for (const int block : candidate.blocks_matched) proto.add_blocks_matched(block);
  for (const double offset : candidate.deviation.row_offsets) proto.add_row_offsets(offset);
  proto.set_width_scale(candidate.deviation.width_scale);
  proto.set_block_scale(candidate.deviation.block_scale);
  for (const double dx : candidate.deviation.block_dx) proto.add_block_dx(dx);
  for (const double dy : candidate.deviation.block_dy) proto.add_block_dy(dy);
  proto.set_reason(candidate.reason);
  proto.set_entry_face(std::string(EntryFaceName(candidate.entry_face)));
  proto.set_code(RejectionCodeToProto(candidate.code));
  if (candidate.obstruction)
    *proto.mutable_obstruction() = ObstructionToProto(*candidate.obstruction);
  return proto;
}

v1::LocalizeResult ResultToProto(const std::string& file, const LocalizeResult& result) {
  v1::LocalizeResult proto;
  proto.set_file(file);
  const bool accepted = result.accepted && !result.pallets.empty();
  proto.set_accepted(accepted);
  if (accepted) {
    const v1::LocalizedPallet best = PalletToProto(result.pallets.front());
    *proto.mutable_pose() = best.pose();
    *proto.mutable_covariance() = best.covariance();
    proto.set_match_ratio(best.match_ratio());
    proto.set_entry_face(best.entry_face());
    for (const LocalizedPallet& pallet : result.pallets)
      *proto.add_pallets() = PalletToProto(pallet);
  } else {
    proto.set_reason(result.reason.empty() ? "no pallet accepted" : result.reason);
    if (result.best_rejected)
      *proto.mutable_best_rejected() = RejectedToProto(*result.best_rejected);
  }
  const LocalizeVerdict verdict = accepted ? LocalizeVerdict::kPickable
                                  : result.verdict == LocalizeVerdict::kPickable
                                      ? LocalizeVerdict::kNothingFound
                                      : result.verdict;
  proto.set_verdict(std::string(LocalizeVerdictName(verdict)));
  proto.set_verdict_code(VerdictToProto(verdict));
  proto.set_elapsed_ms(result.diagnostics.elapsed_seconds * 1e3);
  proto.set_points_removed_by_filter(result.diagnostics.points_removed_by_filter);
  proto.set_vision(FilterUseName(result.diagnostics.filter_use));
  proto.set_vision_fallback_reason(result.diagnostics.filter_fallback_reason);
  return proto;
}

}  // namespace palletdock
