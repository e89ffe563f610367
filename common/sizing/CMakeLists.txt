# Fruit diameter from the gated LiDAR points and the mask extent (METHOD.md B8).
find_package(PCL 1.10 REQUIRED COMPONENTS common sample_consensus)

add_library(orchard_sizing
  mask_extent.cc
  one_sphere.cc
  size_estimate.cc
  sizing_options.cc
  sphere_fit.cc)
target_include_directories(orchard_sizing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_include_directories(orchard_sizing SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_include_directories(orchard_sizing SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(orchard_sizing
  PUBLIC orchard_geometry orchard_base Eigen3::Eigen absl::status absl::statusor
         ${OpenCV_LIBS}
  PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES} absl::strings absl::str_format)
orchard_warnings(orchard_sizing)
