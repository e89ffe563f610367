// Copyright 2024 Orchard4D authors.
//
// The LiDAR-camera extrinsic check (fusion/extrinsic_check.h) on a session bag (masks from the
// bag unless --opt segmentation.backend=... says otherwise):
// streams the bag through the session localizer (as the job does, rig from the bag) and prints
// the check's report and time; with --profile the mask-ring contrast of turns about each camera
// axis alone, in steps of STEP_DEG.
//
//   extrinsic_check_bench --bag B [--opt name=value ...] [--profile STEP_DEG] [--checkpoints]
//
// --checkpoints also prints the check on the frames so far at every 25th frame (the job's early
// check, extrinsic_check.early_fraction, runs at the first of these past that share).

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "fusion/extrinsic_check.h"
#include "localize/localize_options.h"
#include "localize/localizer.h"
#include "localize/options_table.h"
#include "server/bag/frame_source.h"
#include "server/jobs/localize_sink.h"

namespace {

int Fail(const std::string& what) {
  std::fprintf(stderr, "error: %s\n", what.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> bags;
  std::vector<std::string> opts;
  double profile_step = 0.0;
  bool checkpoints = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--bag" && i + 1 < argc) {
      bags.push_back(argv[++i]);
    } else if (a == "--opt" && i + 1 < argc) {
      opts.push_back(argv[++i]);
    } else if (a == "--checkpoints") {
      checkpoints = true;
    } else if (a == "--profile" && i + 1 < argc) {
      if (!absl::SimpleAtod(argv[++i], &profile_step)) return Fail("--profile takes degrees");
    } else {
      return Fail(
          "usage: extrinsic_check_bench --bag B [--opt name=value ...] [--profile S] "
          "[--checkpoints]");
    }
  }
  if (bags.empty()) return Fail("no --bag");

  orchard::localize::LocalizeOptions options;
  options.segmentation.backend = "masks";
  options.extrinsic_check.profile_step_deg = profile_step;
  nlohmann::json values = nlohmann::json::object();
  for (const std::string& o : opts) {
    const size_t eq = o.find('=');
    if (eq == std::string::npos) return Fail("--opt takes name=value: " + o);
    const std::string v = o.substr(eq + 1);
    values[o.substr(0, eq)] =
        nlohmann::json::accept(v) ? nlohmann::json::parse(v) : nlohmann::json(v);
  }
  if (absl::Status s = orchard::localize::ApplyOptionsJson(values, &options); !s.ok()) {
    return Fail(std::string(s.message()));
  }
  auto localizer = orchard::localize::SessionLocalizer::Create(options);
  if (!localizer.ok()) return Fail(std::string(localizer.status().message()));
  // With --checkpoints: the check on the frames so far at every 25th frame, as the job's early
  // check sees it.
  int64_t frames = 0;
  std::vector<std::pair<int64_t, orchard::fusion::ExtrinsicCheckResult>> provisional;
  orchard::localize::SessionLocalizer* l = localizer->get();
  orchard::jobs::LocalizeSink sink(l, std::nullopt, [&](double) {
    if (checkpoints && ++frames % 25 == 0) {
      if (auto r = l->CheckExtrinsicNow()) provisional.emplace_back(frames, *r);
    }
    return absl::OkStatus();
  });
  orchard::bag::StreamOptions stream;
  stream.require_masks = options.segmentation.backend == "masks";
  orchard::bag::StreamStats stats;
  const auto t0 = std::chrono::steady_clock::now();
  absl::Status s =
      orchard::bag::StreamSession(bags, orchard::bag::SensorProfile(), stream, sink, &stats);
  if (s.ok()) s = sink.Flush();
  if (!s.ok()) return Fail(std::string(s.message()));
  auto result = (*localizer)->Finish();
  if (!result.ok()) return Fail(std::string(result.status().message()));
  std::printf("%s\n", result->summary.extrinsic_check.c_str());
  std::printf("stream %.1f s, extrinsic check (masks kept) %.2f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              result->summary.stage_seconds["stream.extrinsic_check"]);
  for (const std::string& w : result->summary.warnings) std::printf("warning: %s\n", w.c_str());
  for (const auto& [at, r] : provisional) {
    std::printf("after %lld frames (%.0f %%): %s\n", static_cast<long long>(at),
                100.0 * static_cast<double>(at) / static_cast<double>(frames),
                r.BriefReport().c_str());
  }
  if (result->extrinsic_check) {
    const char* axes = "xyz";
    for (size_t a = 0; a < result->extrinsic_check->profile.size(); ++a) {
      std::printf("about %c:", axes[a]);
      for (const auto& [deg, score] : result->extrinsic_check->profile[a]) {
        std::printf(" %+.2f:%.4f", deg, score);
      }
      std::printf("\n");
    }
  }
  return 0;
}
