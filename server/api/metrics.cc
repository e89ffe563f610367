#include "server/api/metrics.h"

#include <sstream>
#include <utility>
#include <vector>

#include "prometheus/counter.h"
#include "prometheus/family.h"
#include "prometheus/gauge.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"
#include "prometheus/text_serializer.h"

namespace orchard::api {
namespace {

const prometheus::Histogram::BucketBoundaries& LatencyBuckets() {
  static const auto* buckets = new prometheus::Histogram::BucketBoundaries{
      0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60};
  return *buckets;
}

}  // namespace

Metrics::Metrics() : registry_(std::make_shared<prometheus::Registry>()) {
  requests_ = &prometheus::BuildCounter()
                   .Name("orchard_requests_total")
                   .Help("Requests handled, by front end, method and result code")
                   .Register(*registry_);
  latency_ = &prometheus::BuildHistogram()
                  .Name("orchard_request_duration_seconds")
                  .Help("Request latency in seconds, by front end and method")
                  .Register(*registry_);
  upload_bytes_ = &prometheus::BuildCounter()
                       .Name("orchard_upload_bytes_total")
                       .Help("Upload content bytes accepted, by front end")
                       .Register(*registry_);
  jobs_ = &prometheus::BuildGauge().Name("orchard_jobs").Help("Jobs by state").Register(*registry_);
}

Metrics::~Metrics() = default;

void Metrics::ObserveRequest(std::string_view frontend, std::string_view method, int code,
                             double seconds) {
  requests_
      ->Add({{"frontend", std::string(frontend)},
             {"method", std::string(method)},
             {"code", std::to_string(code)}})
      .Increment();
  latency_
      ->Add({{"frontend", std::string(frontend)}, {"method", std::string(method)}},
            LatencyBuckets())
      .Observe(seconds < 0 ? 0 : seconds);
}

void Metrics::AddUploadBytes(std::string_view frontend, double bytes) {
  if (bytes <= 0) return;
  upload_bytes_->Add({{"frontend", std::string(frontend)}}).Increment(bytes);
}

void Metrics::SetJobCount(std::string_view state, double count) {
  jobs_->Add({{"state", std::string(state)}}).Set(count);
}

void Metrics::SetCollectCallback(std::function<void(Metrics&)> callback) {
  std::lock_guard<std::mutex> lock(callback_mu_);
  callback_ = std::move(callback);
}

std::string Metrics::Serialize() {
  {
    std::lock_guard<std::mutex> lock(callback_mu_);
    if (callback_) callback_(*this);
  }
  std::ostringstream out;
  prometheus::TextSerializer().Serialize(out, registry_->Collect());
  return out.str();
}

}  // namespace orchard::api
