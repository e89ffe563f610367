// segmentation_eval: renders simulator frames with their true fruit labels, then scores a
// segmentation backend on them (instance precision and recall at IoU >= 0.5, per session date,
// and milliseconds per image).
//
//   segmentation_eval render DIR --scenario row --seed 11 --frames 12 [--set k=v]...
//   segmentation_eval eval DIR [--backend builtin|onnx] [--model FILE] [--min-px N]
//
// render writes per frame `<date>_<i>.png` (BGR, raw orientation), `<date>_<i>_labels.png`
// (16-bit, fruit index + 1 where the fruit is the first surface) and `<date>_<i>_gt.csv`
// (`label,visible_px,full_px`). A fruit is ground truth when the simulator's own visibility rule
// holds (visible_px >= gt_min_visible_px and visible_px / full_px >= gt_visible_fraction_min)
// and visible_px >= --min-px; a detection that matches a visible fruit outside that set is
// neither a true nor a false positive.
//
// With the builtin backend, `--misses FILE` writes each missed fruit (its best IoU, the share of it
// any detection covers, the share in the colour band, its colour, and the dropped part that
// covers most of it with the cue that dropped it), `--rejects FILE` the cues of every dropped
// part, and `--dump DIR` also `<stem>_parts.png` (kept and dropped parts, tinted by cue).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "camera_renderer.h"
#include "common/base/median.h"
#include "default_rig.h"
#include "knobs.h"
#include "lighting.h"
#include "orchard_model.h"
#include "ray_caster.h"
#include "scenario.h"
#include "segmentation/builtin_segmenter.h"
#include "segmentation/fruit_colour.h"
#include "segmentation/segmenter.h"
#include "session_world.h"
#include "trajectory.h"

namespace {

namespace fs = std::filesystem;
using orchard::segmentation::Instance;

int Render(const std::string& dir, const std::string& scenario, uint64_t seed, int frames,
           const std::vector<std::string>& sets) {
  using namespace orchard::sim;
  absl::StatusOr<SimKnobs> knobs = ScenarioKnobs(scenario);
  if (!knobs.ok()) {
    std::fprintf(stderr, "%s\n", std::string(knobs.status().message()).c_str());
    return 2;
  }
  for (const std::string& s : sets) {
    if (absl::Status status = SetKnob(*knobs, s); !status.ok()) {
      std::fprintf(stderr, "%s\n", std::string(status.message()).c_str());
      return 2;
    }
  }
  fs::create_directories(dir);
  const OrchardModel model = GenerateOrchard(*knobs, seed);
  const orchard::geometry::RigCalibration rig = DefaultRig();
  const orchard::geometry::CameraModel camera =
      orchard::geometry::ScaledCamera(rig.camera, knobs->camera_scale);
  const double exposure = 0.5e-3 * knobs->camera_exposure_ms;
  for (int s = 0; s < static_cast<int>(knobs->sessions); ++s) {
    const SessionWorld world = BuildSessionWorld(model, *knobs, s, seed);
    const RayCaster caster(world.scene, model.bounds_min, model.bounds_max);
    const Trajectory trajectory(*knobs, s, seed);
    const Lighting light = SessionLighting(*knobs, s, seed);
    const CameraRenderer renderer(camera, *knobs, model, world, light);
    for (int i = 0; i < frames; ++i) {
      const double t = trajectory.duration_s() * (i + 0.5) / frames;
      const auto pose = [&](double at) {
        return trajectory.WorldFromBody(at) * rig.body_from_camera;
      };
      const CameraFrame frame =
          renderer.Render(caster, pose(t), pose(t - exposure), pose(t + exposure),
                          0x5e6 + static_cast<uint64_t>(s * 1000 + i));
      const std::string stem = dir + "/" + world.date + "_" + std::to_string(i);
      cv::Mat bgr;
      cv::cvtColor(frame.rgb, bgr, cv::COLOR_RGB2BGR);
      cv::imwrite(stem + ".png", bgr);
      cv::Mat labels;
      frame.fruit_labels.convertTo(labels, CV_32S, 1, 1);
      labels.convertTo(labels, CV_16U);
      cv::imwrite(stem + "_labels.png", labels);
      std::ofstream gt(stem + "_gt.csv");
      gt << "label,visible_px,full_px,eligible\n";
      for (const FruitView& v : frame.views) {
        if (v.visible_px == 0) continue;
        const bool eligible = v.visible_px >= knobs->gt_min_visible_px &&
                              v.visible_px >= knobs->gt_visible_fraction_min * v.full_px;
        gt << v.fruit + 1 << "," << v.visible_px << "," << v.full_px << "," << eligible << "\n";
      }
      std::fprintf(stderr, "%s\n", stem.c_str());
    }
  }
  return 0;
}

// Pixels of the instance on each true fruit (label -> count).
std::map<int, int> OverlapByFruit(const Instance& inst, const cv::Mat& labels) {
  std::map<int, int> overlap;
  for (int y = 0; y < inst.box.height; ++y) {
    const auto* m = inst.mask.ptr<uint8_t>(y);
    const auto* l = labels.ptr<uint16_t>(inst.box.y + y) + inst.box.x;
    for (int x = 0; x < inst.box.width; ++x) {
      if (m[x] && l[x]) ++overlap[l[x]];
    }
  }
  return overlap;
}

// Per instance: what the builtin's cues might use, for offline analysis.
void WriteFeatures(std::ofstream& out, const std::string& stem, const cv::Mat& bgr,
                   const std::vector<Instance>& found, const std::vector<int>& matched,
                   const std::vector<std::string>* reasons = nullptr) {
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::Mat value;
  cv::extractChannel(hsv, value, 2);
  cv::Mat lap;
  cv::Laplacian(value, lap, CV_32F, 3);
  const cv::Rect image(0, 0, bgr.cols, bgr.rows);
  for (size_t d = 0; d < found.size(); ++d) {
    const Instance& inst = found[d];
    const int pad = std::max(3, inst.box.width / 3);
    const cv::Rect outer = cv::Rect(inst.box.x - pad, inst.box.y - pad, inst.box.width + 2 * pad,
                                    inst.box.height + 2 * pad) &
                           image;
    cv::Mat mask = cv::Mat::zeros(outer.size(), CV_8UC1);
    inst.mask.copyTo(mask(inst.box - outer.tl()));
    cv::Mat ring;
    cv::dilate(mask, ring, cv::Mat(), cv::Point(-1, -1), pad);
    ring = ring & ~mask;
    cv::Scalar m_in, s_in, m_ring, s_ring;
    cv::meanStdDev(hsv(outer), m_in, s_in, mask);
    cv::meanStdDev(hsv(outer), m_ring, s_ring, ring);
    cv::Scalar lap_mean, lap_std;
    cv::Mat inner;
    cv::erode(mask, inner, cv::Mat());
    cv::meanStdDev(cv::abs(lap(outer)), lap_mean, lap_std, inner);
    std::vector<uint8_t> v;
    for (int y = 0; y < outer.height; ++y)
      for (int x = 0; x < outer.width; ++x)
        if (mask.at<uint8_t>(y, x)) v.push_back(value(outer).at<uint8_t>(y, x));
    std::sort(v.begin(), v.end());
    const double p10 = v[v.size() / 10], p50 = v[v.size() / 2], p90 = v[v.size() * 9 / 10];
    const double vmax = v.back();
    std::vector<cv::Point> pts;
    cv::findNonZero(inst.mask, pts);
    cv::Point2f c;
    float r = 0;
    cv::minEnclosingCircle(pts, c, r);
    out << stem << "," << matched[d] << "," << inst.area_px << "," << inst.score << "," << m_in[0]
        << "," << m_in[1] << "," << m_in[2] << "," << s_in[0] << "," << s_in[1] << "," << s_in[2]
        << "," << m_ring[0] << "," << m_ring[1] << "," << m_ring[2] << ","
        << (p90 - p10) / std::max(1.0, p50) << "," << (vmax - p50) / std::max(1.0, p50) << ","
        << lap_mean[0] << "," << inst.area_px / (M_PI * std::max(0.5f, r) * std::max(0.5f, r));
    if (reasons) out << "," << (*reasons)[d];
    out << "\n";
  }
}

struct Score {
  int tp = 0, fp = 0, fn = 0, ignored = 0, frames = 0;
  int fp_on_fruit = 0;  // false positives lying mostly on fruit: pieces of fruit, merges
  int fp_piece = 0;     // ... of those, on a fruit that another detection matched
  double ms = 0.0;
  double leaf_hue = 0.0;
  // Of each true positive: its area over the fruit's visible area, and its share off the fruit.
  std::vector<double> area_ratio, outside;
};

int Eval(const std::string& dir, const orchard::segmentation::SegmenterOptions& options, int min_px,
         const std::string& dump, const std::string& features_path, const std::string& misses_path,
         const std::string& rejects_path) {
  cv::setNumThreads(1);
  std::ofstream rejects;
  if (!rejects_path.empty()) {
    rejects.open(rejects_path);
    rejects << "stem,match,area,score,h,s,v,h_sd,s_sd,v_sd,ring_h,ring_s,ring_v,shading,"
               "specular,lap,fill,reason\n";
  }
  std::ofstream misses;
  if (!misses_path.empty()) {
    misses.open(misses_path);
    misses << "stem,label,visible_px,full_px,best_iou,covered,band,band_open,h,s,v,leaf_hue,green_"
              "high,reject,reject_cover,reject_area,x,y,w,h\n";
  }
  std::ofstream features;
  if (!features_path.empty()) {
    features.open(features_path);
    features << "stem,match,area,score,h,s,v,h_sd,s_sd,v_sd,ring_h,ring_s,ring_v,shading,"
                "specular,lap,fill\n";
  }
  auto segmenter = orchard::segmentation::MakeSegmenter(options);
  if (!segmenter.ok()) {
    std::fprintf(stderr, "%s\n", std::string(segmenter.status().message()).c_str());
    return 2;
  }
  std::vector<std::string> stems;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 7 && name.substr(name.size() - 7) == "_gt.csv") {
      stems.push_back(dir + "/" + name.substr(0, name.size() - 7));
    }
  }
  std::sort(stems.begin(), stems.end());
  std::map<std::string, Score> scores;
  for (const std::string& stem : stems) {
    const cv::Mat bgr = cv::imread(stem + ".png", cv::IMREAD_COLOR);
    const cv::Mat labels = cv::imread(stem + "_labels.png", cv::IMREAD_UNCHANGED);
    std::map<int, bool> eligible;
    std::map<int, std::pair<int, int>> sizes;  // label -> visible, full px
    std::ifstream gt(stem + "_gt.csv");
    std::string line;
    std::getline(gt, line);
    while (std::getline(gt, line)) {
      int label = 0, visible = 0, full = 0, ok = 0;
      if (std::sscanf(line.c_str(), "%d,%d,%d,%d", &label, &visible, &full, &ok) == 4) {
        eligible[label] = ok && visible >= min_px;
        sizes[label] = {visible, full};
      }
    }
    // CPU time of this thread (OpenCV runs single-threaded here): one core's cost.
    timespec t0{}, t1{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
    absl::StatusOr<std::vector<Instance>> found = (*segmenter)->Segment(bgr);
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
    const double ms = (t1.tv_sec - t0.tv_sec) * 1e3 + (t1.tv_nsec - t0.tv_nsec) * 1e-6;
    if (!found.ok()) {
      std::fprintf(stderr, "%s: %s\n", stem.c_str(), std::string(found.status().message()).c_str());
      return 1;
    }
    std::map<int, int> true_area;
    for (int y = 0; y < labels.rows; ++y) {
      const auto* row = labels.ptr<uint16_t>(y);
      for (int x = 0; x < labels.cols; ++x) {
        if (row[x]) ++true_area[row[x]];
      }
    }
    // The builtin's dropped parts and their cues, for the misses, rejects and dump outputs.
    std::vector<Instance> rejected;
    std::vector<std::string> reasons;
    if (options.backend == "builtin" && (misses.is_open() || rejects.is_open() || !dump.empty())) {
      const orchard::segmentation::BuiltinSegmenter traced(options.builtin, options.min_area_px);
      if (!traced.SegmentTraced(bgr, &rejected, &reasons).ok()) {
        rejected.clear();
        reasons.clear();
      }
    }
    // Candidate (IoU, detection, fruit) pairs, matched greedily by IoU.
    std::vector<std::tuple<double, int, int>> pairs;
    for (size_t d = 0; d < found->size(); ++d) {
      const Instance& inst = (*found)[d];
      const std::map<int, int> overlap = OverlapByFruit(inst, labels);
      for (const auto& [fruit, inter] : overlap) {
        const double iou = static_cast<double>(inter) / (inst.area_px + true_area[fruit] - inter);
        if (iou >= 0.5) pairs.emplace_back(iou, static_cast<int>(d), fruit);
      }
    }
    std::sort(pairs.rbegin(), pairs.rend());
    std::vector<int> matched_det(found->size(), 0);  // 0 none, 1 tp, 2 ignored
    std::map<int, bool> matched_fruit;
    std::vector<std::pair<double, double>> matched_shape;  // (area ratio, outside) per tp
    for (const auto& [iou, d, fruit] : pairs) {
      if (matched_det[d] || matched_fruit[fruit]) continue;
      matched_fruit[fruit] = true;
      matched_det[d] = eligible[fruit] ? 1 : 2;
      if (!eligible[fruit]) continue;
      const double area = (*found)[d].area_px, truth = true_area[fruit];
      const double inter = iou * (area + truth) / (1.0 + iou);
      matched_shape.emplace_back(area / truth, (area - inter) / area);
    }
    const std::string date = fs::path(stem).filename().string().substr(0, 10);
    Score& score = scores[date];
    ++score.frames;
    for (const auto& [ratio, off] : matched_shape) {
      score.area_ratio.push_back(ratio);
      score.outside.push_back(off);
    }
    score.ms += ms;
    cv::Mat hsv;
    cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
    score.leaf_hue += orchard::segmentation::LeafHue(hsv);
    for (size_t d = 0; d < found->size(); ++d) {
      const int m = matched_det[d];
      score.tp += m == 1;
      score.ignored += m == 2;
      score.fp += m == 0;
      if (m != 0) continue;
      const Instance& inst = (*found)[d];
      const std::map<int, int> on = OverlapByFruit(inst, labels);
      int on_fruit = 0, most = 0, main_fruit = 0;
      for (const auto& [fruit, n] : on) {
        on_fruit += n;
        if (n > most) most = n, main_fruit = fruit;
      }
      if (2 * on_fruit < inst.area_px) continue;
      ++score.fp_on_fruit;
      score.fp_piece += matched_fruit[main_fruit];
    }
    for (const auto& [fruit, ok] : eligible) score.fn += ok && !matched_fruit[fruit];
    if (misses.is_open()) {
      cv::Mat covered = cv::Mat::zeros(labels.size(), CV_8UC1);
      for (const Instance& inst : *found) covered(inst.box).setTo(255, inst.mask);
      const double leaf = orchard::segmentation::LeafHue(hsv);
      cv::Mat band_hsv;
      int green_high = 0;
      const cv::Mat band =
          orchard::segmentation::FruitColourClasses(bgr, options.builtin, band_hsv, green_high) > 0;
      cv::Mat opened;
      const cv::Mat cross = cv::getStructuringElement(
          cv::MORPH_CROSS, cv::Size(options.builtin.morph_size, options.builtin.morph_size));
      cv::morphologyEx(band, opened, cv::MORPH_OPEN, cross);
      for (const auto& [fruit, ok] : eligible) {
        if (!ok || matched_fruit[fruit]) continue;
        const cv::Mat where = labels == fruit;
        double best = 0.0;
        for (const Instance& inst : *found) {
          const int inter = cv::countNonZero(where(inst.box) & inst.mask);
          if (inter > 0) {
            best = std::max(best,
                            static_cast<double>(inter) / (inst.area_px + true_area[fruit] - inter));
          }
        }
        const cv::Scalar mean = cv::mean(hsv, where);
        misses << stem << "," << fruit << "," << sizes[fruit].first << "," << sizes[fruit].second
               << "," << best << ","
               << static_cast<double>(cv::countNonZero(where & covered)) /
                      std::max(1, true_area[fruit])
               << "," << cv::countNonZero(where & band) / std::max(1.0, 1.0 * true_area[fruit])
               << "," << cv::countNonZero(where & opened) / std::max(1.0, 1.0 * true_area[fruit])
               << "," << mean[0] << "," << mean[1] << "," << mean[2] << "," << leaf << ","
               << green_high;
        size_t worst = rejected.size();
        int worst_cover = 0;
        for (size_t r = 0; r < rejected.size(); ++r) {
          const int inter = cv::countNonZero(where(rejected[r].box) & rejected[r].mask);
          if (inter > worst_cover) worst_cover = inter, worst = r;
        }
        if (worst < rejected.size()) {
          misses << "," << reasons[worst] << ","
                 << worst_cover / std::max(1.0, 1.0 * true_area[fruit]) << ","
                 << rejected[worst].area_px;
        } else {
          misses << ",none,0,0";
        }
        const cv::Rect fruit_box = cv::boundingRect(where);
        misses << "," << fruit_box.x << "," << fruit_box.y << "," << fruit_box.width << ","
               << fruit_box.height << "\n";
      }
    }
    if (features.is_open()) WriteFeatures(features, stem, bgr, *found, matched_det);
    if (rejects.is_open() && options.backend == "builtin") {
      // Each dropped part: 1 when it would match an eligible fruit (IoU >= 0.5), 2 another fruit.
      std::vector<int> match(rejected.size(), 0);
      for (size_t r = 0; r < rejected.size(); ++r) {
        const Instance& inst = rejected[r];
        for (const auto& [fruit, inter] : OverlapByFruit(inst, labels)) {
          const double iou = static_cast<double>(inter) / (inst.area_px + true_area[fruit] - inter);
          if (iou >= 0.5) match[r] = eligible[fruit] ? 1 : 2;
        }
      }
      WriteFeatures(rejects, stem, bgr, rejected, match, &reasons);
    }
    if (!dump.empty()) {
      cv::Mat overlay = bgr.clone();
      for (size_t d = 0; d < found->size(); ++d) {
        const Instance& inst = (*found)[d];
        const cv::Scalar color = matched_det[d] == 1   ? cv::Scalar(255, 255, 0)
                                 : matched_det[d] == 2 ? cv::Scalar(128, 128, 128)
                                                       : cv::Scalar(255, 0, 255);
        cv::rectangle(overlay, inst.box, color, 1);
      }
      for (const auto& [fruit, ok] : eligible) {
        if (!ok || matched_fruit[fruit]) continue;
        cv::Mat where = labels == fruit;
        cv::Rect box = cv::boundingRect(where);
        cv::rectangle(overlay, box, cv::Scalar(0, 0, 255), 1);
      }
      fs::create_directories(dump);
      cv::imwrite(dump + "/" + fs::path(stem).filename().string() + "_eval.png", overlay);
      if (options.backend == "builtin") {
        // Kept parts cyan; dropped ones tinted by cue: area blue, fill yellow, hue green,
        // shading white, others purple.
        cv::Mat parts = bgr.clone();
        for (size_t r = 0; r < rejected.size(); ++r) {
          const std::string& why = reasons[r];
          const cv::Scalar tint = why == "area"      ? cv::Scalar(255, 0, 0)
                                  : why == "fill"    ? cv::Scalar(0, 255, 255)
                                  : why == "shading" ? cv::Scalar(255, 255, 255)
                                  : why[0] == 'h'    ? cv::Scalar(0, 255, 0)
                                                     : cv::Scalar(128, 0, 128);
          parts(rejected[r].box).setTo(tint, rejected[r].mask);
        }
        for (const Instance& inst : *found)
          parts(inst.box).setTo(cv::Scalar(255, 255, 0), inst.mask);
        cv::imwrite(dump + "/" + fs::path(stem).filename().string() + "_parts.png", parts);
      }
    }
  }
  std::printf("%-10s %6s %5s %5s %7s %6s %5s %5s %9s %7s %8s %8s %6s %6s\n", "date", "frames", "tp",
              "fp", "fp_frt", "piece", "fn", "ign", "precision", "recall", "cpu_ms", "leaf_hue",
              "area", "off");
  for (const auto& [date, s] : scores) {
    std::printf("%-10s %6d %5d %5d %7d %6d %5d %5d %9.3f %7.3f %8.1f %8.1f %6.2f %6.2f\n",
                date.c_str(), s.frames, s.tp, s.fp, s.fp_on_fruit, s.fp_piece, s.fn, s.ignored,
                s.tp / std::max(1.0, 1.0 * s.tp + s.fp), s.tp / std::max(1.0, 1.0 * s.tp + s.fn),
                s.ms / std::max(1, s.frames), s.leaf_hue / std::max(1, s.frames),
                orchard::UpperMedian(s.area_ratio), orchard::UpperMedian(s.outside));
  }
  std::printf(
      "area: median area of a true positive over its fruit's visible area; off: median "
      "share of it off the fruit\n");
  return 0;
}

// Hue and saturation histograms of fruit and other pixels (for tuning the builtin colours).
int Stats(const std::string& dir, int stats_min_s) {
  std::map<std::string, std::vector<std::array<long, 4>>> hist;  // date -> hue -> counts
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.size() < 7 || name.substr(name.size() - 7) != "_gt.csv") continue;
    const std::string stem = dir + "/" + name.substr(0, name.size() - 7);
    const cv::Mat bgr = cv::imread(stem + ".png", cv::IMREAD_COLOR);
    const cv::Mat labels = cv::imread(stem + "_labels.png", cv::IMREAD_UNCHANGED);
    cv::Mat hsv;
    cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
    auto& h = hist[name.substr(0, 10)];
    h.resize(181 + 26);
    for (int y = 0; y < hsv.rows; ++y) {
      for (int x = 0; x < hsv.cols; ++x) {
        const cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
        const int fruit = labels.at<uint16_t>(y, x) ? 1 : 0;
        if (p[1] >= stats_min_s && p[2] >= 40) ++h[p[0]][fruit];
        if (p[0] <= 45 || p[0] >= 165) ++h[181 + p[1] / 10][fruit + 2];
      }
    }
  }
  for (const auto& [date, h] : hist) {
    std::printf("%s hue: fruit / other (S>=60)\n", date.c_str());
    for (int i = 0; i <= 180; ++i) {
      if (h[i][0] + h[i][1] > 0) std::printf("  h%3d %8ld %8ld\n", i, h[i][1], h[i][0]);
    }
    std::printf("%s saturation (hue <= 45 or >= 165): fruit / other\n", date.c_str());
    for (int i = 0; i < 26; ++i)
      std::printf("  s%3d %8ld %8ld\n", i * 10, h[181 + i][3], h[181 + i][2]);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"segmentation_eval: score a segmentation backend on simulator frames"};
  app.require_subcommand(1);
  std::string dir;
  std::string scenario = "row";
  uint64_t seed = 11;
  int frames = 12;
  std::vector<std::string> sets;
  CLI::App* render = app.add_subcommand("render", "render frames and true labels into DIR");
  render->add_option("dir", dir)->required();
  render->add_option("--scenario", scenario)->capture_default_str();
  render->add_option("--seed", seed)->capture_default_str();
  render->add_option("--frames", frames, "frames per session")->capture_default_str();
  render->add_option("--set", sets, "knob=value");
  orchard::segmentation::SegmenterOptions options;
  int min_px = 0;
  std::string dump;
  CLI::App* eval = app.add_subcommand("eval", "score a backend on the frames of DIR");
  eval->add_option("dir", dir)->required();
  eval->add_option("--backend", options.backend)->capture_default_str();
  eval->add_option("--model", options.model_path);
  eval->add_option("--min-px", min_px, "ground truth only from this visible size")
      ->capture_default_str();
  eval->add_option("--dump", dump, "write overlays (cyan tp, magenta fp, red fn) here");
  std::string features_path;
  eval->add_option("--features", features_path, "per-instance cue values (CSV) here");
  std::string misses_path, rejects_path;
  eval->add_option("--rejects", rejects_path, "per dropped builtin part: cues, reason (CSV)");
  eval->add_option("--misses", misses_path, "per missed fruit: best IoU, cover, colour (CSV)");
  CLI::App* stats = app.add_subcommand("stats", "hue/saturation histograms of DIR");
  stats->add_option("dir", dir)->required();
  int stats_min_s = 60;
  stats->add_option("--min-s", stats_min_s);
  auto& b = options.builtin;
  eval->add_option("--work-scale", b.work_scale);
  eval->add_option("--green-hue-high", b.green_hue_high);
  eval->add_option("--max-hue-shift", b.max_hue_shift);
  eval->add_option("--reference-leaf-hue", b.reference_leaf_hue);
  eval->add_option("--green-min-saturation", b.green_min_saturation);
  eval->add_option("--red-min-saturation", b.red_min_saturation);
  eval->add_option("--min-value", b.min_value);
  eval->add_option("--morph-size", b.morph_size);
  eval->add_option("--hue-margin", b.max_mean_hue_margin);
  eval->add_option("--round-hue-margin", b.round_mean_hue_margin);
  eval->add_option("--round-fill", b.round_min_fill);
  eval->add_option("--round-shading", b.round_min_shading);
  eval->add_option("--fragment-radius", b.fragment_max_radius_px);
  eval->add_option("--core-retry", b.core_retry);
  eval->add_option("--fragment-reach", b.fragment_reach);
  eval->add_option("--fragment-image-ratio", b.fragment_image_ratio);
  eval->add_option("--fragment-ratio", b.fragment_size_ratio);
  eval->add_option("--grow-s", b.grow_min_saturation);
  eval->add_option("--grow-hue", b.grow_hue_margin);
  eval->add_option("--min-radius", b.min_radius_px);
  eval->add_option("--merge-ratio", b.peak_merge_ratio);
  eval->add_option("--max-area-to-disc", b.max_area_to_disc);
  eval->add_option("--min-circle-fill", b.min_circle_fill);
  eval->add_option("--trim", b.trim_radius_fraction);
  eval->add_option("--min-shading", b.min_shading);
  eval->add_option("--strong-colour", b.strong_colour);
  CLI11_PARSE(app, argc, argv);
  if (stats->parsed()) return Stats(dir, stats_min_s);
  if (render->parsed()) return Render(dir, scenario, seed, frames, sets);
  return Eval(dir, options, min_px, dump, features_path, misses_path, rejects_path);
}
