#pragma once

// The visibility rule (ours): how many of a track's observations show at least a given share of
// the fruit: the mask area over the disc of the fruit's diameter at the observation's depth.
// A fruit seen only through gaps in the leaves (every mask a sliver of it) has none.

#include <Eigen/Core>
#include <vector>

#include "fusion/observation.h"
#include "geometry/camera_model.h"
#include "tracking/track.h"

namespace orchard::tracking {

// The image an observation's disc is drawn in: the fruit's centre projected into the
// observation's view (`views` in frame order) gives the disc's centre, and only the part of the
// disc inside the image counts. A fruit cut by the image's edge is not hidden there.
struct DiscImage {
  const geometry::CameraModel* camera = nullptr;
  const std::vector<fusion::CameraView>* views = nullptr;
  Eigen::Vector3d centre_map = Eigen::Vector3d::Zero();
};

// Observations without depth (no LiDAR points) never count. With `filled_gap_frames` > 0, the
// frames of a gap of at most that many between two successive well-seen observations count too:
// the fruit was in view on both sides, and the detector missed it. With `image`, each disc is
// clipped to the image (DiscShareInImage); without it, or when the centre does not project, the
// whole disc counts.
int WellSeenObservations(const Track& track, double diameter_m, double fx, double min_fraction,
                         int filled_gap_frames = 0, const DiscImage* image = nullptr);

// The share of the pixels of a disc (centre and radius in pixels) whose centres lie inside a
// width x height image; 1 for a disc under half a pixel whose centre is inside.
double DiscShareInImage(const Eigen::Vector2d& centre, double radius_px, int width, int height);

// `fraction` x the median of `diameters_m` (0 when empty): a floor for the rule's diameter, as a
// fruit seen only in part is sized small from that part and its slivers would look whole.
double DiameterFloor(std::vector<double> diameters_m, double fraction);

}  // namespace orchard::tracking
