# Unit tests of server/bag (the ROS1 bag adapter and `orchard inspect`).
add_executable(bag_test
  bag_assessment_test.cc
  bag_error_test.cc
  bag_file_layout_test.cc
  bag_summary_test.cc
  chunk_cached_view_test.cc
  frame_source_test.cc
  inspect_report_test.cc
  real_bag_test.cc
  sensor_decoders_test.cc
  sensor_messages_test.cc
  sensor_profile_test.cc
  simple_yaml_test.cc
  test_bag_writer.cc
)
target_link_libraries(bag_test PRIVATE orchard_bag orchard_fusion Rosbag::storage
  GTest::gmock GTest::gtest GTest::gtest_main)
target_compile_definitions(bag_test PRIVATE
  ORCHARD_SHARED_DIR="${ORCHARD_SHARED_DIR}")
orchard_warnings(bag_test)
gtest_discover_tests(bag_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS bag)
