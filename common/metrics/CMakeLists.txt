# The paper's evaluation metrics on plain values (no JSON here: client/cli reads the files).
add_library(orchard_metrics
  association_metrics.cc
  count_metrics.cc
  evaluate.cc
  fruit_matching.cc
  identity_resolution.cc
  matched_errors.cc
  point_grid.cc
  rigid_alignment.cc
  summary_stats.cc
  tree_batches.cc)
target_include_directories(orchard_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(orchard_metrics PUBLIC
  orchard_assignment Eigen3::Eigen absl::status absl::statusor PRIVATE absl::strings)
orchard_warnings(orchard_metrics)
