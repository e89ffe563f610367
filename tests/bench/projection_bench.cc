// Projection of a 1.5 s window of a 128 x 1024 @ 10 Hz LiDAR (about 2 M points around a walker
// beside an orchard row) into one camera, against plain loops over the same x, y, z arrays.
// Prints points/s per core of each and the ratio projection / memory loop.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "fusion/projection.h"
#include "geometry/camera_model.h"
#include "geometry/pose.h"

namespace orchard::fusion {
namespace {

constexpr int kBeams = 128;
constexpr int kColumns = 1024;
constexpr int kScans = 15;  // 1.5 s at 10 Hz

// The rig's camera at camera_scale 0.4 (979 x 819), 2024-07-19 intrinsics.
geometry::CameraModel RigCamera() {
  geometry::CameraModel camera;
  camera.width = 2448;
  camera.height = 2048;
  camera.fx = 1421.75;
  camera.fy = 1421.15;
  camera.cx = 1251.88;
  camera.cy = 1037.39;
  camera.k1 = -0.0233;
  camera.k2 = 0.0227;
  camera.p1 = -0.0011;
  camera.p2 = -0.0021;
  return geometry::ScaledCamera(camera, 0.4);
}

// Body x faces the row (a canopy wall 1.2-2 m away), the ground 1.3 m below, open space and the
// next row 3.5 m behind; the walker moves along y.
struct Scene {
  PointCloud cloud;
  geometry::Pose camera_from_map;
};

const Scene& GetScene() {
  static const Scene* scene = [] {
    auto* s = new Scene;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    s->cloud.reserve(static_cast<size_t>(kBeams) * kColumns * kScans);
    for (int scan = 0; scan < kScans; ++scan) {
      for (int c = 0; c < kColumns; ++c) {
        const float time = 0.1f * scan + 0.1f * c / kColumns;
        const float walker_y = 1.0f * time;
        const float azimuth = 2.0f * static_cast<float>(M_PI) * c / kColumns;
        for (int b = 0; b < kBeams; ++b) {
          const float elevation =
              (-45.0f + 90.0f * b / (kBeams - 1)) * static_cast<float>(M_PI) / 180.0f;
          const Eigen::Vector3f dir(std::cos(elevation) * std::cos(azimuth),
                                    std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
          float range = 30.0f;
          if (dir.x() > 0.05f) range = std::min(range, (1.2f + 0.8f * unit(rng)) / dir.x());
          if (dir.x() < -0.05f) range = std::min(range, (2.3f + 0.8f * unit(rng)) / -dir.x());
          if (dir.z() < -0.05f) range = std::min(range, 1.3f / -dir.z());
          if (range > 25.0f) continue;  // no return
          const Eigen::Vector3f p = range * dir + Eigen::Vector3f(0.0f, walker_y, 1.3f);
          s->cloud.x.push_back(p.x());
          s->cloud.y.push_back(p.y());
          s->cloud.z.push_back(p.z());
          s->cloud.t.push_back(time - 0.75f);
        }
      }
    }
    // Rig extrinsic: camera z = body x, camera x = body z, camera y = -body y.
    Eigen::Matrix3d body_from_camera;
    body_from_camera << 0, 0, 1, 0, -1, 0, 1, 0, 0;
    geometry::Pose map_from_camera = geometry::Pose::Identity();
    map_from_camera.linear() = body_from_camera;
    map_from_camera.translation() = Eigen::Vector3d(0.115, 0.75, 1.3 - 0.082);
    s->camera_from_map = map_from_camera.inverse();
    return s;
  }();
  return *scene;
}

void BM_ProjectPoints(benchmark::State& state) {
  const Scene& scene = GetScene();
  const geometry::CameraModel camera = RigCamera();
  const ProjectionOptions options;
  ProjectedPoints out;
  for (auto _ : state) {
    ProjectPoints(camera, scene.camera_from_map, scene.cloud.view(), options, &out);
    benchmark::DoNotOptimize(out.index.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(scene.cloud.size()));
  state.counters["points"] = static_cast<double>(scene.cloud.size());
  state.counters["in_image"] = static_cast<double>(out.size());
}

void BM_SumXYZ(benchmark::State& state) {
  const Scene& scene = GetScene();
  const size_t n = scene.cloud.size();
  const float* x = scene.cloud.x.data();
  const float* y = scene.cloud.y.data();
  const float* z = scene.cloud.z.data();
  constexpr size_t kLanes = 16;  // independent sums, so the loop vectorises without fast-math
  for (auto _ : state) {
    float acc[kLanes] = {};
    size_t i = 0;
    for (; i + kLanes <= n; i += kLanes) {
      for (size_t j = 0; j < kLanes; ++j) acc[j] += x[i + j] + y[i + j] + z[i + j];
    }
    float sum = 0.0f;
    for (; i < n; ++i) sum += x[i] + y[i] + z[i];
    for (float a : acc) sum += a;
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(n));
}

void BM_CopyXYZ(benchmark::State& state) {
  const Scene& scene = GetScene();
  const size_t n = scene.cloud.size();
  std::vector<float> x(n), y(n), z(n);
  for (auto _ : state) {
    std::copy(scene.cloud.x.begin(), scene.cloud.x.end(), x.begin());
    std::copy(scene.cloud.y.begin(), scene.cloud.y.end(), y.begin());
    std::copy(scene.cloud.z.begin(), scene.cloud.z.end(), z.begin());
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(n));
}

BENCHMARK(BM_ProjectPoints)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_SumXYZ)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_CopyXYZ)->Unit(benchmark::kMillisecond)->MinTime(1.0);

class RateReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      const auto it = run.counters.find("items_per_second");
      if (it != run.counters.end()) rates[run.benchmark_name()] = it->second.value;
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> rates;
};

}  // namespace
}  // namespace orchard::fusion

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  orchard::fusion::RateReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto rate = [&](const std::string& name) {
    const auto it = reporter.rates.find(name);
    return it == reporter.rates.end() ? 0.0 : it->second;
  };
  const double project = rate("BM_ProjectPoints/min_time:1.000");
  const double sum = rate("BM_SumXYZ/min_time:1.000");
  const double copy = rate("BM_CopyXYZ/min_time:1.000");
  std::printf("projection %.1f M points/s, sum loop %.1f M points/s, copy loop %.1f M points/s\n",
              project * 1e-6, sum * 1e-6, copy * 1e-6);
  if (sum > 0.0) std::printf("projection / sum loop = %.1f %%\n", 100.0 * project / sum);
  if (copy > 0.0) std::printf("projection / copy loop = %.1f %%\n", 100.0 * project / copy);
  benchmark::Shutdown();
  return 0;
}
