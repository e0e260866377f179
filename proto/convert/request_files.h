#ifndef PALLETDOCK_PROTO_CONVERT_REQUEST_FILES_H_
#define PALLETDOCK_PROTO_CONVERT_REQUEST_FILES_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/pose2d.h"
#include "core/localize/localize_verdict.h"
#include "core/localize/localizer.h"
#include "core/model/entry_face.h"
#include "core/model/pallet_model.h"

namespace palletdock {

// A localize request file of docs/formats.md, read and validated.
struct LocalizeFile {
  ValidatedLocalizeRequest request;  // checked: localized without a second check
  PalletModel model;
  std::string model_name;  // as the file gave it (built-in name or path), default "euro"
  // model_name is left to a server to resolve (one of its site models, see
  // LocalizeFileOptions): `model` is not it (it holds the default model).
  bool site_model = false;
  // Likely mistakes in a valid file, for people ("scans[0].ranges: ... would
  // fit as millimetres"); see UnitWarnings.
  std::vector<std::string> warnings;
};

// Values that are valid but look like a unit mistake, each naming the field:
// ranges that mostly lie beyond range_max but would fit in millimetres, and
// prior or search angles of more than 2 pi (degrees for radians).
std::vector<std::string> UnitWarnings(const LocalizeRequest& request);

// Requests with more scans than this are refused: a standing truck averages a
// handful, and it bounds the work one file can cause.
inline constexpr int kMaxScansPerRequest = 100;

// How ReadLocalizeRequestFile takes the file's "model".
struct LocalizeFileOptions {
  // The caller uses a model of its own instead (palletctl localize --model):
  // the file's is not read.
  bool model_given = false;
  // The request goes to a server: a plain name that is neither built in nor
  // a file (IsUnknownModelName) is sent by name, for the server's site models
  // (palletdockd --model-file), instead of being an error here.
  bool site_models = false;
};

// Reads and validates a request JSON file (docs/formats.md); errors name the file and the field.
StatusOr<LocalizeFile> ReadLocalizeRequestFile(const std::string& path,
                                               const LocalizeFileOptions& options = {});

// Serialises a request for a file (scans, prior, search, model name or path).
std::string LocalizeRequestToJson(const LocalizeRequest& request, const std::string& model);

// One JSON line of docs/formats.md's localize result.
std::string LocalizeResultToJsonLine(const std::string& file, const LocalizeResult& result);

// What a simulated scene's truth says a localizer should report
// (docs/formats.md "Simulated scenes and truth files").
struct SceneExpectation {
  LocalizeVerdict verdict = LocalizeVerdict::kPickable;
  std::optional<EntryFace> entry_face;  // with entry_pose, or neither
  std::optional<Pose2d> entry_pose;
};

// Writes the truth file of a simulated scene; without `expected` the file
// has no verdict, entry_face nor entry_pose.
std::string SceneTruthToJson(const std::string& kind, uint64_t seed, const std::string& model,
                             const std::string& scanner, const std::vector<Pose2d>& pallets,
                             const std::optional<SceneExpectation>& expected = std::nullopt);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_REQUEST_FILES_H_
