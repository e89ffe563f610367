# The REST/JSON front end (route table, handlers, HTTP server, OpenAPI, metrics).
# Included from server/api/CMakeLists.txt; paths are relative to this file so
# that it can be included from elsewhere too.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(absl CONFIG REQUIRED)

add_library(orchard_rest STATIC
  ${CMAKE_CURRENT_LIST_DIR}/http_status.cc
  ${CMAKE_CURRENT_LIST_DIR}/metrics.cc
  ${CMAKE_CURRENT_LIST_DIR}/rest_router.cc
  ${CMAKE_CURRENT_LIST_DIR}/openapi.cc
  ${CMAKE_CURRENT_LIST_DIR}/rest_handlers.cc
  ${CMAKE_CURRENT_LIST_DIR}/rest_server.cc)
target_include_directories(orchard_rest PUBLIC ${PROJECT_SOURCE_DIR})
# rest_handlers.cc and rest_server.cc call the service core (orchard_api_core,
# linked by the binaries); http_status, metrics, rest_router and openapi do
# not, so unit tests link orchard_rest alone.
target_link_libraries(orchard_rest PUBLIC
  orchard_proto
  PkgConfig::HTTPLIB
  prometheus-cpp::core
  nlohmann_json::nlohmann_json
  spdlog::spdlog
  absl::status
  absl::statusor
  absl::strings
  absl::cord)
orchard_warnings(orchard_rest)
