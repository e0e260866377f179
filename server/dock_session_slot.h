#ifndef PALLETDOCK_SERVER_DOCK_SESSION_SLOT_H_
#define PALLETDOCK_SERVER_DOCK_SESSION_SLOT_H_

#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>

#include "core/common/status.h"
#include "core/docking/docking_session.h"
#include "core/localize/localizer.h"
#include "core/model/pallet_model.h"
#include "core/vision/camera_calibration.h"
#include "core/vision/colour_model.h"
#include "server/session_trace.h"

namespace palletdock::server {

// Finished localizations of a session, waiting for its stream's next message.
struct LocalizationMailbox {
  std::mutex mutex;
  std::deque<std::pair<SessionLocalization, StatusOr<LocalizeResult>>> done;
};

// A camera image of a Dock stream, decoded, at its stamp.
struct StampedImage {
  double stamp = 0.0;
  std::shared_ptr<const cv::Mat> bgr;
};

// One truck's docking as the server keeps it while streams come and go: the
// session and what its localizations need. The session and the images are
// touched only by the handler of the stream attached to the slot, one
// message at a time (the registry lets one attach at a time); the atomics
// by anyone.
struct DockSessionSlot {
  std::string truck_id;
  // The secret a broken stream's successor presents to take the session over.
  std::string token;
  std::string model_name;
  bool client_model = false;  // from model_definition (its metric label)
  std::shared_ptr<const PalletModel> model;
  std::optional<CameraCalibration> calibration;
  std::shared_ptr<const ColourModel> colour_model;
  std::deque<StampedImage> images;  // the latest few, oldest first
  std::unique_ptr<DockingSession> session;
  // What the fleet page shows of it (its own lock; see SessionTrace).
  std::shared_ptr<SessionTrace> trace;
  std::shared_ptr<LocalizationMailbox> mailbox = std::make_shared<LocalizationMailbox>();
  // Set once the session is over for good: its running localization stops.
  std::shared_ptr<std::atomic<bool>> ended = std::make_shared<std::atomic<bool>>(false);
  // Steady-clock time (ns) of the attached stream's last completed read or
  // write: the idle clock of the watchdog.
  std::atomic<std::int64_t> last_progress{0};
  // The watchdog cancelled the stream for being idle.
  std::atomic<bool> idle_expired{false};

  void Touch();
};

// A fresh random token (128 bits, hex).
std::string NewSessionToken();

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_DOCK_SESSION_SLOT_H_
