add_executable(metrics_test
  association_metrics_test.cc
  evaluate_test.cc
  fruit_matching_test.cc
  rigid_alignment_test.cc
  summary_stats_test.cc
  tree_batches_test.cc)
target_include_directories(metrics_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(metrics_test PRIVATE orchard_metrics GTest::gtest GTest::gtest_main)
orchard_warnings(metrics_test)
gtest_discover_tests(metrics_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS metrics)
