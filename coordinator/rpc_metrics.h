// A gRPC server interceptor that times every call the server serves and records it by full
// method name ("/mural.v1.WorkerService/ReportResults") and status code ("OK",
// "FAILED_PRECONDITION") in a histogram (CoordinatorMetrics::rpc_seconds), from the call's
// start to the status it sends.
//
//   std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> f;
//   f.push_back(RpcMetricsInterceptor(&metrics.rpc_seconds()));
//   builder.experimental().SetInterceptorCreators(std::move(f));
//
// A call that ends without sending a status (the server shutting down) is not recorded.
#ifndef MURAL_COORDINATOR_RPC_METRICS_H_
#define MURAL_COORDINATOR_RPC_METRICS_H_

#include <memory>

#include "base/metrics.h"
#include "grpcpp/support/server_interceptor.h"

namespace mural::coordinator {

// `seconds` has the labels {method, code} and outlives the server.
std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> RpcMetricsInterceptor(
    metrics::Family<metrics::Histogram>* seconds);

}  // namespace mural::coordinator

#endif  // MURAL_COORDINATOR_RPC_METRICS_H_
