#include "proto/convert/request_files.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <utility>

#include "core/geometry/angle.h"
#include "core/model/builtin_models.h"
#include "palletdock/v1/localize.pb.h"
#include "palletdock/v1/sim.pb.h"
#include "proto/convert/json_io.h"
#include "proto/convert/localize_adapter.h"
#include "proto/convert/model_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "proto/convert/ros_message_request.h"

namespace palletdock {

namespace {

// Farther than this, a range_max is not metres (1 km).
constexpr double kMaxPlausibleRange = 1000.0;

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
    // range_max in millimetres too: then the ranges all fit, and nothing
    // but this says why no point lies near the prior. No scanner a truck
    // carries reaches a kilometre.
    if (scan.range_max > kMaxPlausibleRange) {
      warnings.push_back("scans[" + std::to_string(i) +
                         "].range_max: " + Format("%g", scan.range_max) +
                         " m, farther than any LIDAR reaches: the scan looks like millimetres "
                         "(ranges, range_min and range_max are metres: divide them by 1000)");
      break;
    }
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

StatusOr<LocalizeFile> ReadLocalizeRequestFile(const std::string& path,
                                               const LocalizeFileOptions& options) {
  v1::LocalizeRequest proto;
  StatusOr<std::string> text = ReadTextFile(path, kMaxJsonFileBytes);
  if (!text.ok()) return text.status().WithContext(path);
  std::vector<std::string> notes;
  std::string ros_kind;  // what the file is when it was read as a ROS message
  // An error in a file read as a ROS message says how it was read, since its
  // field paths (scans[0]...) are the request's, not the file's.
  auto in_file = [&](const Status& s) {
    return ros_kind.empty() ? s.WithContext(path)
                            : Status(s.code(), s.message() + " (the file is " + ros_kind + ")")
                                  .WithContext(path);
  };
  if (Status s = JsonToMessage(*text, &proto); !s.ok()) {
    // A ROS message saved as it came (docs/formats.md, "Scans straight from
    // ROS") is read as the request it stands for.
    const std::optional<RosRequestText> ros = RequestFromRosMessage(*text);
    if (!ros) {
      const std::string yaml = YamlHint(*text);
      return (yaml.empty() ? s : Status::InvalidArgument(s.message() + "; " + yaml))
          .WithContext(path);
    }
    proto.Clear();
    ros_kind = ros->kind;
    if (Status r = JsonToMessage(ros->json, &proto); !r.ok()) return in_file(r);
    notes.push_back(ros->note);
  }
  if (proto.scans_size() > kMaxScansPerRequest)
    return Status::InvalidArgument("scans: " + std::to_string(proto.scans_size()) +
                                   " scans, more than the limit of " +
                                   std::to_string(kMaxScansPerRequest))
        .WithContext(path);
  StatusOr<LocalizeRequest> translated = RequestFromProto(proto);
  if (!translated.ok()) return in_file(translated.status());
  // The request's one check: what localizes it does not check it again.
  StatusOr<ValidatedLocalizeRequest> request =
      ValidatedLocalizeRequest::Check(std::move(translated).value());
  if (!request.ok()) return in_file(request.status());

  if (proto.has_model() && proto.model().empty())
    return Status::InvalidArgument("model: empty (leave it out for the default '" +
                                   std::string(kDefaultModelName) + "')")
        .WithContext(path);
  std::string model_name = proto.has_model() ? proto.model() : kDefaultModelName;
  // A relative model path is taken relative to the request file, so a
  // directory of requests and models reads the same from anywhere.
  const std::string directory = std::filesystem::path(path).parent_path().string();
  const bool site_model =
      !options.model_given && options.site_models && IsUnknownModelName(model_name, directory);
  StatusOr<PalletModel> model = options.model_given || site_model
                                    ? BuiltinModel(kDefaultModelName)
                                    : ResolveModel(model_name, directory);
  if (!model.ok()) {
    Status s = model.status();
    if (IsUnknownModelName(model_name, directory))
      s = Status(s.code(),
                 s.message() +
                     "; a server's site model is known only when the request goes to that server "
                     "(palletctl localize --server)");
    return s.WithContext("model").WithContext(path);
  }
  std::vector<std::string> warnings = UnitWarnings(**request);
  warnings.insert(warnings.begin(), notes.begin(), notes.end());
  return LocalizeFile{std::move(request).value(), std::move(model).value(), std::move(model_name),
                      site_model, std::move(warnings)};
}

std::string LocalizeRequestToJson(const LocalizeRequest& request, const std::string& model) {
  return MessageToJson(RequestToProto(request, model));
}

std::string LocalizeResultToJsonLine(const std::string& file, const LocalizeResult& result) {
  return MessageToJson(ResultToProto(file, result));
}

std::string SceneTruthToJson(const std::string& kind, uint64_t seed, const std::string& model,
                             const std::string& scanner, const std::vector<Pose2d>& pallets,
                             const std::optional<SceneExpectation>& expected) {
  v1::SceneTruth truth;
  truth.set_kind(kind);
  truth.set_seed(seed);
  truth.set_model(model);
  truth.set_scanner(scanner);
  for (const Pose2d& pose : pallets) *truth.add_pallets() = PoseToProto(pose);
  if (expected) {
    truth.set_verdict(std::string(LocalizeVerdictName(expected->verdict)));
    if (expected->entry_face && expected->entry_pose) {
      truth.set_entry_face(std::string(EntryFaceName(*expected->entry_face)));
      *truth.mutable_entry_pose() = PoseToProto(*expected->entry_pose);
    }
  }
  const std::string poses =
      "pallets: model-frame poses (origin at the short front face's centre, x into the pallet) "
      "in the LIDAR frame, the first the scene's subject";
  const LocalizeVerdict verdict = expected            ? expected->verdict
                                  : pallets.empty()   ? LocalizeVerdict::kNothingFound
                                  : kind == "side-on" ? LocalizeVerdict::kNoEntryInView
                                  : kind == "blocked" ? LocalizeVerdict::kBlocked
                                                      : LocalizeVerdict::kPickable;
  switch (verdict) {
    case LocalizeVerdict::kNothingFound:
      truth.set_note("no pallet in this scene: any accepted pallet is a false positive");
      break;
    case LocalizeVerdict::kNoEntryInView:
      truth.set_note(poses +
                     "; it is seen where none of its entry faces is in view, so any accepted "
                     "pallet is a false positive");
      break;
    case LocalizeVerdict::kBlocked:
      truth.set_note(poses +
                     "; something stands in its approach corridor, so it is blocked and any "
                     "accepted pallet is a false positive; entry_pose: the pose of its entry face");
      break;
    case LocalizeVerdict::kPickable:
      truth.set_note(poses +
                     "; entry_pose: the pose a localizer must report pickable, the centre of "
                     "entry_face, x into the pallet");
      break;
  }
  return MessageToJson(truth);
}

}  // namespace palletdock
