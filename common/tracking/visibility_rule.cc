#include "tracking/visibility_rule.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "common/base/median.h"

namespace orchard::tracking {
namespace {

// The disc's share inside the image in the observation's view; 1 when it cannot be drawn.
double ShareInImage(const DiscImage& image, const fusion::Observation& o, double radius_px) {
  const std::vector<fusion::CameraView>& views = *image.views;
  const auto view =
      std::lower_bound(views.begin(), views.end(), o.frame,
                       [](const fusion::CameraView& v, int64_t frame) { return v.frame < frame; });
  if (view == views.end() || view->frame != o.frame) return 1.0;
  const std::optional<Eigen::Vector2d> centre =
      geometry::Project(*image.camera, view->map_from_camera.inverse() * image.centre_map);
  if (!centre) return 1.0;
  return DiscShareInImage(*centre, radius_px, image.camera->width, image.camera->height);
}

}  // namespace

double DiscShareInImage(const Eigen::Vector2d& centre, double radius_px, int width, int height) {
  const double r2 = radius_px * radius_px;
  int64_t all = 0, inside = 0;
  const int y0 = static_cast<int>(std::ceil(centre.y() - radius_px));
  const int y1 = static_cast<int>(std::floor(centre.y() + radius_px));
  for (int y = y0; y <= y1; ++y) {
    const double dy = y - centre.y();
    const double half = std::sqrt(std::max(0.0, r2 - dy * dy));
    const int x0 = static_cast<int>(std::ceil(centre.x() - half));
    const int x1 = static_cast<int>(std::floor(centre.x() + half));
    if (x1 < x0) continue;
    all += x1 - x0 + 1;
    if (y < 0 || y >= height) continue;
    const int cx0 = std::max(x0, 0), cx1 = std::min(x1, width - 1);
    if (cx1 >= cx0) inside += cx1 - cx0 + 1;
  }
  if (all == 0) {
    const bool in = centre.x() >= -0.5 && centre.y() >= -0.5 && centre.x() < width - 0.5 &&
                    centre.y() < height - 0.5;
    return in ? 1.0 : 0.0;
  }
  return static_cast<double>(inside) / static_cast<double>(all);
}

int WellSeenObservations(const Track& track, double diameter_m, double fx, double min_fraction,
                         int filled_gap_frames, const DiscImage* image) {
  constexpr double kPi = 3.14159265358979323846;
  int count = 0;
  const fusion::Observation* previous = nullptr;  // the last observation, when well seen
  for (const fusion::Observation& o : track.observations) {
    const double radius_px = o.depth_m > 0.0 ? 0.5 * fx * diameter_m / o.depth_m : 0.0;
    const double share =
        image != nullptr && o.depth_m > 0.0 ? ShareInImage(*image, o, radius_px) : 1.0;
    const bool well =
        o.depth_m > 0.0 && o.area_px >= min_fraction * share * kPi * radius_px * radius_px;
    if (well) {
      ++count;
      if (previous != nullptr) {
        const int64_t gap = o.frame - previous->frame - 1;
        if (gap > 0 && gap <= filled_gap_frames) count += static_cast<int>(gap);
      }
    }
    previous = well ? &o : nullptr;
  }
  return count;
}

double DiameterFloor(std::vector<double> diameters_m, double fraction) {
  return fraction * UpperMedian(std::move(diameters_m));
}

}  // namespace orchard::tracking
