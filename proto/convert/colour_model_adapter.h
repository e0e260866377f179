#ifndef PALLETDOCK_PROTO_CONVERT_COLOUR_MODEL_ADAPTER_H_
#define PALLETDOCK_PROTO_CONVERT_COLOUR_MODEL_ADAPTER_H_

#include <string>

#include "core/common/status.h"
#include "core/vision/colour_model.h"
#include "palletdock/v1/colour_model.pb.h"

namespace palletdock {

// Counts are checked first ("pallet[0].mean: expected 2 numbers, got 3"),
// then ColourModel::Validate, whose errors name the field too.
StatusOr<ColourModel> ColourModelFromProto(const v1::ColourModel& proto);

// Every field set, so that a written file shows the whole decision.
v1::ColourModel ColourModelToProto(const ColourModel& model, const std::string& note = "");

// Reads a colour model JSON file; errors are prefixed with the path.
StatusOr<ColourModel> ReadColourModelFile(const std::string& path);

// The model as JSON, pretty-printed over several lines for people.
std::string ColourModelToJson(const ColourModel& model, const std::string& note = "");

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_COLOUR_MODEL_ADAPTER_H_
