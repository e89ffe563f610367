find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

# The service core: one implementation of every RPC behind both front ends.
add_library(orchard_api_core STATIC
  ids.cc
  page_token.cc
  auth.cc
  convert.cc
  admin_token.cc
  service_core.cc
  service_core_uploads.cc
  service_core_jobs.cc
  service_core_trees.cc
  job_parameters.cc)
target_include_directories(orchard_api_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(orchard_api_core PUBLIC orchard_proto orchard_store orchard_jobs
  orchard_base OpenSSL::Crypto spdlog::spdlog)
orchard_warnings(orchard_api_core)

include(rest.cmake)

add_library(orchard_grpc STATIC grpc_services.cc)
target_link_libraries(orchard_grpc PUBLIC orchard_api_core orchard_rest gRPC::grpc++
  gRPC::grpc++_reflection)
orchard_warnings(orchard_grpc)
