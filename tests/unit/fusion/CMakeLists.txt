add_executable(fusion_test
  extrinsic_check_test.cc
  fuse_frame_test.cc
  lidar_odometry_test.cc
  ouster_packets_test.cc
  point_window_test.cc
  pose_corrector_test.cc
  trunk_landmarks_test.cc
  projection_test.cc
  trajectory_test.cc
  voxel_map_test.cc)
target_link_libraries(fusion_test PRIVATE orchard_fusion GTest::gtest GTest::gtest_main)
target_include_directories(fusion_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(fusion_test PRIVATE ORCHARD_SHARED_DIR="${ORCHARD_SHARED_DIR}")
orchard_warnings(fusion_test)
gtest_discover_tests(fusion_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fusion)
