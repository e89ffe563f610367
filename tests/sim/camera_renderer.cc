#include "camera_renderer.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "random.h"

namespace orchard::sim {
namespace {

double ValueNoise(double x, double y, uint64_t salt) {
  const double fx = std::floor(x);
  const double fy = std::floor(y);
  const double tx = x - fx;
  const double ty = y - fy;
  const uint64_t base = salt * 0x9e3779b97f4a7c15ULL;
  const auto corner = [&](double dx, double dy) {
    const uint64_t ix = static_cast<uint64_t>(static_cast<int64_t>(fx + dx));
    const uint64_t iy = static_cast<uint64_t>(static_cast<int64_t>(fy + dy));
    return HashUniform(base ^ (ix * 0xc2b2ae3d27d4eb4fULL) ^ (iy * 0x165667b19e3779f9ULL));
  };
  const double sx = tx * tx * (3 - 2 * tx);
  const double sy = ty * ty * (3 - 2 * ty);
  const double top = corner(0, 0) + sx * (corner(1, 0) - corner(0, 0));
  const double bottom = corner(0, 1) + sx * (corner(1, 1) - corner(0, 1));
  return top + sy * (bottom - top);
}

double Pow32(double x) {
  x *= x;
  x *= x;
  x *= x;
  x *= x;
  return x * x;
}

// sRGB-like encoding of linear values in [0, 1], by table.
const std::vector<float>& GammaTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(4097);
    for (size_t i = 0; i < t.size(); ++i) t[i] = 255.0f * std::pow(i / 4096.0f, 1.0f / 2.2f);
    return t;
  }();
  return table;
}

Eigen::Vector3d Mix(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double w) {
  return a + w * (b - a);
}

}  // namespace

CameraRenderer::CameraRenderer(const geometry::CameraModel& camera, const SimKnobs& knobs,
                               const OrchardModel& model, const SessionWorld& world,
                               const Lighting& light)
    : camera_(camera), knobs_(knobs), model_(model), world_(world), light_(light) {
  rays_.resize(static_cast<size_t>(camera.width) * camera.height);
  tbb::parallel_for(0, camera.height, [&](int y) {
    for (int x = 0; x < camera.width; ++x) {
      rays_[static_cast<size_t>(y) * camera.width + x] =
          geometry::Unproject(camera, Eigen::Vector2d(x, y));
    }
  });
}

bool CameraRenderer::InsideCanopy(const Eigen::Vector3d& q) const {
  const int rows = static_cast<int>(knobs_.rows);
  const int per_row = static_cast<int>(knobs_.trees_per_row);
  const int r =
      std::clamp(static_cast<int>(std::lround(q.y() / knobs_.row_spacing_m)), 0, rows - 1);
  const int i =
      std::clamp(static_cast<int>(std::lround(q.x() / knobs_.tree_spacing_m)), 0, per_row - 1);
  const double profile = CanopyProfile(knobs_, q.z());
  if (profile <= 0.0) return false;
  for (int di = -1; di <= 1; ++di) {
    const int j = i + di;
    if (j < 0 || j >= per_row) continue;
    const TreeSpec& tree = model_.trees[static_cast<size_t>(r) * per_row + j];
    const double R = tree.canopy_radius_m * profile;
    const double dx = (q.x() - tree.base.x()) / R;
    const double dy = (q.y() - tree.base.y()) / (0.75 * R);
    if (dx * dx + dy * dy <= 1.0) return true;
  }
  return false;
}

double CameraRenderer::SunVisibility(const Eigen::Vector3d& point) const {
  constexpr int kSteps = 6;
  constexpr double kStep = 0.2;
  int inside = 0;
  for (int s = 1; s <= kSteps; ++s) {
    const Eigen::Vector3d q = point + (s * kStep) * light_.sun_direction;
    if (q.z() > knobs_.canopy_top_m) break;
    inside += InsideCanopy(q) ? 1 : 0;
  }
  const double optical_depth = 2.2 * world_.leaf_density * inside * kStep;
  const double dapple = 0.75 + 0.5 * ValueNoise(point.x() * 12.0 + point.z() * 7.0,
                                                point.y() * 12.0 - point.z() * 5.0, 77);
  const double transmitted =
      std::clamp(std::exp(-optical_depth) * (inside > 0 ? dapple : 1.0), 0.0, 1.0);
  return 1.0 - light_.shadow_strength * (1.0 - transmitted);
}

Eigen::Vector3d CameraRenderer::Shade(const Hit& hit, const Eigen::Vector3d& point,
                                      const Eigen::Vector3d& ray, uint64_t pixel_key) const {
  const Eigen::Vector3d& sun = light_.sun_direction;
  if (hit.material == Material::kNone) {
    const double e = std::clamp(ray.z() / 0.6, 0.0, 1.0);
    const double glow = Pow32(std::max(0.0, ray.dot(sun)));
    return Mix({0.78, 0.84, 0.90}, {0.32, 0.52, 0.88}, e) + Eigen::Vector3d(1, 0.95, 0.8) * glow;
  }
  Eigen::Vector3d albedo;
  double specular = 0.0;
  double lambert = std::max(0.0, hit.normal.dot(sun));
  switch (hit.material) {
    case Material::kGround: {
      const double n = 0.65 * ValueNoise(point.x() * 1.5, point.y() * 1.5, 11) +
                       0.35 * ValueNoise(point.x() * 9.0, point.y() * 9.0, 12);
      albedo = Mix({0.11, 0.20, 0.05}, {0.24, 0.18, 0.11}, std::clamp(1.6 * n - 0.4, 0.0, 1.0));
      break;
    }
    case Material::kWood: {
      const double n = ValueNoise(point.z() * 25.0, std::atan2(point.y(), point.x()) * 8.0, 21);
      albedo = Eigen::Vector3d(0.20, 0.14, 0.09) * (0.7 + 0.5 * n);
      break;
    }
    case Material::kPost:
      albedo = {0.42, 0.42, 0.40};
      break;
    case Material::kWire:
      albedo = {0.30, 0.30, 0.30};
      break;
    case Material::kLeaf: {
      const LeafSpec& leaf = model_.leaves[world_.scene.discs[hit.index].leaf];
      albedo = leaf.color.cast<double>();
      if (hit.normal.dot(sun) < 0.0) {
        lambert = 0.35 * std::abs(hit.normal.dot(sun));  // light through the leaf
        albedo = albedo.cwiseProduct(Eigen::Vector3d(1.25, 1.35, 0.8));
      }
      break;
    }
    case Material::kFruit: {
      const int f = world_.scene.spheres[hit.index].fruit;
      const FruitSpec& spec = model_.fruits[f];
      const FruitState& state = world_.fruits[f];
      const Eigen::Vector3d green =
          Eigen::Vector3d(0.30, 0.46, 0.07) + spec.hue_shift * Eigen::Vector3d(0.06, 0.03, 0.0);
      const Eigen::Vector3d red =
          Eigen::Vector3d(0.42, 0.035, 0.04) + spec.hue_shift * Eigen::Vector3d(0.05, 0.02, 0.0);
      const double blush = std::max(0.0, hit.normal.dot(spec.blush_direction));
      const double streak = ValueNoise(hit.normal.x() * 6 + hit.normal.z() * 2,
                                       hit.normal.y() * 6 - hit.normal.z() * 3, f);
      const double w = std::clamp(state.red * (0.5 + 0.8 * blush + 0.3 * streak), 0.0, 1.0);
      albedo = Mix(green, red, w);
      const Eigen::Vector3d half = (sun - ray).normalized();
      const double c = std::max(0.0, hit.normal.dot(half));
      specular = 0.22 * Pow32(c) * c * c * c * c * c * c * c * c;
      break;
    }
    default:
      albedo = {0.5, 0.5, 0.5};
  }
  const double visibility = point.z() < knobs_.canopy_top_m + 0.1 ? SunVisibility(point) : 1.0;
  const double ambient =
      0.32 * (0.6 + 0.4 * std::clamp(hit.normal.z() + 0.5, 0.0, 1.0)) * (0.55 + 0.45 * visibility);
  const double grain = 1.0 + 0.06 * (HashUniform(pixel_key) - 0.5);
  return albedo * (ambient + 0.95 * lambert * visibility) * grain +
         Eigen::Vector3d::Constant(specular * visibility);
}

CameraFrame CameraRenderer::Render(const RayCaster& caster, const geometry::Pose& world_from_camera,
                                   const geometry::Pose& exposure_start,
                                   const geometry::Pose& exposure_end, uint64_t noise_key) const {
  const int w = camera_.width;
  const int h = camera_.height;
  CameraFrame frame;
  frame.rgb.create(h, w, CV_8UC3);
  frame.fruit_labels.create(h, w, CV_32S);
  frame.materials.create(h, w, CV_8U);
  const Eigen::Matrix3d rotation = world_from_camera.linear();
  const Eigen::Vector3d origin = world_from_camera.translation();
  const double gain = light_.brightness;
  const std::vector<float>& gamma = GammaTable();
  tbb::parallel_for(0, h, [&](int y) {
    auto* rgb = frame.rgb.ptr<cv::Vec3b>(y);
    auto* labels = frame.fruit_labels.ptr<int32_t>(y);
    auto* materials = frame.materials.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const Eigen::Vector3d ray = rotation * rays_[i];
      const Hit hit = caster.Cast(origin, ray);
      const uint64_t key = HashKey(noise_key, i);
      const Eigen::Vector3d point = origin + (std::isfinite(hit.t) ? hit.t : 0.0) * ray;
      const Eigen::Vector3d linear =
          Shade(hit, point, ray, key).cwiseProduct(light_.white_balance) * gain;
      for (int c = 0; c < 3; ++c) {
        const int level = static_cast<int>(std::clamp(linear[c], 0.0, 1.0) * 4096.0);
        const double srgb = gamma[level] + knobs_.camera_noise_dn * HashNormalFast(key + 1 + c);
        rgb[x][c] = static_cast<uint8_t>(std::clamp(std::lround(srgb), 0L, 255L));
      }
      labels[x] = hit.material == Material::kFruit ? world_.scene.spheres[hit.index].fruit : -1;
      materials[x] = static_cast<uint8_t>(hit.material);
    }
  });
  if (knobs_.camera_motion_blur > 0) {
    const Eigen::Vector3d target = world_from_camera * Eigen::Vector3d(0, 0, 2.0);
    const auto a = geometry::Project(camera_, exposure_start.inverse() * target);
    const auto b = geometry::Project(camera_, exposure_end.inverse() * target);
    if (a && b) {
      const Eigen::Vector2d motion = *b - *a;
      const int length = static_cast<int>(std::ceil(motion.norm()));
      if (length >= 2) {
        const int size = 2 * length + 1;
        cv::Mat kernel = cv::Mat::zeros(size, size, CV_32F);
        const Eigen::Vector2d u = motion.normalized();
        for (int s = 0; s <= 4 * length; ++s) {
          const double t = -0.5 + s / (4.0 * length);
          const int kx = static_cast<int>(std::lround(length + t * motion.norm() * u.x()));
          const int ky = static_cast<int>(std::lround(length + t * motion.norm() * u.y()));
          kernel.at<float>(ky, kx) += 1.0f;
        }
        kernel /= cv::sum(kernel)[0];
        cv::filter2D(frame.rgb, frame.rgb, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
      }
    }
  }
  CountViews(world_from_camera, frame);
  return frame;
}

void CameraRenderer::CountViews(const geometry::Pose& world_from_camera, CameraFrame& frame) const {
  const geometry::Pose camera_from_world = world_from_camera.inverse();
  const Eigen::Vector3d origin = world_from_camera.translation();
  const Eigen::Matrix3d rotation = world_from_camera.linear();
  for (size_t f = 0; f < world_.fruits.size(); ++f) {
    const FruitState& state = world_.fruits[f];
    if (!state.present) continue;
    const Eigen::Vector3d c = camera_from_world * state.center;
    const double radius = 0.5 * state.diameter_m;
    if (c.z() < radius + 0.05) continue;
    const auto px = geometry::Project(camera_, c);
    if (!px) continue;
    const double r_px = 1.6 * camera_.fx * radius / c.z() + 2.0;
    const int x0 = std::max(0, static_cast<int>(std::floor(px->x() - r_px)));
    const int x1 = std::min(camera_.width - 1, static_cast<int>(std::ceil(px->x() + r_px)));
    const int y0 = std::max(0, static_cast<int>(std::floor(px->y() - r_px)));
    const int y1 = std::min(camera_.height - 1, static_cast<int>(std::ceil(px->y() + r_px)));
    if (x0 > x1 || y0 > y1) continue;
    FruitView view;
    view.fruit = static_cast<int>(f);
    view.center_px = *px;
    view.depth_m = c.z();
    for (int y = y0; y <= y1; ++y) {
      const auto* labels = frame.fruit_labels.ptr<int32_t>(y);
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector3d ray = rotation * rays_[static_cast<size_t>(y) * camera_.width + x];
        const Eigen::Vector3d oc = origin - state.center;
        const double b = oc.dot(ray);
        if (b * b - (oc.squaredNorm() - radius * radius) >= 0.0 && b < 0.0) ++view.full_px;
        if (labels[x] == view.fruit) ++view.visible_px;
      }
    }
    if (view.full_px > 0) frame.views.push_back(view);
  }
}

}  // namespace orchard::sim
