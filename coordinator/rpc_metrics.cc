#include "coordinator/rpc_metrics.h"

#include <string>

#include "absl/status/status.h"
#include "grpcpp/support/status.h"

namespace mural::coordinator {
namespace {

using grpc::experimental::InterceptionHookPoints;

class RpcTimer final : public grpc::experimental::Interceptor {
 public:
  RpcTimer(const char* method, metrics::Family<metrics::Histogram>* seconds)
      : method_(method ? method : "unknown"), seconds_(seconds) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      // gRPC's codes are absl's, number for number.
      const std::string code = absl::StatusCodeToString(
          static_cast<absl::StatusCode>(methods->GetSendStatus().error_code()));
      seconds_->With({method_, code}).Observe(since_start_.Seconds());
    }
    methods->Proceed();
  }

 private:
  const std::string method_;
  metrics::Family<metrics::Histogram>* const seconds_;
  const metrics::Stopwatch since_start_;
};

class RpcTimerFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit RpcTimerFactory(metrics::Family<metrics::Histogram>* seconds) : seconds_(seconds) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    return new RpcTimer(info->method(), seconds_);  // gRPC owns it
  }

 private:
  metrics::Family<metrics::Histogram>* const seconds_;
};

}  // namespace

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> RpcMetricsInterceptor(
    metrics::Family<metrics::Histogram>* seconds) {
  return std::make_unique<RpcTimerFactory>(seconds);
}

}  // namespace mural::coordinator
