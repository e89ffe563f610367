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
  calibration_messages.cc
  chunk_cached_view.cc
  frame_pairing.cc
  frame_source.cc
  image_decoder.cc
  inspect_report.cc
  navigation_messages.cc
  pipeline_input.cc
  point_cloud_decoder.cc
  rosbag_lock.cc
  sensor_profile.cc
  sensor_profile_file.cc
  session_topics.cc
  simple_yaml.cc
  stamp_order.cc
)
target_include_directories(orchard_bag PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(orchard_bag SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# frame_source.h hands out OpenCV / Eigen types (fusion/sensor_data.h); the
# decoders' headers take ROS message types and are for server/bag and its tests.
target_link_libraries(orchard_bag
  PUBLIC absl::status absl::statusor absl::strings absl::str_format
         nlohmann_json::nlohmann_json orchard_geometry ${OpenCV_LIBS}
  PRIVATE Rosbag::storage orchard_fusion)
orchard_warnings(orchard_bag)
