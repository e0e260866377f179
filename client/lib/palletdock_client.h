#ifndef PALLETDOCK_CLIENT_LIB_PALLETDOCK_CLIENT_H_
#define PALLETDOCK_CLIENT_LIB_PALLETDOCK_CLIENT_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "palletdock/v1/palletdock_service.grpc.pb.h"

namespace palletdock::client {

// "UNAVAILABLE: failed to connect ...": a status for people.
std::string DescribeStatus(const grpc::Status& status);

// A failed call to the palletdockd at `target` in plain words: a server that
// cannot be reached (UNAVAILABLE) or did not answer in time says so and what
// to check, with gRPC's own words after it; other statuses as DescribeStatus.
std::string DescribeCallError(const grpc::Status& status, const std::string& target);

// Retrying a connection that the server refused or that is not up yet.
struct BackoffOptions {
  double initial_seconds = 0.1;
  double multiplier = 2.0;
  double max_seconds = 5.0;
  // Attempts in all, the first included.
  int max_attempts = 6;

  bool IsValid(std::string* error) const;
};

// TLS towards palletdockd. Empty: plaintext. PEM contents, not paths (read
// them with ReadTlsFiles).
struct TlsOptions {
  bool enabled = false;
  // Roots that must have signed the server's certificate ("": the system's).
  std::string root_certificates;
  // The client certificate chain and key for mutual TLS ("": none).
  std::string certificate_chain;
  std::string private_key;
  // Name to check the server certificate against instead of the target's
  // host (when connecting by IP to a certificate for a DNS name).
  std::string server_name;
};

// TLS options from PEM files ("" skips one; any file given enables TLS). An
// error (INVALID_ARGUMENT) names the file: unreadable, no PEM in it, or a
// certificate without its key.
grpc::Status ReadTlsFiles(const std::string& ca_file, const std::string& cert_file,
                          const std::string& key_file, TlsOptions* tls);

// A live Dock stream (see palletdock_service.proto): send scans, odometry and
// a cancel, read state changes, localizations, the path and commands. Send
// and Read may run on two threads at once; each by one thread at a time.
class DockStream {
 public:
  ~DockStream();

  // False once the stream is broken or finished.
  bool Send(const v1::DockRequest& request);
  // False at the end of the stream; then call Finish.
  bool Read(v1::DockResponse* response);
  // No more requests (the server then ends the stream).
  void CloseSend();
  // Cancels the call from this side; Read then returns false.
  void Cancel();
  // The final status; call after Read returned false.
  grpc::Status Finish();

  // The server's first answer: the session's resume token.
  const v1::DockSession& session() const { return session_; }

 private:
  friend class PalletdockClient;
  DockStream() = default;

  grpc::ClientContext context_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::DockRequest, v1::DockResponse>> stream_;
  bool finished_ = false;
  grpc::Status status_;
  v1::DockSession session_;
};

// The gRPC metadata key of a Dock stream's truck id, sent with every
// OpenDock and resume: a load balancer hashes on it to keep a truck on the
// replica that holds its session (deploy/haproxy/haproxy.cfg).
inline constexpr char kTruckIdMetadata[] = "palletdock-truck-id";

// Whether a client's calls may travel on a TCP connection it shares with
// the other clients of the same target and settings in this process
// (gRPC's default), or on its own: a load test's callers each on their own
// connection, as separate trucks and WMS hosts are.
enum class Connection { kShared, kOwn };

// The C++ client of palletdockd for AGV onboard code and WMS integrations.
// Thread-safe: one client may serve many threads' calls and streams.
class PalletdockClient {
 public:
  // `target` is HOST:PORT. Nothing connects until the first call.
  explicit PalletdockClient(const std::string& target, const TlsOptions& tls = {},
                            Connection connection = Connection::kShared);

  // Waits up to `seconds` for the channel to connect.
  bool WaitForConnected(double seconds);

  // HOST:PORT as given, for messages.
  const std::string& target() const { return target_; }

  // Whether the server's grpc.health.v1 check says SERVING (UNAVAILABLE and
  // other statuses pass through).
  grpc::Status CheckHealth(bool* serving, double timeout_seconds = 5.0);

  // Unary calls with a deadline of `timeout_seconds`.
  grpc::Status Localize(const v1::LocalizeCall& call, v1::LocalizeReply* reply,
                        double timeout_seconds = 30.0);
  grpc::Status PlanPath(const v1::PlanPathCall& call, v1::PlanPathReply* reply,
                        double timeout_seconds = 30.0);

  // Starts a Localize call that ends on `queue`: its Next() returns `tag`
  // once `*reply` and `*status` are filled. Many calls in flight on one
  // thread, as a WMS or a load generator has them; `context` (set its
  // deadline), `reply` and `status` must live until then, and so must the
  // returned reader.
  std::unique_ptr<grpc::ClientAsyncResponseReader<v1::LocalizeReply>> StartLocalize(
      grpc::ClientContext* context, const v1::LocalizeCall& call, v1::LocalizeReply* reply,
      grpc::Status* status, grpc::CompletionQueue* queue, void* tag);

  // Opens a Dock stream and sends `start`, retrying with backoff while the
  // server is unreachable or not yet up (UNAVAILABLE) and while the truck's
  // previous stream is still registered (ALREADY_EXISTS, as after a
  // reconnect the server has not yet seen the old stream end). On success the
  // session's token is in stream->session() and the first response after it
  // (the LOCALIZING state) in `first`. Other
  // errors (bad start, overload) are returned at once.
  grpc::Status OpenDock(const v1::DockStart& start, const BackoffOptions& backoff,
                        std::unique_ptr<DockStream>* stream, v1::DockResponse* first);

  // OpenDock with any first request: `start`, or `resume` to continue a
  // session whose stream broke (then `first` is its current state, and a
  // NOT_FOUND status means the server no longer knows the session). Retries
  // UNAVAILABLE and ALREADY_EXISTS as OpenDock does.
  grpc::Status OpenDockWith(const v1::DockRequest& opening, const BackoffOptions& backoff,
                            std::unique_ptr<DockStream>* stream, v1::DockResponse* first);

 private:
  std::string target_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Palletdock::Stub> stub_;
};

}  // namespace palletdock::client

#endif  // PALLETDOCK_CLIENT_LIB_PALLETDOCK_CLIENT_H_
