add_executable(tracking_test
  count_rule_test.cc
  fragment_merge_test.cc
  miss_rate_test.cc
  frame_tracker_test.cc
  projected_mask_test.cc
  reidentify_test.cc
  sphere_merge_test.cc
  visibility_rule_test.cc
  synthetic_scene.cc)
target_include_directories(tracking_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(tracking_test PRIVATE orchard_tracking GTest::gtest GTest::gtest_main)
orchard_warnings(tracking_test)
gtest_discover_tests(tracking_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS tracking)
