add_executable(core_test async_sink_test.cc ids_test.cc job_queue_test.cc page_token_test.cc
  service_core_test.cc
  rig_turn_reuse_test.cc)
target_link_libraries(core_test PRIVATE orchard_api_core orchard_jobs GTest::gtest GTest::gtest_main)
orchard_warnings(core_test)
gtest_discover_tests(core_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)
