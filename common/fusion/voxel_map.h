#pragma once

// A streaming voxel-downsampled map of every scan (map frame): memory grows with the mapped
// volume, not with the bag length.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "fusion/point_cloud.h"

namespace orchard::fusion {

struct VoxelMapOptions {
  double voxel_size_m = 0.05;

  absl::Status Validate() const;
};

class VoxelMap {
 public:
  // Options must be valid (Validate()).
  explicit VoxelMap(VoxelMapOptions options = {});

  void Add(const PointCloudView& points);
  void Add(const std::vector<Eigen::Vector3f>& points);

  size_t size() const { return voxels_.size(); }
  // Points added in all.
  int64_t num_points() const { return num_points_; }
  // Centroid of each voxel's points (unspecified order).
  std::vector<Eigen::Vector3f> Points() const;
  // Same order as Points(): how many points each voxel holds.
  std::vector<int> Counts() const;

 private:
  struct Voxel {
    Eigen::Vector3f offset_sum = Eigen::Vector3f::Zero();  // from the voxel's corner
    int count = 0;
  };

  void AddPoint(float x, float y, float z);

  VoxelMapOptions options_;
  float inv_size_;
  absl::flat_hash_map<uint64_t, Voxel> voxels_;
  int64_t num_points_ = 0;
};

}  // namespace orchard::fusion
