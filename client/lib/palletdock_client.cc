#include "client/lib/palletdock_client.h"

#include <grpcpp/generic/generic_stub.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

namespace palletdock::client {
namespace {

std::chrono::system_clock::time_point DeadlineIn(double seconds) {
  return std::chrono::system_clock::now() +
         std::chrono::duration_cast<std::chrono::system_clock::duration>(
             std::chrono::duration<double>(seconds));
}

}  // namespace

std::string DescribeStatus(const grpc::Status& status) {
  static const char* const kNames[] = {"OK",
                                       "CANCELLED",
                                       "UNKNOWN",
                                       "INVALID_ARGUMENT",
                                       "DEADLINE_EXCEEDED",
                                       "NOT_FOUND",
                                       "ALREADY_EXISTS",
                                       "PERMISSION_DENIED",
                                       "RESOURCE_EXHAUSTED",
                                       "FAILED_PRECONDITION",
                                       "ABORTED",
                                       "OUT_OF_RANGE",
                                       "UNIMPLEMENTED",
                                       "INTERNAL",
                                       "UNAVAILABLE",
                                       "DATA_LOSS",
                                       "UNAUTHENTICATED"};
  const int code = static_cast<int>(status.error_code());
  const std::string name = code >= 0 && code < 17 ? kNames[code] : "code " + std::to_string(code);
  return status.error_message().empty() ? name : name + ": " + status.error_message();
}

std::string DescribeCallError(const grpc::Status& status, const std::string& target) {
  switch (status.error_code()) {
    case grpc::StatusCode::UNAVAILABLE:
      // An HTTP/1 server (palletdockd's own /metrics listener, most often)
      // accepts the connection but answers no HTTP/2.
      if (status.error_message().find("Failed parsing HTTP/2") != std::string::npos ||
          status.error_message().find("http1.x") != std::string::npos)
        return "something answered at " + target +
               ", but not gRPC: the metrics port? (palletdockd prints its gRPC address as "
               "'listening on HOST:PORT' and the metrics port after it) [gRPC: " +
               DescribeStatus(status) + "]";
      return "cannot reach palletdockd at " + target +
             ": nothing answered there (is palletdockd running and listening on that address and "
             "port, with TLS on both sides or neither?) [gRPC: " +
             DescribeStatus(status) + "]";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "palletdockd at " + target +
             " did not answer within the deadline (overloaded, or the network drops the "
             "packets) [gRPC: " +
             DescribeStatus(status) + "]";
    default:
      return DescribeStatus(status);
  }
}

bool BackoffOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!(std::isfinite(initial_seconds) && initial_seconds > 0.0))
    return fail("backoff.initial_seconds: must be positive");
  if (!(std::isfinite(multiplier) && multiplier >= 1.0))
    return fail("backoff.multiplier: must be >= 1");
  if (!(std::isfinite(max_seconds) && max_seconds >= initial_seconds))
    return fail("backoff.max_seconds: must be >= initial_seconds");
  if (max_attempts < 1) return fail("backoff.max_attempts: must be >= 1");
  return true;
}

DockStream::~DockStream() {
  if (!finished_) {
    context_.TryCancel();
    Finish();
  }
}

bool DockStream::Send(const v1::DockRequest& request) { return stream_->Write(request); }

bool DockStream::Read(v1::DockResponse* response) { return stream_->Read(response); }

void DockStream::CloseSend() { stream_->WritesDone(); }

void DockStream::Cancel() { context_.TryCancel(); }

grpc::Status DockStream::Finish() {
  if (!finished_) {
    // Finish needs every message read first.
    v1::DockResponse ignored;
    while (stream_->Read(&ignored)) {
    }
    status_ = stream_->Finish();
    finished_ = true;
  }
  return status_;
}

grpc::Status ReadTlsFiles(const std::string& ca_file, const std::string& cert_file,
                          const std::string& key_file, TlsOptions* tls) {
  auto read = [](const char* what, const std::string& file, std::string* out) {
    if (file.empty()) return grpc::Status::OK;
    std::ifstream in(file, std::ios::binary);
    if (!in)
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          std::string(what) + ": cannot read '" + file + "'");
    std::ostringstream text;
    text << in.rdbuf();
    if (text.str().find("-----BEGIN ") == std::string::npos)
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          std::string(what) + ": '" + file + "' holds no PEM block");
    *out = text.str();
    return grpc::Status::OK;
  };
  if (cert_file.empty() != key_file.empty())
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        cert_file.empty() ? "TLS key file '" + key_file + "' without a certificate"
                                          : "TLS certificate '" + cert_file + "' without its key");
  if (grpc::Status s = read("TLS CA file", ca_file, &tls->root_certificates); !s.ok()) return s;
  if (grpc::Status s = read("TLS certificate", cert_file, &tls->certificate_chain); !s.ok())
    return s;
  if (grpc::Status s = read("TLS key", key_file, &tls->private_key); !s.ok()) return s;
  tls->enabled = tls->enabled || !ca_file.empty() || !cert_file.empty();
  return grpc::Status::OK;
}

PalletdockClient::PalletdockClient(const std::string& target, const TlsOptions& tls,
                                   Connection connection)
    : target_(target) {
  grpc::ChannelArguments arguments;
  arguments.SetMaxReceiveMessageSize(64 << 20);
  // gRPC pools subchannels (connections) across the process's channels; a
  // channel of its own pool connects on its own.
  if (connection == Connection::kOwn) arguments.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (tls.enabled) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = tls.root_certificates;
    ssl.pem_cert_chain = tls.certificate_chain;
    ssl.pem_private_key = tls.private_key;
    credentials = grpc::SslCredentials(ssl);
    if (!tls.server_name.empty()) arguments.SetSslTargetNameOverride(tls.server_name);
  }
  channel_ = grpc::CreateCustomChannel(target, credentials, arguments);
  stub_ = v1::Palletdock::NewStub(channel_);
}

bool PalletdockClient::WaitForConnected(double seconds) {
  return channel_->WaitForConnected(DeadlineIn(seconds));
}

grpc::Status PalletdockClient::CheckHealth(bool* serving, double timeout_seconds) {
  // grpc.health.v1 has no C++ stubs in the gRPC packages; its messages are
  // tiny, so they are written and read by hand: an empty HealthCheckRequest
  // (all services) and a HealthCheckResponse whose field 1 is the status
  // enum, SERVING = 1.
  grpc::GenericStub generic(channel_);
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(timeout_seconds));
  grpc::ByteBuffer request, response;
  grpc::Slice empty;
  request = grpc::ByteBuffer(&empty, 1);
  grpc::Status status;
  bool done = false;
  std::mutex mutex;
  std::condition_variable cv;
  generic.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request,
                    &response, [&](grpc::Status s) {
                      std::lock_guard<std::mutex> lock(mutex);
                      status = std::move(s);
                      done = true;
                      cv.notify_all();
                    });
  std::unique_lock<std::mutex> lock(mutex);
  cv.wait(lock, [&] { return done; });
  if (!status.ok()) return status;
  std::vector<grpc::Slice> slices;
  response.Dump(&slices);
  std::string bytes;
  for (const grpc::Slice& s : slices)
    bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  *serving = bytes.size() == 2 && bytes[0] == 0x08 && bytes[1] == 0x01;
  return grpc::Status::OK;
}

grpc::Status PalletdockClient::Localize(const v1::LocalizeCall& call, v1::LocalizeReply* reply,
                                        double timeout_seconds) {
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(timeout_seconds));
  return stub_->Localize(&context, call, reply);
}

grpc::Status PalletdockClient::PlanPath(const v1::PlanPathCall& call, v1::PlanPathReply* reply,
                                        double timeout_seconds) {
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(timeout_seconds));
  return stub_->PlanPath(&context, call, reply);
}

std::unique_ptr<grpc::ClientAsyncResponseReader<v1::LocalizeReply>> PalletdockClient::StartLocalize(
    grpc::ClientContext* context, const v1::LocalizeCall& call, v1::LocalizeReply* reply,
    grpc::Status* status, grpc::CompletionQueue* queue, void* tag) {
  std::unique_ptr<grpc::ClientAsyncResponseReader<v1::LocalizeReply>> reader =
      stub_->AsyncLocalize(context, call, queue);
  reader->Finish(reply, status, tag);
  return reader;
}

grpc::Status PalletdockClient::OpenDock(const v1::DockStart& start, const BackoffOptions& backoff,
                                        std::unique_ptr<DockStream>* stream,
                                        v1::DockResponse* first) {
  v1::DockRequest opening;
  *opening.mutable_start() = start;
  return OpenDockWith(opening, backoff, stream, first);
}

grpc::Status PalletdockClient::OpenDockWith(const v1::DockRequest& opening,
                                            const BackoffOptions& backoff,
                                            std::unique_ptr<DockStream>* stream,
                                            v1::DockResponse* first) {
  if (std::string error; !backoff.IsValid(&error))
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, error);
  // The truck id as routing metadata, for load balancers that pin a
  // truck's streams to the replica holding its session; ids that are not
  // printable ASCII (gRPC metadata's alphabet) or longer than any the
  // server takes go without (the server names the bad field).
  std::string truck_id =
      opening.has_start() ? opening.start().truck_id() : opening.resume().truck_id();
  if (truck_id.size() > 256) truck_id.clear();
  for (char c : truck_id) {
    if (c < 0x20 || c > 0x7e) {
      truck_id.clear();
      break;
    }
  }
  double wait = backoff.initial_seconds;
  grpc::Status status;
  for (int attempt = 1;; ++attempt) {
    std::unique_ptr<DockStream> s(new DockStream());
    if (!truck_id.empty()) s->context_.AddMetadata(kTruckIdMetadata, truck_id);
    s->stream_ = stub_->Dock(&s->context_);
    v1::DockResponse response;
    if (s->Send(opening) && s->Read(&response) && response.has_session()) {
      s->session_ = response.session();
      if (s->Read(first)) {
        *stream = std::move(s);
        return grpc::Status::OK;
      }
    }
    status = s->Finish();
    if (status.ok())
      status = grpc::Status(grpc::StatusCode::INTERNAL,
                            "the server ended the Dock stream without its session answer");
    const bool retry = status.error_code() == grpc::StatusCode::UNAVAILABLE ||
                       status.error_code() == grpc::StatusCode::ALREADY_EXISTS;
    if (!retry || attempt >= backoff.max_attempts) return status;
    std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    wait = std::min(wait * backoff.multiplier, backoff.max_seconds);
  }
}

}  // namespace palletdock::client
