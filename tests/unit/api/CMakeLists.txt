# Unit tests of the REST front end's pure parts (no service core, no sockets):
# status mapping, route table and path matching, request mapping, JSON,
# OpenAPI, metrics.
add_executable(rest_test
  http_status_test.cc
  metrics_test.cc
  openapi_test.cc
  rest_router_test.cc)
target_link_libraries(rest_test PRIVATE orchard_rest GTest::gtest GTest::gtest_main)
orchard_warnings(rest_test)
gtest_discover_tests(rest_test)
