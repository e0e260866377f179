#include "proto/convert/request_files.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "core/geometry/angle.h"
#include "core/model/builtin_models.h"
#include "palletdock/v1/localize.pb.h"
#include "palletdock/v1/sim.pb.h"
#include "proto/convert/json_io.h"
#include "proto/convert/localize_adapter.h"
#include "proto/convert/model_adapter.h"
#include "proto/convert/pose_adapter.h"

namespace palletdock {

namespace {

std::string Format(const char* format, double a, double b = 0.0) {
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), format, a, b);
  return buffer;
}

}  // namespace

std::vector<std::string> UnitWarnings(const LocalizeRequest& request) {
  std::vector<std::string> warnings;
  for (size_t i = 0; i < request.scans.size(); ++i) {
    const LaserScan& scan = request.scans[i];
    int finite = 0, beyond = 0, fit_as_mm = 0;
    for (const double r : scan.ranges) {
      if (!std::isfinite(r)) continue;
      ++finite;
      if (r <= scan.range_max) continue;
      ++beyond;
      if (r / 1000.0 >= scan.range_min && r / 1000.0 <= scan.range_max) ++fit_as_mm;
    }
    // Most beams beyond range_max is what a scan in millimetres looks like;
    // a scanner in an empty hall reports range_max + something, not metres
    // times 1000, so only ranges that then fit count.
    if (finite > 0 && 2 * beyond > finite && 2 * fit_as_mm > beyond) {
      warnings.push_back("scans[" + std::to_string(i) + "].ranges: " + std::to_string(beyond) +
                         " of " + std::to_string(finite) + " ranges are beyond range_max (" +
                         Format("%g", scan.range_max) +
                         " m), so they are no-returns, but they would fit as millimetres: "
                         "ranges are metres (divide by 1000)");
      break;
    }
  }
  auto angle = [&](const char* field, double value) {
    if (std::abs(value) > 2.0 * kPi)
      warnings.push_back(std::string(field) + ": " + Format("%g", value) +
                         " is more than 2 pi, taken as radians; angles in request files are "
                         "radians (" +
                         Format("%g deg is %.4f rad", value, DegToRad(value)) + ")");
  };
  if (request.prior) angle("prior.theta", request.prior->theta);
  if (request.prior) angle("search.angle", request.search.angle);
  return warnings;
}

StatusOr<LocalizeFile> ReadLocalizeRequestFile(const std::string& path) {
  v1::LocalizeRequest proto;
  PALLETDOCK_RETURN_IF_ERROR(ReadJsonFile(path, &proto));
  if (proto.scans_size() > kMaxScansPerRequest)
    return Status::InvalidArgument("scans: " + std::to_string(proto.scans_size()) +
                                   " scans, more than the limit of " +
                                   std::to_string(kMaxScansPerRequest))
        .WithContext(path);
  StatusOr<LocalizeRequest> request = RequestFromProto(proto);
  if (!request.ok()) return request.status().WithContext(path);
  if (Status s = ValidateLocalizeRequest(*request); !s.ok()) return s.WithContext(path);

  if (proto.has_model() && proto.model().empty())
    return Status::InvalidArgument("model: empty (leave it out for the default '" +
                                   std::string(kDefaultModelName) + "')")
        .WithContext(path);
  std::string model_name = proto.has_model() ? proto.model() : kDefaultModelName;
  // A relative model path is taken relative to the request file, so a
  // directory of requests and models reads the same from anywhere.
  StatusOr<PalletModel> model =
      ResolveModel(model_name, std::filesystem::path(path).parent_path().string());
  if (!model.ok()) return model.status().WithContext("model").WithContext(path);
  std::vector<std::string> warnings = UnitWarnings(*request);
  return LocalizeFile{std::move(request).value(), std::move(model).value(), std::move(model_name),
                      std::move(warnings)};
}

std::string LocalizeRequestToJson(const LocalizeRequest& request, const std::string& model) {
  return MessageToJson(RequestToProto(request, model));
}

std::string LocalizeResultToJsonLine(const std::string& file, const LocalizeResult& result) {
  return MessageToJson(ResultToProto(file, result));
}

std::string SceneTruthToJson(const std::string& kind, uint64_t seed, const std::string& model,
                             const std::string& scanner, const std::vector<Pose2d>& pallets) {
  v1::SceneTruth truth;
  truth.set_kind(kind);
  truth.set_seed(seed);
  truth.set_model(model);
  truth.set_scanner(scanner);
  for (const Pose2d& pose : pallets) *truth.add_pallets() = PoseToProto(pose);
  if (pallets.empty()) {
    truth.set_note("no pallet in this scene: any accepted pallet is a false positive");
  } else if (kind == "side-on") {
    truth.set_note(
        "pallet-frame pose (origin at the front-face centre, x into the pallet) in the LIDAR "
        "frame of a pallet seen along its side: its front is edge-on, so any accepted pallet is "
        "a false positive");
  } else {
    truth.set_note(
        "pallet-frame poses (origin at the front-face centre, x into the pallet) in the LIDAR "
        "frame; the first is the target");
  }
  return MessageToJson(truth);
}

}  // namespace palletdock
