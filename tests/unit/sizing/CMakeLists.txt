add_executable(sizing_test one_sphere_test.cc size_estimate_test.cc)
target_link_libraries(sizing_test PRIVATE orchard_sizing GTest::gtest GTest::gtest_main)
orchard_warnings(sizing_test)
gtest_discover_tests(sizing_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS sizing)
