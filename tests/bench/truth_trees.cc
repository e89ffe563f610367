#include "tests/bench/truth_trees.h"

#include "absl/strings/str_cat.h"
#include "client/cli/eval_input_json.h"

namespace orchard::bench {

absl::StatusOr<std::vector<metrics::TruthTree>> TruthTreesInOdom(const std::string& truth_path,
                                                                 int session) {
  absl::StatusOr<metrics::GroundTruth> truth = cli::ReadGroundTruthFile(truth_path);
  if (!truth.ok()) return truth.status();
  if (session < 0 || session >= static_cast<int>(truth->sessions.size())) {
    return absl::NotFoundError(absl::StrCat(truth_path, ": no session ", session));
  }
  const Eigen::Isometry3d odom_from_world = truth->sessions[session].world_from_odom.inverse();
  std::vector<metrics::TruthTree> trees = truth->trees;
  for (metrics::TruthTree& t : trees) t.position = odom_from_world * t.position;
  return trees;
}

}  // namespace orchard::bench
