#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

namespace prometheus {
class Counter;
class Gauge;
class Histogram;
class Registry;
template <typename T>
class Family;
}  // namespace prometheus

namespace orchard::api {

// The server's Prometheus metrics (served as text by GET /metrics). Both front
// ends count their requests here; every method is thread-safe.
//
//   orchard_requests_total{frontend, method, code}         counter
//   orchard_request_duration_seconds{frontend, method}     histogram
//   orchard_upload_bytes_total{frontend}                   counter
//   orchard_jobs{state}                                    gauge
class Metrics {
 public:
  Metrics();
  ~Metrics();
  Metrics(const Metrics&) = delete;
  Metrics& operator=(const Metrics&) = delete;

  // One finished request. `frontend`: "rest" or "grpc"; `method`: the route
  // ("GET /v1/orchards/{name}") or the gRPC method ("/orchard.v1.JobService/GetJob"),
  // never a raw path (bounded label values); `code`: the HTTP status (REST) or
  // the google.rpc code (gRPC).
  void ObserveRequest(std::string_view frontend, std::string_view method, int code, double seconds);

  // Bytes of upload content accepted by a front end.
  void AddUploadBytes(std::string_view frontend, double bytes);

  // Number of jobs in `state` ("queued", "running", ...).
  void SetJobCount(std::string_view state, double count);

  // Called at the start of every Serialize(), e.g. to refresh the job counts
  // from the store with SetJobCount. Replaces the previous callback.
  void SetCollectCallback(std::function<void(Metrics&)> callback);

  // The Prometheus text exposition format (version 0.0.4) of every metric.
  std::string Serialize();

  // For metrics defined elsewhere.
  prometheus::Registry& registry() { return *registry_; }

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Family<prometheus::Counter>* requests_;
  prometheus::Family<prometheus::Histogram>* latency_;
  prometheus::Family<prometheus::Counter>* upload_bytes_;
  prometheus::Family<prometheus::Gauge>* jobs_;
  std::mutex callback_mu_;
  std::function<void(Metrics&)> callback_;
};

}  // namespace orchard::api
