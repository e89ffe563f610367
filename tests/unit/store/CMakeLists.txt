add_executable(store_test sqlite_store_test.cc sqlite_store_trees_test.cc migrate_test.cc
  blob_store_test.cc)
target_link_libraries(store_test PRIVATE orchard_store absl::strings GTest::gtest GTest::gtest_main)
orchard_warnings(store_test)
gtest_discover_tests(store_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS store)
