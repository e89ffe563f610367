find_package(benchmark REQUIRED)
add_executable(store_bench store_bench.cc)
target_link_libraries(store_bench PRIVATE orchard_store benchmark::benchmark)
orchard_warnings(store_bench)

add_executable(upload_core_bench upload_core_bench.cc)
target_link_libraries(upload_core_bench PRIVATE orchard_api_core benchmark::benchmark)
orchard_warnings(upload_core_bench)

# Scores a segmentation backend on simulator frames (see the file's header).
add_executable(segmentation_eval segmentation_eval.cc)
target_link_libraries(segmentation_eval PRIVATE orchard_segmentation orchard_sim CLI11::CLI11)
orchard_warnings(segmentation_eval)

if(TARGET orchard_fusion)
  add_executable(projection_bench projection_bench.cc)
  target_link_libraries(projection_bench PRIVATE orchard_fusion benchmark::benchmark)
  orchard_warnings(projection_bench)
endif()

# Streaming speed of the bag frame source (a plain main: frame_source_bench BAG...).
if(TARGET orchard_bag)
  add_executable(frame_source_bench frame_source_bench.cc)
  # Rosbag::storage: --decode-scan builds a sensor_msgs/PointCloud2 itself.
  target_link_libraries(frame_source_bench PRIVATE orchard_bag orchard_fusion Rosbag::storage)
  orchard_warnings(frame_source_bench)
endif()

# Trunk detection on a session's real map, scored against the simulator's truth (see the file).
if(TARGET orchard_localize)
  add_executable(trunk_debug trunk_debug.cc)
  target_link_libraries(trunk_debug PRIVATE orchard_bag orchard_localize)
  orchard_warnings(trunk_debug)
endif()

# LiDAR pose correction on a session bag: ms per scan, corrections, pass-to-pass trunk
# agreement raw vs corrected (see the file).
if(TARGET orchard_fusion AND TARGET orchard_bag AND TARGET orchard_trees AND TARGET orchard_localize)
  add_executable(pose_correction_bench pose_correction_bench.cc truth_trees.cc)
  target_include_directories(pose_correction_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(pose_correction_bench PRIVATE
    orchard_fusion orchard_bag orchard_trees orchard_eval_input orchard_localize orchard_sim)
  orchard_warnings(pose_correction_bench)
endif()

# The LiDAR-camera extrinsic check on a session bag with masks: report, time, per-axis profile.
if(TARGET orchard_localize AND TARGET orchard_jobs)
  add_executable(extrinsic_check_bench extrinsic_check_bench.cc)
  target_include_directories(extrinsic_check_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(extrinsic_check_bench PRIVATE orchard_jobs orchard_bag orchard_localize)
  orchard_warnings(extrinsic_check_bench)
endif()
