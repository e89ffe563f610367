find_package(TBB REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(orchard_sim
  camera_renderer.cc
  default_rig.cc
  detection_table.cc
  fruit_masks.cc
  gps_model.cc
  ground_truth.cc
  imu_model.cc
  knobs.cc
  lidar_scan.cc
  lighting.cc
  odometry_drift.cc
  orchard_model.cc
  ouster_beams.cc
  random.cc
  ray_caster.cc
  scenario.cc
  session_bag.cc
  session_world.cc
  simulator.cc
  trajectory.cc)
target_include_directories(orchard_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(orchard_sim PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(orchard_sim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(orchard_sim
  PUBLIC orchard_geometry orchard_fusion Eigen3::Eigen absl::status absl::statusor absl::strings absl::str_format
         opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE Rosbag::storage TBB::tbb)
orchard_warnings(orchard_sim)

add_executable(orchard-sim sim_main.cc)
target_link_libraries(orchard-sim PRIVATE orchard_sim)
orchard_warnings(orchard-sim)

add_executable(orchard_sim_test sim_test.cc)
target_link_libraries(orchard_sim_test PRIVATE orchard_sim Rosbag::storage TBB::tbb
                      GTest::gtest_main)
target_compile_definitions(orchard_sim_test PRIVATE
  ORCHARD_SHARED_DIR="${ORCHARD_SHARED_DIR}"
  ORCHARD_SIM_BINARY="$<TARGET_FILE:orchard-sim>")
add_dependencies(orchard_sim_test orchard-sim)
orchard_warnings(orchard_sim_test)
gtest_discover_tests(orchard_sim_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
