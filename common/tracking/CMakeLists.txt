# Frame-to-frame tracking, the count rule and re-identification (METHOD B4, B5, B7).
# Depends on fusion/observation.h only (header-only here; orchard_fusion is not linked).
add_library(orchard_tracking
  count_rule.cc
  fragment_merge.cc
  frame_tracker.cc
  merge_groups.cc
  miss_rate.cc
  projected_mask.cc
  reidentify.cc
  sphere_merge.cc
  track.cc
  tracking_stats.cc
  visibility_rule.cc)
target_include_directories(orchard_tracking PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_include_directories(orchard_tracking SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(orchard_tracking PUBLIC
  orchard_assignment orchard_geometry orchard_base ${OpenCV_LIBS} Eigen3::Eigen
  absl::status absl::statusor absl::span PRIVATE absl::strings)
orchard_warnings(orchard_tracking)
