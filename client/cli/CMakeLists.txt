find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

# The tree layout CSV parser of `orchard trees import` and the --param parser
# of `orchard upload` (unit-tested on their own).
add_library(orchard_cli_input STATIC tree_csv.cc job_params.cc)
target_include_directories(orchard_cli_input PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(orchard_cli_input PUBLIC absl::status absl::statusor absl::strings
  nlohmann_json::nlohmann_json)
orchard_warnings(orchard_cli_input)

# The readers of `orchard eval`'s inputs (ground_truth.json, export.json); also used by the
# benchmark tools that score against the simulator's truth.
add_library(orchard_eval_input STATIC eval_input_json.cc)
target_include_directories(orchard_eval_input PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(orchard_eval_input PUBLIC orchard_metrics absl::status absl::statusor
  absl::strings nlohmann_json::nlohmann_json)
orchard_warnings(orchard_eval_input)

# `orchard export --format geojson|ply` (fruits through each session's GPS georeference).
add_library(orchard_geo_export STATIC geo_export.cc)
target_include_directories(orchard_geo_export PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(orchard_geo_export PUBLIC orchard_proto orchard_geometry absl::status
  absl::statusor nlohmann_json::nlohmann_json PRIVATE absl::strings)
orchard_warnings(orchard_geo_export)

# Streamed SHA-256 of a file (also used by the integration tests).
add_library(orchard_sha256 STATIC sha256_file.cc)
target_include_directories(orchard_sha256 PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(orchard_sha256 PUBLIC absl::status absl::statusor PRIVATE OpenSSL::Crypto)
orchard_warnings(orchard_sha256)

add_executable(orchard
  main.cc
  bag_uploader.cc
  cli_error.cc
  client_context.cc
  date.cc
  eval_report_format.cc
  export_format.cc
  job_format.cc
  job_watch.cc
  output.cc
  progress_bar.cc
  session_format.cc
  counts_command.cc
  eval_command.cc
  export_command.cc
  inspect_command.cc
  jobs_command.cc
  orchards_command.cc
  segment_command.cc
  sessions_command.cc
  tokens_command.cc
  trees_command.cc
  upload_command.cc)
target_include_directories(orchard PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(orchard PRIVATE
  orchard_sha256 orchard_cli_input orchard_eval_input orchard_geo_export orchard_proto orchard_bag orchard_metrics orchard_segmentation
  gRPC::grpc++ protobuf::libprotobuf nlohmann_json::nlohmann_json CLI11::CLI11)
orchard_warnings(orchard)

