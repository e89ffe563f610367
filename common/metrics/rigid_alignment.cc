#include "metrics/rigid_alignment.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace orchard::metrics {

absl::StatusOr<RigidFit> FitRigidTransform(const std::vector<Eigen::Vector3d>& source,
                                           const std::vector<Eigen::Vector3d>& target,
                                           double min_spread_m) {
  if (source.size() != target.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "rigid fit: ", source.size(), " source points but ", target.size(), " target points"));
  }
  if (source.empty()) return absl::InvalidArgumentError("rigid fit: no point pairs");
  const int n = static_cast<int>(source.size());
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (int i = 0; i < n; ++i) {
    src.col(i) = source[i];
    dst.col(i) = target[i];
  }
  RigidFit fit;
  fit.pairs = n;
  const Eigen::Vector3d src_mean = src.rowwise().mean();
  const Eigen::Matrix3Xd centred = src.colwise() - src_mean;
  const Eigen::Matrix3d covariance = centred * centred.transpose() / n;
  // Eigenvalues in increasing order: [1] is the second largest spread.
  const Eigen::Vector3d spread =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance, Eigen::EigenvaluesOnly)
          .eigenvalues();
  fit.rotation_fitted = n >= 3 && spread(1) >= min_spread_m * min_spread_m;
  if (fit.rotation_fitted) {
    fit.target_from_source.matrix() = Eigen::umeyama(src, dst, /*with_scaling=*/false);
  } else {
    fit.target_from_source.translation() = dst.rowwise().mean() - src_mean;
  }
  double squares = 0.0;
  for (int i = 0; i < n; ++i)
    squares += (dst.col(i) - fit.target_from_source * src.col(i)).squaredNorm();
  fit.rms_m = std::sqrt(squares / n);
  return fit;
}

}  // namespace orchard::metrics
