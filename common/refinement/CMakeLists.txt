# Bounded reprojection refinement of fruit positions and camera poses (METHOD.md B6).
add_library(orchard_refinement
  refine_options.cc
  reprojection_refinement.cc)
target_include_directories(orchard_refinement PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_include_directories(orchard_refinement SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(orchard_refinement
  PUBLIC orchard_geometry orchard_base Eigen3::Eigen absl::status absl::statusor
  PRIVATE Ceres::ceres absl::strings)
orchard_warnings(orchard_refinement)
