// The service core's share of an upload: WriteChunk in 1 MiB chunks into a
// real SQLite store and blob dir, then the SHA-256 check and promotion
// (no transport). Compare with service_bench.sh's loopback numbers.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

#include "server/api/service_core.h"
#include "server/jobs/job_queue.h"
#include "server/store/blob_store.h"
#include "server/store/sqlite_store.h"

namespace orchard::api {
namespace {

void BM_WriteChunks(benchmark::State& state) {
  const int64_t size = state.range(0) << 20;
  std::string data(static_cast<size_t>(size), '\0');
  std::mt19937_64 rng(1);
  for (size_t i = 0; i + 8 <= data.size(); i += 8) {
    uint64_t v = rng();
    std::memcpy(&data[i], &v, 8);
  }
  std::string dir = (std::filesystem::temp_directory_path() / "orchard-upload-bench").string();
  int round = 0;
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    auto store = store::SqliteStore::Open(dir + "/orchard.db");
    auto blobs = store::BlobStore::Open(dir);
    jobs::JobQueue queue(store->get(), &*blobs, jobs::JobQueueOptions());
    ServiceLimits limits;
    limits.min_free_disk_bytes = 0;
    ServiceCore core(store->get(), &*blobs, &queue, limits);
    Principal admin{"T1", v1::ROLE_ADMIN, ""};
    data[0] = static_cast<char>(round++);
    std::string sha;
    {
      std::string tmp = dir + "/src";
      FILE* f = std::fopen(tmp.c_str(), "wb");
      std::fwrite(data.data(), 1, data.size(), f);
      std::fclose(f);
      sha = *store::Sha256OfFile(tmp);
      std::filesystem::remove(tmp);
    }
    v1::CreateUploadRequest c;
    c.set_orchard("bench");
    c.set_file_name("a.bag");
    c.set_size_bytes(size);
    c.set_sha256(sha);
    std::string name = core.CreateUpload(admin, c)->upload().name();
    state.ResumeTiming();
    v1::WriteRequest w;
    w.set_resource_name(name);
    for (int64_t off = 0; off < size; off += 1 << 20) {
      w.set_write_offset(off);
      w.set_data(data.data() + off, static_cast<size_t>(std::min<int64_t>(1 << 20, size - off)));
      w.set_finish_write(off + (1 << 20) >= size);
      auto r = core.WriteChunk(admin, w);
      if (!r.ok()) state.SkipWithError(std::string(r.status().message()).c_str());
    }
  }
  state.SetBytesProcessed(state.iterations() * size);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_WriteChunks)->Arg(256)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace orchard::api

BENCHMARK_MAIN();
