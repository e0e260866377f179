#ifndef PALLETDOCK_CLIENT_PALLETCTL_VISION_FLAGS_H_
#define PALLETDOCK_CLIENT_PALLETCTL_VISION_FLAGS_H_

#include <string>

#include "client/palletctl/command_line.h"
#include "core/common/status.h"
#include "core/localize/localizer.h"
#include "core/vision/colour_model.h"

namespace palletdock::palletctl {

// --colour-model FILE's entry in a command's flag table.
Flag ColourModelFlag();

// --colour-model FILE read and validated (errors name the file and field),
// or the shipped default model without the flag.
StatusOr<ColourModel> ColourModelFromFlags(const CommandLine& flags);

// The table's note on how vision took part ("vision applied, removed 12
// points", "vision fallback: ...").
std::string VisionNote(const LocalizeResult& result);

// "applied", "fallback", anything else: kOff (the server's answer).
FilterUse FilterUseFromName(const std::string& name);

}  // namespace palletdock::palletctl

#endif  // PALLETDOCK_CLIENT_PALLETCTL_VISION_FLAGS_H_
