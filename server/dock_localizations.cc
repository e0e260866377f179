#include "server/dock_localizations.h"

#include <cmath>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "core/vision/colour_point_filter.h"
#include "core/vision/vision_localization.h"
#include "server/localization_metrics.h"

namespace palletdock::server {
namespace {

// The kept image nearest in time to `stamp`, if any.
const StampedImage* NearestImage(const std::deque<StampedImage>& images, double stamp) {
  const StampedImage* best = nullptr;
  for (const StampedImage& image : images) {
    if (best == nullptr || std::abs(image.stamp - stamp) < std::abs(best->stamp - stamp))
      best = &image;
  }
  return best;
}

}  // namespace

bool SubmitDockLocalization(const ServiceParts& parts, const DockSessionSlot& slot,
                            SessionLocalization job) {
  std::shared_ptr<const cv::Mat> image;
  if (const StampedImage* nearest = NearestImage(slot.images, job.scan_stamp)) image = nearest->bgr;
  auto shared_job = std::make_shared<SessionLocalization>(std::move(job));
  return parts.pool->TrySubmit(
      [shared_job, image, calibration = slot.calibration, colour = slot.colour_model,
       mailbox = slot.mailbox, ended = slot.ended, model = slot.model,
       localizer = parts.docking_localizer] {
        StatusOr<LocalizeResult> result = Status::Internal("not run");
        Status filter_status;
        std::shared_ptr<const ColourPointFilter> vision;
        if (image) {
          StatusOr<std::shared_ptr<ColourPointFilter>> filter = ColourPointFilter::Create(
              *calibration, *image, *colour, ColourFilterOptions(), *model,
              shared_job->request.prior, shared_job->request.search);
          if (filter.ok())
            vision = std::move(filter).value();
          else
            filter_status = filter.status().WithContext("vision");
        }
        if (filter_status.ok())
          result = LocalizeWithVision(*localizer, shared_job->request, *model, vision, {},
                                      [&ended](long) { return ended->load(); });
        else
          result = filter_status;
        std::lock_guard<std::mutex> lock(mailbox->mutex);
        mailbox->done.emplace_back(std::move(*shared_job), std::move(result));
      },
      WorkClass{"truck:" + slot.truck_id});
}

void CollectDockLocalizations(MetricsSink* metrics, DockSessionSlot* slot,
                              std::vector<DockingEvent>* events) {
  std::deque<std::pair<SessionLocalization, StatusOr<LocalizeResult>>> done;
  {
    std::lock_guard<std::mutex> lock(slot->mailbox->mutex);
    done.swap(slot->mailbox->done);
  }
  for (auto& [job, result] : done) {
    ReportLocalization(metrics, ModelLabel(slot->model_name, slot->client_model), result);
    if (slot->trace) slot->trace->Localized(job.initial, job.request, result);
    slot->session->OnLocalized(job, result, events);
  }
}

}  // namespace palletdock::server
