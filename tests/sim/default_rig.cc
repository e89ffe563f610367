#include "default_rig.h"

namespace orchard::sim {

geometry::RigCalibration DefaultRig() {
  geometry::RigCalibration rig;
  rig.camera.width = 2448;
  rig.camera.height = 2048;
  rig.camera.fx = 1421.75;
  rig.camera.fy = 1421.15;
  rig.camera.cx = 1251.88;
  rig.camera.cy = 1037.39;
  rig.camera.k1 = -0.0233;
  rig.camera.k2 = 0.0227;
  rig.camera.p1 = -0.0011;
  rig.camera.p2 = -0.0021;
  rig.body_from_camera =
      geometry::MakePose({0.11506135, -0.04801469, -0.08219188},
                         Eigen::Quaterniond(-0.0005755, 0.7063663, -0.0005764, 0.707846));
  rig.body_from_lidar = geometry::Pose::Identity();
  return rig;
}

}  // namespace orchard::sim
