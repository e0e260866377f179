#ifndef PALLETDOCK_CLIENT_LIB_RESUMABLE_DOCK_STREAM_H_
#define PALLETDOCK_CLIENT_LIB_RESUMABLE_DOCK_STREAM_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "client/lib/palletdock_client.h"

namespace palletdock::client {

// How a ResumableDockStream reconnects after its stream broke.
struct ResumeOptions {
  // Attempts of each reconnection while the server is unreachable (about a
  // minute with these numbers).
  BackoffOptions backoff{0.1, 2.0, 2.0, 30};
  // When the server no longer knows the session (it restarted, or the
  // resume grace passed): start the docking over from localization (true),
  // or give up with the server's NOT_FOUND (false).
  bool restart_when_unknown = true;

  bool IsValid(std::string* error) const;
};

// A truck's Dock stream that outlives network breaks and server restarts:
// after a break, Reconnect resumes the session with the token of the
// server's first answer, so the docking goes on from its state and path;
// if the server no longer knows the session it starts a new docking whose
// prior is the pallet where the last localization put it, seen from where
// odometry now puts the truck (the truck stands while it re-localizes).
//
// Stale paths: every command names its path. Read zeroes the speed and
// curvature of any command whose path is not the last path received on the
// current session (and of commands without a path), so a truck that
// applies whatever Read gives never drives on a stale path. While the link
// is down the truck must stand: Read and Send fail, and nothing steers it.
//
// One thread at a time.
class ResumableDockStream {
 public:
  // Opens the docking (OpenDock with `options.backoff`).
  static grpc::Status Open(PalletdockClient* client, const v1::DockStart& start,
                           const ResumeOptions& options,
                           std::unique_ptr<ResumableDockStream>* stream, v1::DockResponse* first);

  // False when the link is down or the stream has ended (see link_broken).
  bool Send(const v1::DockRequest& request);
  // The next response, commands filtered as above. False when the link is
  // down or the stream has ended (see link_broken).
  bool Read(v1::DockResponse* response);

  // After Send or Read returned false: true when only the link broke (call
  // Reconnect), false when the stream is over (docked, aborted, or an error
  // no reconnect mends; see Finish).
  bool link_broken();

  // Reconnects with backoff and resumes the session, or starts it over (see
  // above). `first` is the first answer after the session's: the current
  // state, or LOCALIZING when started over. An error when the server stayed
  // unreachable or refused (then the docking is over).
  grpc::Status Reconnect(v1::DockResponse* first);

  // No more requests; then Read to the end and Finish.
  void CloseSend();
  // The final status of the current stream.
  grpc::Status Finish();

  int resumes() const { return resumes_; }
  int restarts() const { return restarts_; }
  long stale_commands_dropped() const { return stale_commands_dropped_; }
  std::uint64_t current_path_id() const { return current_path_id_; }
  const std::string& token() const { return stream_->session().token(); }

 private:
  ResumableDockStream(PalletdockClient* client, const v1::DockStart& start,
                      const ResumeOptions& options)
      : client_(client), start_(start), options_(options) {}

  // Notes what a restart needs and the current path; filters commands.
  void Observe(v1::DockResponse* response);
  // The start message of a new docking from here.
  v1::DockStart RestartMessage() const;
  // Reads what is left of a broken stream and its status.
  void Drain();

  PalletdockClient* client_;
  v1::DockStart start_;  // of the current docking (a restart replaces it)
  const ResumeOptions options_;
  std::unique_ptr<DockStream> stream_;
  bool down_ = false;
  bool ended_ = false;  // docked or aborted seen
  std::optional<grpc::Status> final_status_;
  std::uint64_t current_path_id_ = 0;
  // For a restart: the first and the latest odometry sent, and the pallet
  // in the odometry frame as last localized.
  std::optional<v1::Posture> first_odometry_;
  std::optional<v1::Posture> last_odometry_;
  std::optional<v1::Pose2D> pallet_in_odometry_;
  int resumes_ = 0;
  int restarts_ = 0;
  long stale_commands_dropped_ = 0;
};

}  // namespace palletdock::client

#endif  // PALLETDOCK_CLIENT_LIB_RESUMABLE_DOCK_STREAM_H_
