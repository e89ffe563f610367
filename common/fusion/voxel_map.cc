#include "fusion/voxel_map.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace orchard::fusion {
namespace {

constexpr int kBits = 21;
constexpr int64_t kBias = int64_t{1} << (kBits - 1);
constexpr uint64_t kMask = (uint64_t{1} << kBits) - 1;

uint64_t Key(int64_t i, int64_t j, int64_t k) {
  return (static_cast<uint64_t>(i + kBias) & kMask) |
         ((static_cast<uint64_t>(j + kBias) & kMask) << kBits) |
         ((static_cast<uint64_t>(k + kBias) & kMask) << (2 * kBits));
}

int64_t Coord(uint64_t key, int axis) {
  return static_cast<int64_t>((key >> (axis * kBits)) & kMask) - kBias;
}

}  // namespace

absl::Status VoxelMapOptions::Validate() const {
  if (!(voxel_size_m > 0.0) || !std::isfinite(voxel_size_m)) {
    return absl::InvalidArgumentError(
        absl::StrCat("voxel_size_m must be positive, got ", voxel_size_m));
  }
  return absl::OkStatus();
}

VoxelMap::VoxelMap(VoxelMapOptions options)
    : options_(options), inv_size_(static_cast<float>(1.0 / options.voxel_size_m)) {}

void VoxelMap::AddPoint(float x, float y, float z) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return;
  const float fi = std::floor(x * inv_size_);
  const float fj = std::floor(y * inv_size_);
  const float fk = std::floor(z * inv_size_);
  constexpr float kLimit = static_cast<float>(kBias - 1);
  if (std::abs(fi) > kLimit || std::abs(fj) > kLimit || std::abs(fk) > kLimit) return;
  Voxel& voxel =
      voxels_[Key(static_cast<int64_t>(fi), static_cast<int64_t>(fj), static_cast<int64_t>(fk))];
  const auto size = static_cast<float>(options_.voxel_size_m);
  voxel.offset_sum += Eigen::Vector3f(x - fi * size, y - fj * size, z - fk * size);
  ++voxel.count;
  ++num_points_;
}

void VoxelMap::Add(const PointCloudView& points) {
  for (size_t i = 0; i < points.size; ++i) AddPoint(points.x[i], points.y[i], points.z[i]);
}

void VoxelMap::Add(const std::vector<Eigen::Vector3f>& points) {
  for (const Eigen::Vector3f& p : points) AddPoint(p.x(), p.y(), p.z());
}

std::vector<Eigen::Vector3f> VoxelMap::Points() const {
  std::vector<Eigen::Vector3f> out;
  out.reserve(voxels_.size());
  const double size = options_.voxel_size_m;
  for (const auto& [key, voxel] : voxels_) {
    const Eigen::Vector3d corner(Coord(key, 0) * size, Coord(key, 1) * size, Coord(key, 2) * size);
    out.push_back((corner + voxel.offset_sum.cast<double>() / voxel.count).cast<float>());
  }
  return out;
}

std::vector<int> VoxelMap::Counts() const {
  std::vector<int> out;
  out.reserve(voxels_.size());
  for (const auto& [key, voxel] : voxels_) out.push_back(voxel.count);
  return out;
}

}  // namespace orchard::fusion
