find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

set(ORCHARD_PROTOS
  orchard/v1/orchard.proto
  orchard/v1/upload.proto
  orchard/v1/session.proto
  orchard/v1/job.proto
  orchard/v1/query.proto
  orchard/v1/token.proto)

add_library(orchard_proto STATIC ${ORCHARD_PROTOS})
target_link_libraries(orchard_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(orchard_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET orchard_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET orchard_proto LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=\$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})

# Clients and tests use the standard health service (not visible through reflection in 1.51).
# protobuf_generate places outputs relative to this source dir, so the system
# proto is compiled with an explicit protoc command instead.
set(_health_src /usr/share/grpc-proto)
set(_health_out ${CMAKE_CURRENT_BINARY_DIR}/grpc/health/v1)
set(_health_gen ${_health_out}/health.pb.cc ${_health_out}/health.pb.h
    ${_health_out}/health.grpc.pb.cc ${_health_out}/health.grpc.pb.h)
add_custom_command(
  OUTPUT ${_health_gen}
  COMMAND protobuf::protoc -I ${_health_src} --cpp_out ${CMAKE_CURRENT_BINARY_DIR}
          --grpc_out ${CMAKE_CURRENT_BINARY_DIR}
          --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
          ${_health_src}/grpc/health/v1/health.proto
  DEPENDS ${_health_src}/grpc/health/v1/health.proto
  COMMENT "Generating the gRPC health service stubs")
add_library(grpc_health_proto STATIC ${_health_gen})
target_link_libraries(grpc_health_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(grpc_health_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
