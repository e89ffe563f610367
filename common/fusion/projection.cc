#include "fusion/projection.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "absl/strings/str_cat.h"

namespace orchard::fusion {
namespace {

constexpr size_t kBlock = 512;

struct Frame {
  float r[9];  // camera_from_map rotation, row-major
  float c[3];  // camera centre in the map frame
};

Frame MakeFrame(const geometry::Pose& camera_from_map) {
  Frame f;
  const Eigen::Matrix3d r = camera_from_map.linear();
  const Eigen::Vector3d c = camera_from_map.inverse().translation();
  for (int i = 0; i < 9; ++i) f.r[i] = static_cast<float>(r(i / 3, i % 3));
  for (int i = 0; i < 3; ++i) f.c[i] = static_cast<float>(c(i));
  return f;
}

// Step 1, per block: camera-frame coordinates and the depth + frustum test (no division), then a
// branch-free compaction of the candidates. Returns the number of candidates written.
size_t CullBlock(const Frame& f, const NormalizedBounds& b, float z_min, float z_max,
                 const float* __restrict x, const float* __restrict y, const float* __restrict z,
                 size_t n, uint32_t first_index, uint32_t* __restrict out_index,
                 float* __restrict out_x, float* __restrict out_y, float* __restrict out_z) {
  alignas(64) float xc[kBlock];
  alignas(64) float yc[kBlock];
  alignas(64) float zc[kBlock];
  alignas(64) int32_t keep[kBlock];
  for (size_t i = 0; i < n; ++i) {
    const float dx = x[i] - f.c[0];
    const float dy = y[i] - f.c[1];
    const float dz = z[i] - f.c[2];
    const float cx = f.r[0] * dx + f.r[1] * dy + f.r[2] * dz;
    const float cy = f.r[3] * dx + f.r[4] * dy + f.r[5] * dz;
    const float cz = f.r[6] * dx + f.r[7] * dy + f.r[8] * dz;
    xc[i] = cx;
    yc[i] = cy;
    zc[i] = cz;
    keep[i] = (cz > z_min) & (cz <= z_max) & (cx >= b.x_min * cz) & (cx <= b.x_max * cz) &
              (cy >= b.y_min * cz) & (cy <= b.y_max * cz);
  }
  // Most points are culled, in long runs (a scan's columns behind the camera): skip empty groups.
  constexpr size_t kGroup = 8;
  for (size_t i = n; i < (n + kGroup - 1) / kGroup * kGroup; ++i) keep[i] = 0;
  size_t k = 0;
  for (size_t g = 0; g < n; g += kGroup) {
    int32_t any = 0;
    for (size_t j = 0; j < kGroup; ++j) any |= keep[g + j];
    if (any == 0) continue;
    const size_t end = std::min(n, g + kGroup);
    for (size_t i = g; i < end; ++i) {
      out_index[k] = first_index + static_cast<uint32_t>(i);
      out_x[k] = xc[i];
      out_y[k] = yc[i];
      out_z[k] = zc[i];
      k += static_cast<size_t>(keep[i]);
    }
  }
  return k;
}

struct Intrinsics {
  float fx, fy, cx, cy, k1, k2, p1, p2;
  float u_min, u_max, v_min, v_max;  // pixel limits of geometry::InImage
};

// Step 2, over the candidates: radtan distortion, pixel, image test; in place.
void DistortBlock(const Intrinsics& k, size_t n, const float* __restrict x,
                  const float* __restrict y, const float* __restrict z, float* __restrict u,
                  float* __restrict v, int32_t* __restrict inside) {
  for (size_t i = 0; i < n; ++i) {
    const float inv_z = 1.0f / z[i];
    const float xn = x[i] * inv_z;
    const float yn = y[i] * inv_z;
    const float xx = xn * xn;
    const float yy = yn * yn;
    const float xy = xn * yn;
    const float r2 = xx + yy;
    const float radial = 1.0f + r2 * (k.k1 + k.k2 * r2);
    const float xd = xn * radial + 2.0f * k.p1 * xy + k.p2 * (r2 + 2.0f * xx);
    const float yd = yn * radial + k.p1 * (r2 + 2.0f * yy) + 2.0f * k.p2 * xy;
    const float pu = k.fx * xd + k.cx;
    const float pv = k.fy * yd + k.cy;
    u[i] = pu;
    v[i] = pv;
    inside[i] = (pu >= k.u_min) & (pu < k.u_max) & (pv >= k.v_min) & (pv < k.v_max);
  }
}

}  // namespace

absl::Status ProjectionOptions::Validate() const {
  if (!(min_depth_m > 0.0) || !(max_depth_m > min_depth_m) || !std::isfinite(max_depth_m)) {
    return absl::InvalidArgumentError(absl::StrCat("need 0 < min_depth_m < max_depth_m, got ",
                                                   min_depth_m, " and ", max_depth_m));
  }
  if (!(frustum_margin_px >= 0.0) || !std::isfinite(frustum_margin_px)) {
    return absl::InvalidArgumentError("frustum_margin_px must be >= 0");
  }
  return absl::OkStatus();
}

NormalizedBounds ImageBounds(const geometry::CameraModel& camera, double margin_px) {
  const double u0 = -0.5 - margin_px;
  const double v0 = -0.5 - margin_px;
  const double u1 = camera.width - 0.5 + margin_px;
  const double v1 = camera.height - 0.5 + margin_px;
  double x_min = INFINITY, x_max = -INFINITY, y_min = INFINITY, y_max = -INFINITY;
  auto add = [&](double u, double v) {
    const Eigen::Vector2d n = geometry::Undistort(
        camera, Eigen::Vector2d((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy));
    x_min = std::min(x_min, n.x());
    x_max = std::max(x_max, n.x());
    y_min = std::min(y_min, n.y());
    y_max = std::max(y_max, n.y());
  };
  constexpr int kSamples = 64;
  for (int i = 0; i <= kSamples; ++i) {
    const double a = static_cast<double>(i) / kSamples;
    add(u0 + a * (u1 - u0), v0);
    add(u0 + a * (u1 - u0), v1);
    add(u0, v0 + a * (v1 - v0));
    add(u1, v0 + a * (v1 - v0));
  }
  return {static_cast<float>(x_min), static_cast<float>(x_max), static_cast<float>(y_min),
          static_cast<float>(y_max)};
}

void ProjectPoints(const geometry::CameraModel& camera, const geometry::Pose& camera_from_map,
                   const PointCloudView& points, const ProjectionOptions& options,
                   ProjectedPoints* out) {
  out->index.clear();
  out->u.clear();
  out->v.clear();
  out->depth.clear();

  const Frame frame = MakeFrame(camera_from_map);
  const NormalizedBounds bounds = ImageBounds(camera, options.frustum_margin_px);
  const auto z_min = static_cast<float>(options.min_depth_m);
  const auto z_max = static_cast<float>(options.max_depth_m);
  const Intrinsics k{static_cast<float>(camera.fx),
                     static_cast<float>(camera.fy),
                     static_cast<float>(camera.cx),
                     static_cast<float>(camera.cy),
                     static_cast<float>(camera.k1),
                     static_cast<float>(camera.k2),
                     static_cast<float>(camera.p1),
                     static_cast<float>(camera.p2),
                     -0.5f,
                     static_cast<float>(camera.width) - 0.5f,
                     -0.5f,
                     static_cast<float>(camera.height) - 0.5f};

  alignas(64) uint32_t index[kBlock];
  alignas(64) float xc[kBlock];
  alignas(64) float yc[kBlock];
  alignas(64) float zc[kBlock];
  alignas(64) float u[kBlock];
  alignas(64) float v[kBlock];
  alignas(64) int32_t inside[kBlock];
  for (size_t begin = 0; begin < points.size; begin += kBlock) {
    const size_t m = std::min(kBlock, points.size - begin);
    const size_t c =
        CullBlock(frame, bounds, z_min, z_max, points.x + begin, points.y + begin, points.z + begin,
                  m, static_cast<uint32_t>(begin), index, xc, yc, zc);
    if (c == 0) continue;
    DistortBlock(k, c, xc, yc, zc, u, v, inside);
    const size_t kept = out->size();
    out->index.resize(kept + c);
    out->u.resize(kept + c);
    out->v.resize(kept + c);
    out->depth.resize(kept + c);
    size_t w = kept;
    for (size_t i = 0; i < c; ++i) {
      out->index[w] = index[i];
      out->u[w] = u[i];
      out->v[w] = v[i];
      out->depth[w] = zc[i];
      w += static_cast<size_t>(inside[i]);
    }
    out->index.resize(w);
    out->u.resize(w);
    out->v.resize(w);
    out->depth.resize(w);
  }
}

ProjectedPoints ProjectPoints(const geometry::CameraModel& camera,
                              const geometry::Pose& camera_from_map, const PointCloudView& points,
                              const ProjectionOptions& options) {
  ProjectedPoints out;
  ProjectPoints(camera, camera_from_map, points, options, &out);
  return out;
}

}  // namespace orchard::fusion
