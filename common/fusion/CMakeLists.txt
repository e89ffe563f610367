find_package(PCL 1.10 REQUIRED COMPONENTS common sample_consensus)

add_library(orchard_fusion
  extrinsic_check.cc
  fuse_frame.cc
  lidar_odometry.cc
  ouster_packets.cc
  point_window.cc
  pose_corrector.cc
  projection.cc
  scan_crop.cc
  trajectory.cc
  trunk_landmarks.cc
  voxel_map.cc)
target_include_directories(orchard_fusion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_include_directories(orchard_fusion SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(orchard_fusion PUBLIC
  orchard_geometry orchard_base ${OpenCV_LIBS} Eigen3::Eigen
  absl::status absl::statusor absl::strings absl::flat_hash_map)
target_include_directories(orchard_fusion SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(orchard_fusion PRIVATE nlohmann_json::nlohmann_json
  ${PCL_COMMON_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES})
orchard_warnings(orchard_fusion)
