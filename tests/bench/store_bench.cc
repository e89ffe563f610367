// Bulk insert speed of the SQLite store: a localize result of N fruits with
// 12 observations each, stored in one transaction (what a session job does).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "server/store/sqlite_store.h"

namespace orchard::store {
namespace {

void BM_StoreLocalizeResult(benchmark::State& state) {
  std::string dir = (std::filesystem::temp_directory_path() / "orchard-store-bench").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto store = SqliteStore::Open(dir + "/orchard.db");
  auto orchard = (*store)->CreateOrchard("bench");
  UploadRecord u{0, orchard->id, "", "a.bag", 1, std::string(64, 'a'), 0, false, {}};
  auto up = (*store)->CreateUpload(u);
  auto done = (*store)->CompleteUpload(up->id, {0, u.sha256, 1, "bags/x", ""});
  auto session = (*store)->CreateSessionWithJob(orchard->id, "2024-06-12", "R1",
                                                {{*done->bag_id, "a.bag"}}, "{}");
  (*store)->ClaimNextJob("bench", NowMs() + 3600000).IgnoreError();

  const int fruits = static_cast<int>(state.range(0));
  constexpr int kObservations = 12;
  LocalizeResult r;
  r.job_id = session->second.id;
  r.session_id = session->first.id;
  for (int i = 0; i < fruits; ++i) {
    FruitRecord f;
    f.x = i * 0.01;
    f.y = 1;
    f.z = 1.5;
    f.diameter_m = 0.07;
    f.diameter_sigma_m = 0.004;
    f.observation_count = kObservations;
    f.size_method = "sphere";
    for (int k = 0; k < kObservations; ++k) {
      f.observations.push_back({k, k * 0.1, 10, 10, 40, 40, 25, 25});
    }
    r.fruits.push_back(std::move(f));
  }
  int64_t rows_per_iteration = static_cast<int64_t>(fruits) * (2 + kObservations);
  for (auto _ : state) {
    absl::Status s = (*store)->StoreLocalizeResult(r);
    if (!s.ok()) state.SkipWithError(std::string(s.message()).c_str());
  }
  state.counters["rows_per_s"] = benchmark::Counter(
      static_cast<double>(rows_per_iteration * state.iterations()), benchmark::Counter::kIsRate);
  state.counters["rows"] = static_cast<double>(rows_per_iteration);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_StoreLocalizeResult)
    ->Arg(100)
    ->Arg(2000)
    ->Arg(20000)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace orchard::store

BENCHMARK_MAIN();
