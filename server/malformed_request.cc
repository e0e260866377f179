#include "server/malformed_request.h"

#include "server/grpc_status.h"
#include "server/log.h"

namespace palletdock::server {
namespace {

// What gRPC's generated handlers answer when a request does not parse.
constexpr char kGrpcParseFailure[] = "Unable to parse request";

// "/palletdock.v1.Palletdock/PlanPath" -> "PlanPath"
std::string ShortMethod(const char* method) {
  const std::string full = method != nullptr ? method : "";
  const size_t slash = full.rfind('/');
  return slash == std::string::npos ? full : full.substr(slash + 1);
}

class MalformedRequestInterceptor final : public grpc::experimental::Interceptor {
 public:
  MalformedRequestInterceptor(grpc::experimental::ServerRpcInfo* info, MetricsSink* metrics)
      : info_(info), metrics_(metrics) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    using grpc::experimental::InterceptionHookPoints;
    // A request that did not parse reaches the interceptors as no message.
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_MESSAGE) &&
        methods->GetRecvMessage() == nullptr)
      unparsed_ = true;
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      const grpc::Status sent = methods->GetSendStatus();
      if (sent.error_code() == grpc::StatusCode::INTERNAL &&
          (unparsed_ || sent.error_message() == kGrpcParseFailure)) {
        const std::string rpc = ShortMethod(info_->method());
        const grpc::Status answer =
            MalformedRequest(rpc, "palletdock.v1." + rpc + "Call", metrics_);
        methods->ModifySendStatus(answer);
        const std::string code = GrpcCodeName(answer.error_code());
        metrics_->Increment("palletdock_requests_total", {{"rpc", rpc}, {"code", code}});
        LogEvent("rpc", {{"rpc", rpc},
                         {"peer", info_->server_context()->peer()},
                         {"code", code},
                         {"malformed", "yes"},
                         {"error", answer.error_message()}});
      }
    }
    methods->Proceed();
  }

 private:
  grpc::experimental::ServerRpcInfo* info_;
  MetricsSink* metrics_;
  bool unparsed_ = false;
};

}  // namespace

grpc::Status MalformedRequest(const std::string& rpc, const std::string& message_type,
                              MetricsSink* metrics) {
  metrics->Increment("palletdock_malformed_requests_total", {{"rpc", rpc}});
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                      "request: the bytes are not a valid " + message_type + " message");
}

grpc::experimental::Interceptor* MalformedRequestInterceptorFactory::CreateServerInterceptor(
    grpc::experimental::ServerRpcInfo* info) {
  // PlanPath only: Localize parses its own requests, and no interceptor
  // means no cost on its calls.
  if (ShortMethod(info->method()) != "PlanPath") return nullptr;
  return new MalformedRequestInterceptor(info, metrics_);
}

}  // namespace palletdock::server
