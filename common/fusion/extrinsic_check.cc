#include "fusion/extrinsic_check.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace orchard::fusion {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr int kTilePx = 32;
constexpr uint8_t kInMask = 1;
constexpr uint8_t kInRing = 2;

struct FloatCamera {
  float fx, fy, cx, cy, k1, k2, p1, p2;
};

FloatCamera ToFloat(const geometry::CameraModel& c) {
  return {static_cast<float>(c.fx), static_cast<float>(c.fy), static_cast<float>(c.cx),
          static_cast<float>(c.cy), static_cast<float>(c.k1), static_cast<float>(c.k2),
          static_cast<float>(c.p1), static_cast<float>(c.p2)};
}

// geometry::Project in float, rounded to the pixel as FuseFrame rounds.
bool PixelOf(const FloatCamera& c, const Eigen::Vector3f& p, int* px, int* py) {
  if (p.z() <= 1e-3f) return false;
  const float x = p.x() / p.z(), y = p.y() / p.z();
  const float r2 = x * x + y * y;
  const float radial = 1.0f + c.k1 * r2 + c.k2 * r2 * r2;
  const float xd = x * radial + 2.0f * c.p1 * x * y + c.p2 * (r2 + 2.0f * x * x);
  const float yd = y * radial + c.p1 * (r2 + 2.0f * y * y) + 2.0f * c.p2 * x * y;
  *px = static_cast<int>(std::floor(c.fx * xd + c.cx + 0.5f));
  *py = static_cast<int>(std::floor(c.fy * yd + c.cy + 0.5f));
  return true;
}

// The largest pixel shift a turn of `angle_rad` about any camera axis makes in the image.
int MaxShiftPx(const geometry::CameraModel& camera, double angle_rad) {
  const double half_diagonal = 0.5 * std::hypot(camera.width, camera.height);
  const double f = std::max(camera.fx, camera.fy);
  return static_cast<int>(std::ceil(angle_rad * std::max(f * 1.1, half_diagonal))) + 2;
}

// The pixel shift a camera shift of `shift_m` makes at the nearest depth that matters (points
// nearer than that may leave the kept reach).
int ShiftPx(const geometry::CameraModel& camera, double shift_m) {
  constexpr double kNearM = 1.0;
  return static_cast<int>(std::ceil(std::max(camera.fx, camera.fy) * shift_m / kNearM));
}

std::vector<ExtrinsicMaskSample> SampleMasks(const geometry::CameraModel& camera,
                                             const CameraView& view,
                                             const ProjectedPoints& projected,
                                             const PointCloudView& points,
                                             const std::vector<segmentation::Instance>& instances,
                                             const ExtrinsicCheckOptions& options) {
  const cv::Rect image(0, 0, camera.width, camera.height);
  cv::Mat any_mask(camera.height, camera.width, CV_8UC1, cv::Scalar(0));
  for (const segmentation::Instance& in : instances) {
    const cv::Rect box = in.box & image;
    if (box.area() == 0 || in.mask.size() != in.box.size()) continue;
    cv::Mat dst = any_mask(box);
    cv::bitwise_or(
        dst, in.mask(cv::Rect(box.x - in.box.x, box.y - in.box.y, box.width, box.height)), dst);
  }
  constexpr double kFastWalkMps = 1.0;  // the time offset's reach assumes no faster camera
  const int shift = MaxShiftPx(camera, std::sqrt(3.0) * options.max_angle_deg * kDegToRad) +
                    ShiftPx(camera, std::sqrt(2.0) * options.max_shift_m +
                                        kFastWalkMps * options.max_time_offset_s);
  const int pad = options.ring_px + shift;
  const cv::Mat ring_kernel = cv::getStructuringElement(
      cv::MORPH_ELLIPSE, cv::Size(2 * options.ring_px + 1, 2 * options.ring_px + 1));

  std::vector<ExtrinsicMaskSample> samples;
  std::vector<cv::Mat> reach;  // per sample: pixels within the largest shift of mask or ring
  for (const segmentation::Instance& in : instances) {
    if (in.area_px < options.min_mask_px || in.mask.size() != in.box.size()) continue;
    const cv::Rect area(in.box.x - pad, in.box.y - pad, in.box.width + 2 * pad,
                        in.box.height + 2 * pad);
    if ((area & image) != area) continue;  // at the image border: a turn would cut the ring
    ExtrinsicMaskSample s;
    s.area = area;
    s.area_px = in.area_px;
    s.classes = cv::Mat(area.size(), CV_8UC1, cv::Scalar(0));
    const cv::Rect inner(pad, pad, in.box.width, in.box.height);
    in.mask.copyTo(s.classes(inner));
    cv::Mat dilated;
    cv::dilate(s.classes, dilated, ring_kernel);
    for (int y = 0; y < area.height; ++y) {
      uint8_t* c = s.classes.ptr<uint8_t>(y);
      const uint8_t* d = dilated.ptr<uint8_t>(y);
      const uint8_t* other = any_mask.ptr<uint8_t>(area.y + y) + area.x;
      for (int x = 0; x < area.width; ++x) {
        if (c[x] != 0) {
          c[x] = kInMask;
        } else if (d[x] != 0 && other[x] == 0) {
          c[x] = kInRing;
        }
      }
    }
    cv::Mat outside = s.classes == 0, distance;
    cv::distanceTransform(outside, distance, cv::DIST_L2, 3);
    reach.push_back(distance <= shift);
    samples.push_back(std::move(s));
  }
  if (samples.empty()) return samples;

  const int tiles_x = (camera.width + kTilePx - 1) / kTilePx;
  const int tiles_y = (camera.height + kTilePx - 1) / kTilePx;
  std::vector<std::vector<int>> tile_samples(static_cast<size_t>(tiles_x) * tiles_y);
  for (int k = 0; k < static_cast<int>(samples.size()); ++k) {
    const cv::Rect& a = samples[k].area;
    for (int ty = a.y / kTilePx; ty <= (a.y + a.height - 1) / kTilePx; ++ty) {
      for (int tx = a.x / kTilePx; tx <= (a.x + a.width - 1) / kTilePx; ++tx) {
        tile_samples[ty * tiles_x + tx].push_back(k);
      }
    }
  }
  const Eigen::Isometry3f camera_from_map = view.map_from_camera.inverse().cast<float>();
  for (size_t i = 0; i < projected.size(); ++i) {
    const int x = static_cast<int>(std::floor(projected.u[i] + 0.5f));
    const int y = static_cast<int>(std::floor(projected.v[i] + 0.5f));
    if (x < 0 || y < 0 || x >= camera.width || y >= camera.height) continue;
    for (int k : tile_samples[(y / kTilePx) * tiles_x + x / kTilePx]) {
      const cv::Rect& a = samples[k].area;
      if (!a.contains(cv::Point(x, y)) || reach[k].at<uint8_t>(y - a.y, x - a.x) == 0) continue;
      const uint32_t j = projected.index[i];
      samples[k].points.push_back(camera_from_map *
                                  Eigen::Vector3f(points.x[j], points.y[j], points.z[j]));
    }
  }
  for (ExtrinsicMaskSample& s : samples) {
    const size_t n = s.points.size();
    const size_t cap = static_cast<size_t>(options.max_points_per_mask);
    if (n <= cap) continue;
    std::vector<Eigen::Vector3f> thinned;
    thinned.reserve(cap);
    for (size_t k = 0; k < cap; ++k) thinned.push_back(s.points[k * n / cap]);
    s.points = std::move(thinned);
  }
  return samples;
}

// MaskRingContrast, sorting `ring` in place.
double ContrastInPlace(const std::vector<float>& in, std::vector<float>* ring, double margin,
                       int min_points) {
  const auto min_n = static_cast<size_t>(min_points);
  if (in.size() < min_n || ring->size() < min_n) return -1.0;
  std::sort(ring->begin(), ring->end());
  const auto m = static_cast<float>(margin);
  size_t behind = 0;
  for (float d : in) {
    behind +=
        static_cast<size_t>(ring->end() - std::upper_bound(ring->begin(), ring->end(), d + m));
  }
  return static_cast<double>(behind) /
         (static_cast<double>(in.size()) * static_cast<double>(ring->size()));
}

// The contrast of one mask with its points moved into the corrected camera: q = a p + b.
double ScoreTurn(const FloatCamera& camera, const ExtrinsicMaskSample& s, const Eigen::Matrix3f& a,
                 const Eigen::Vector3f& b, const ExtrinsicCheckOptions& options,
                 std::vector<float>* in, std::vector<float>* ring) {
  in->clear();
  ring->clear();
  for (const Eigen::Vector3f& p : s.points) {
    const Eigen::Vector3f q = a * p + b;
    int x = 0, y = 0;
    if (!PixelOf(camera, q, &x, &y)) continue;
    x -= s.area.x;
    y -= s.area.y;
    if (x < 0 || y < 0 || x >= s.area.width || y >= s.area.height) continue;
    const uint8_t c = s.classes.at<uint8_t>(y, x);
    if (c == kInMask) in->push_back(q.z());
    if (c == kInRing) ring->push_back(q.z());
  }
  return ContrastInPlace(*in, ring, options.depth_margin_m, options.min_points);
}

}  // namespace

absl::Status ExtrinsicCheckOptions::Validate() const {
  if (every_n_frames < 1) return absl::InvalidArgumentError("every_n_frames must be >= 1");
  if (max_masks < 1) return absl::InvalidArgumentError("max_masks must be >= 1");
  if (!(early_fraction >= 0.0 && early_fraction < 1.0)) {
    return absl::InvalidArgumentError("early_fraction must be in [0, 1)");
  }
  if (block_frames < 1) return absl::InvalidArgumentError("block_frames must be >= 1");
  if (!(min_area_quantile >= 0.0 && min_area_quantile < 1.0)) {
    return absl::InvalidArgumentError("min_area_quantile must be in [0, 1)");
  }
  if (!(final_step_deg > 0.0) || !(initial_step_deg >= final_step_deg) ||
      !(max_angle_deg >= initial_step_deg) || max_angle_deg > 5.0) {
    return absl::InvalidArgumentError(
        "need 0 < final_step_deg <= initial_step_deg <= max_angle_deg <= 5");
  }
  if (ring_px < 1 || ring_px > 50) return absl::InvalidArgumentError("ring_px must be in [1, 50]");
  if (min_mask_px < 1) return absl::InvalidArgumentError("min_mask_px must be >= 1");
  if (min_points < 1) return absl::InvalidArgumentError("min_points must be >= 1");
  if (max_points_per_mask < 2 * min_points) {
    return absl::InvalidArgumentError("max_points_per_mask must be >= 2 x min_points");
  }
  if (!(depth_margin_m >= 0.0)) return absl::InvalidArgumentError("depth_margin_m must be >= 0");
  if (!(profile_step_deg >= 0.0)) {
    return absl::InvalidArgumentError("profile_step_deg must be >= 0");
  }
  if (!(warn_angle_deg > 0.0)) return absl::InvalidArgumentError("warn_angle_deg must be > 0");
  if (!(max_shift_m >= 0.0 && max_shift_m <= 0.2)) {
    return absl::InvalidArgumentError("max_shift_m must be in [0, 0.2]");
  }
  if (!(shift_step_m_per_deg > 0.0)) {
    return absl::InvalidArgumentError("shift_step_m_per_deg must be > 0");
  }
  if (!(warn_shift_m > 0.0)) return absl::InvalidArgumentError("warn_shift_m must be > 0");
  if (!(max_time_offset_s >= 0.0 && max_time_offset_s <= 0.5)) {
    return absl::InvalidArgumentError("max_time_offset_s must be in [0, 0.5]");
  }
  if (!(time_step_s_per_deg > 0.0)) {
    return absl::InvalidArgumentError("time_step_s_per_deg must be > 0");
  }
  if (!(warn_time_offset_s > 0.0)) {
    return absl::InvalidArgumentError("warn_time_offset_s must be > 0");
  }
  if (!(min_z > 0.0)) return absl::InvalidArgumentError("min_z must be > 0");
  if (min_masks < 1) return absl::InvalidArgumentError("min_masks must be >= 1");
  if (threads < 1 || threads > 64) return absl::InvalidArgumentError("threads must be in 1..64");
  return absl::OkStatus();
}

double MaskRingContrast(std::vector<float> mask_depths, std::vector<float> ring_depths,
                        double margin, int min_points) {
  return ContrastInPlace(mask_depths, &ring_depths, margin, min_points);
}

ExtrinsicCheck::ExtrinsicCheck(ExtrinsicCheckOptions options) : options_(std::move(options)) {}

bool ExtrinsicCheck::Wants(int64_t frame_number) const {
  return options_.enabled &&
         frame_number % (static_cast<int64_t>(options_.every_n_frames) * stride_) == 0;
}

void ExtrinsicCheck::AddFrame(const geometry::CameraModel& camera, const CameraView& view,
                              const ProjectedPoints& projected, const PointCloudView& points,
                              const std::vector<segmentation::Instance>& instances,
                              const CameraMotion& motion) {
  if (!camera_) camera_ = camera;
  std::vector<ExtrinsicMaskSample> samples =
      SampleMasks(camera, view, projected, points, instances, options_);
  for (ExtrinsicMaskSample& s : samples) s.motion = motion;
  const FloatCamera fcam = ToFloat(camera);
  std::vector<float> in, ring;
  bool kept = false;
  for (ExtrinsicMaskSample& s : samples) {
    if (ScoreTurn(fcam, s, Eigen::Matrix3f::Identity(), Eigen::Vector3f::Zero(), options_, &in,
                  &ring) < 0.0) {
      continue;
    }
    s.frame = frames_;
    masks_.push_back(std::move(s));
    kept = true;
  }
  if (kept) ++frames_;
  if (static_cast<int>(masks_.size()) > options_.max_masks) Thin();
}

// Drops every other kept frame and doubles the stride, so the kept frames span the session.
void ExtrinsicCheck::Thin() {
  std::vector<ExtrinsicMaskSample> kept;
  for (ExtrinsicMaskSample& s : masks_) {
    if (s.frame % 2 != 0) continue;
    s.frame /= 2;
    kept.push_back(std::move(s));
  }
  masks_ = std::move(kept);
  frames_ = (frames_ + 1) / 2;
  stride_ *= 2;
}

double ExtrinsicCheck::Score(const ExtrinsicCorrection& correction,
                             std::vector<double>* per_block) const {
  if (masks_.empty() || !camera_) return 0.0;
  const Eigen::Vector3d w = correction.turn_deg * kDegToRad;
  Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();
  if (w.norm() > 0.0) turn = Eigen::AngleAxisd(w.norm(), w.normalized()).matrix();
  const double dt = correction.time_offset_s;
  // The true camera: stated(stamp - dt) x [turn | shift], stated(stamp - dt) = stated(stamp) x
  // [exp(-w dt) | -v dt] to first order. A stated-frame point p is then
  // turn^T (exp(w dt) (p + v dt) - shift) there.
  auto affine = [&](const CameraMotion& m, Eigen::Matrix3f* a, Eigen::Vector3f* b) {
    Eigen::Matrix3d back = Eigen::Matrix3d::Identity();
    const Eigen::Vector3d r = m.angular_velocity * dt;
    if (r.norm() > 0.0) back = Eigen::AngleAxisd(r.norm(), r.normalized()).matrix();
    *a = (turn.transpose() * back).cast<float>();
    *b = (turn.transpose() * (back * (m.velocity * dt) - correction.shift_m)).cast<float>();
  };
  const FloatCamera fcam = ToFloat(*camera_);
  const int min_area = MinScoredArea();
  // Each mask's contrast, on `threads` threads over ranges of the masks; summed in order
  // below, so the score does not depend on the threads.
  std::vector<double> values(masks_.size(), -1.0);
  auto score_range = [&](size_t begin, size_t end) {
    std::vector<float> in, ring;
    Eigen::Matrix3f a;
    Eigen::Vector3f b;
    for (size_t k = begin; k < end; ++k) {
      const ExtrinsicMaskSample& s = masks_[k];
      if (s.area_px < min_area) continue;
      affine(s.motion, &a, &b);
      values[k] = std::max(0.0, ScoreTurn(fcam, s, a, b, options_, &in, &ring));
    }
  };
  const size_t n = masks_.size();
  const size_t workers = std::min<size_t>(static_cast<size_t>(options_.threads), n / 64 + 1);
  if (workers <= 1) {
    score_range(0, n);
  } else {
    std::vector<std::thread> pool;
    for (size_t w = 1; w < workers; ++w)
      pool.emplace_back(score_range, n * w / workers, n * (w + 1) / workers);
    score_range(0, n / workers);
    for (std::thread& t : pool) t.join();
  }
  const int blocks = (frames_ + options_.block_frames - 1) / options_.block_frames;
  std::vector<double> sum(blocks, 0.0);
  std::vector<int> count(blocks, 0);
  double total = 0.0;
  int scored = 0;
  for (size_t k = 0; k < n; ++k) {
    if (values[k] < 0.0) continue;
    const ExtrinsicMaskSample& s = masks_[k];
    ++scored;
    total += values[k];
    sum[s.frame / options_.block_frames] += values[k];
    ++count[s.frame / options_.block_frames];
  }
  if (per_block) {
    per_block->assign(blocks, -1.0);
    for (int b = 0; b < blocks; ++b) {
      if (count[b] > 0) (*per_block)[b] = sum[b] / count[b];
    }
  }
  return scored > 0 ? total / scored : 0.0;
}

int ExtrinsicCheck::ScoredMasks() const {
  const int min_area = MinScoredArea();
  return static_cast<int>(std::count_if(masks_.begin(), masks_.end(),
                                        [&](const auto& m) { return m.area_px >= min_area; }));
}

int ExtrinsicCheck::MinScoredArea() const {
  if (masks_.empty() || options_.min_area_quantile <= 0.0) return 0;
  std::vector<int> areas;
  areas.reserve(masks_.size());
  for (const ExtrinsicMaskSample& s : masks_) areas.push_back(s.area_px);
  const size_t k = std::min(
      areas.size() - 1, static_cast<size_t>(std::floor(options_.min_area_quantile * areas.size())));
  std::nth_element(areas.begin(), areas.begin() + k, areas.end());
  return areas[k];
}

ExtrinsicCheckResult ExtrinsicCheck::Result() const {
  ExtrinsicCheckResult r;
  r.frames = frames_;
  r.masks_kept = static_cast<int>(masks_.size());
  const int min_area = MinScoredArea();
  for (const ExtrinsicMaskSample& m : masks_) {
    if (m.area_px < min_area) continue;
    ++r.masks;
    r.points += static_cast<int64_t>(m.points.size());
  }
  if (masks_.empty()) return r;
  std::vector<double> stated_blocks;
  r.score_stated = Score(Eigen::Vector3d::Zero(), &stated_blocks);
  ++r.evaluations;
  // Coordinates: the turn about x, y, z (degrees), with max_time_offset_s the time offset
  // (seconds), with max_shift_m the shift across the line of sight (metres). Along it a shift
  // hardly moves a point, and the score drifts there: exact sessions preferred the camera
  // 0.5-1 cm back, at up to 4.8 standard errors.
  using Vector6d = Eigen::Matrix<double, 6, 1>;  // turn x, y, z, time offset, shift x, y
  std::vector<int> axes = {0, 1, 2};
  if (options_.max_time_offset_s > 0.0) axes.push_back(3);
  if (options_.max_shift_m > 0.0) axes.insert(axes.end(), {4, 5});
  const auto bound = [&](int axis) {
    return axis < 3 ? options_.max_angle_deg
                    : (axis == 3 ? options_.max_time_offset_s : options_.max_shift_m);
  };
  const auto per_deg = [&](int axis) {
    return axis < 3 ? 1.0
                    : (axis == 3 ? options_.time_step_s_per_deg : options_.shift_step_m_per_deg);
  };
  const auto correction = [](const Vector6d& x) {
    return ExtrinsicCorrection{x.head<3>(), Eigen::Vector3d(x[4], x[5], 0.0), x[3]};
  };
  Vector6d best = Vector6d::Zero();
  double best_score = r.score_stated;
  // Scores `t` and keeps it when it beats the best so far.
  auto try_point = [&](const Vector6d& t) {
    if (t == best) return false;
    const double v = Score(correction(t));
    ++r.evaluations;
    if (v <= best_score) return false;
    best_score = v;
    best = t;
    return true;
  };
  for (double step = options_.initial_step_deg; step >= options_.final_step_deg * 0.999;
       step /= 2.0) {
    for (bool moved = true; moved;) {
      moved = false;
      for (int axis : axes) {
        const double axis_step = step * per_deg(axis);
        for (double sign : {1.0, -1.0}) {
          Vector6d t = best;
          t[axis] = std::clamp(t[axis] + sign * axis_step, -bound(axis), bound(axis));
          moved |= try_point(t);
        }
      }
    }
  }
  // The best point's fields, its gain in standard errors over blocks, and the verdict.
  auto conclude = [&]() {
    const ExtrinsicCorrection found = correction(best);
    r.best_turn_deg = found.turn_deg;
    r.best_shift_m = found.shift_m;
    r.best_time_offset_s = found.time_offset_s;
    r.score_best = best_score;
    r.at_search_limit = false;
    for (int axis : axes) {
      if (std::abs(best[axis]) >= bound(axis)) r.at_search_limit = true;
    }
    std::vector<double> best_blocks;
    Score(found, &best_blocks);
    double sum = 0.0, sum2 = 0.0;
    int n = 0;
    for (size_t b = 0; b < best_blocks.size(); ++b) {
      if (stated_blocks[b] < 0.0) continue;
      const double d = best_blocks[b] - stated_blocks[b];
      sum += d;
      sum2 += d * d;
      ++n;
    }
    r.z = 0.0;
    if (n >= 2) {
      const double mu = sum / n;
      const double var = std::max(0.0, (sum2 - n * mu * mu) / (n - 1.0));
      r.z = var > 0.0 ? mu / std::sqrt(var / n) : (mu > 0.0 ? 1e9 : 0.0);
    }
    r.checked = r.masks >= options_.min_masks;
    r.inconsistent = r.checked && r.z >= options_.min_z &&
                     (r.best_turn_deg.norm() >= options_.warn_angle_deg ||
                      r.best_shift_m.norm() >= options_.warn_shift_m ||
                      std::abs(r.best_time_offset_s) >= options_.warn_time_offset_s);
  };
  conclude();
  // Along a ridge (a turn against the time offset or the shift) each coordinate alone scores
  // lower. When the check warns, each turn axis is also moved together with each of the other
  // coordinates, at the final step and its double, while that gains; then it is judged again.
  if (options_.ridge_moves && r.inconsistent) {
    for (bool moved = true; moved;) {
      moved = false;
      for (double step : {2.0 * options_.final_step_deg, options_.final_step_deg}) {
        for (size_t i = 0; i < axes.size(); ++i) {
          for (size_t j = i + 1; j < axes.size(); ++j) {
            if (axes[i] >= 3 || axes[j] < 3) continue;  // a turn against an offset or shift
            for (double si : {1.0, -1.0}) {
              for (double sj : {1.0, -1.0}) {
                Vector6d t = best;
                const int a = axes[i], b = axes[j];
                t[a] = std::clamp(t[a] + si * step * per_deg(a), -bound(a), bound(a));
                t[b] = std::clamp(t[b] + sj * step * per_deg(b), -bound(b), bound(b));
                moved |= try_point(t);
              }
            }
          }
        }
      }
    }
    conclude();
  }
  if (options_.profile_step_deg > 0.0) {
    const int n = static_cast<int>(std::floor(options_.max_angle_deg / options_.profile_step_deg));
    r.profile.resize(3);
    for (int axis = 0; axis < 3; ++axis) {
      for (int k = -n; k <= n; ++k) {
        Eigen::Vector3d t = Eigen::Vector3d::Zero();
        t[axis] = k * options_.profile_step_deg;
        r.profile[axis].emplace_back(t[axis], Score(t));
      }
    }
  }
  return r;
}

std::string ExtrinsicCheckResult::BriefReport() const {
  if (masks == 0) return "no masks scored";
  std::string s = absl::StrFormat(
      "%d masks scored of %d kept in %d frames (%d points): best camera turn (%+.2f, %+.2f, %+.2f) "
      "deg about x, y, z "
      "(%.2f deg%s), mask-ring contrast %.3f stated, %.3f turned, %.1f s.e., %d evaluations",
      masks, masks_kept, frames, points, best_turn_deg.x(), best_turn_deg.y(), best_turn_deg.z(),
      best_turn_deg.norm(), at_search_limit ? ", at the search's limit" : "", score_stated,
      score_best, z, evaluations);
  if (best_shift_m.norm() > 0.0) {
    absl::StrAppend(&s, absl::StrFormat("; with the camera shifted by (%+.1f, %+.1f, %+.1f) cm",
                                        100 * best_shift_m.x(), 100 * best_shift_m.y(),
                                        100 * best_shift_m.z()));
  }
  if (best_time_offset_s != 0.0) {
    absl::StrAppend(&s, absl::StrFormat("; with the images stamped %+.1f ms after their exposure",
                                        1000 * best_time_offset_s));
  }
  if (!checked) absl::StrAppend(&s, "; too few masks to judge");
  if (inconsistent) absl::StrAppend(&s, "; INCONSISTENT");
  return s;
}

}  // namespace orchard::fusion
