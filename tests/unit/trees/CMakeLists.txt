add_executable(trees_test trees_test.cc)
target_link_libraries(trees_test PRIVATE orchard_trees GTest::gtest GTest::gtest_main)
orchard_warnings(trees_test)
gtest_discover_tests(trees_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS trees)
