#ifndef PALLETDOCK_SERVER_LOCALIZE_JOB_H_
#define PALLETDOCK_SERVER_LOCALIZE_JOB_H_

#include "core/common/status.h"
#include "palletdock/v1/palletdock_service.pb.h"
#include "proto/convert/localize_call.h"
#include "server/server_options.h"

namespace palletdock::server {

// The call checked and translated by LocalizeJobFromCall against the
// server's limits, localizer options, colour model and site models: the one
// check of a Localize call.
StatusOr<LocalizeJob> PrepareLocalizeJob(const v1::LocalizeCall& call,
                                         const ServerOptions& options);

// Decodes the job's image and makes its colour filter (job->vision_filter);
// nothing for a job without an image. Errors name the field ("image.data:
// not a PNG or JPEG image").
Status PrepareVision(LocalizeJob* job);

// The estimated work of a localization in beam evaluations, known before it
// runs: its beams x (1 + Monte Carlo samples: each sample refines the pose
// again on every beam), plus, for a model whose distance field is not
// cached yet, the field's build (grid cells x model faces, at
// kFaceCellsPerBeam per beam evaluation), plus the image's decoding and
// filtering (its pixels, at kPixelsPerBeam per beam evaluation). Above
// expensive_lane.work_units the call goes to the work pool's expensive lane.
double LocalizeWorkUnits(const LocalizeJob& job);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_LOCALIZE_JOB_H_
