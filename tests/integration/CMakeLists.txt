# Integration tests: the real orchardd and orchard binaries, started per test.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_executable(integration_test
  api_client.cc
  cli_runner.cc
  server_process.cc
  server_test.cc
  sqlite_probe.cc
  test_bags.cc
  auth_test.cc
  bad_input_test.cc
  cli_test.cc
  lifecycle_test.cc
  python_client_test.cc
  simulator_bag_test.cc
  trees_test.cc
  upload_test.cc)
target_include_directories(integration_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(integration_test PRIVATE
  ORCHARDD_PATH="$<TARGET_FILE:orchardd>"
  ORCHARD_CLI_PATH="$<TARGET_FILE:orchard>"
  ORCHARD_SIM_PATH="$<TARGET_FILE:orchard-sim>"
  PYTHON_CLIENT_PATH="${PROJECT_SOURCE_DIR}/client/python/orchard_client.py")
target_link_libraries(integration_test PRIVATE
  orchard_proto grpc_health_proto orchard_sha256 orchard_geometry orchard_fusion
  gRPC::grpc++ protobuf::libprotobuf SQLite::SQLite3 PkgConfig::HTTPLIB
  nlohmann_json::nlohmann_json Rosbag::storage absl::status absl::statusor
  GTest::gtest GTest::gmock GTest::gtest_main Threads::Threads)
orchard_warnings(integration_test)
# The tests run the binaries; build them first.
add_dependencies(integration_test orchardd orchard orchard-sim)
gtest_discover_tests(integration_test
  DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 600 LABELS integration)

# `orchard eval` on a hand-made ground truth + export pair: needs only the orchard binary.
add_executable(eval_cli_test eval_cli_test.cc)
target_compile_definitions(eval_cli_test PRIVATE
  ORCHARD_CLI_PATH="$<TARGET_FILE:orchard>"
  EVAL_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/eval_data")
target_include_directories(eval_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(eval_cli_test PRIVATE
  nlohmann_json::nlohmann_json GTest::gtest GTest::gmock GTest::gtest_main)
orchard_warnings(eval_cli_test)
add_dependencies(eval_cli_test orchard)
gtest_discover_tests(eval_cli_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS integration)
