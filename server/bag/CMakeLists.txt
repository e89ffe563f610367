# orchard_bag: the ROS1 bag adapter (the only place that includes rosbag) and
# the local `orchard inspect` command's implementation.
find_package(nlohmann_json 3 CONFIG REQUIRED)

add_library(orchard_bag STATIC
  bag_assessment.cc
  bag_error.cc
  bag_file.cc
  bag_file_layout.cc
  bag_json.cc
  bag_summary.cc
  inspect_report.cc
  pipeline_input.cc
  sensor_profile.cc
  sensor_profile_file.cc
  simple_yaml.cc
)
target_include_directories(orchard_bag PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(orchard_bag
  PUBLIC absl::status absl::statusor absl::strings absl::str_format
         nlohmann_json::nlohmann_json
  PRIVATE Rosbag::storage)
orchard_warnings(orchard_bag)
