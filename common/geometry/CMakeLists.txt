add_library(orchard_geometry
  camera_model.cc
  geodetic.cc
  georeference.cc
  pose.cc
  pose_interpolation.cc
  rig_calibration.cc
  yaml_subset.cc)
target_include_directories(orchard_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(orchard_geometry PUBLIC Eigen3::Eigen absl::status absl::statusor absl::strings
  PRIVATE absl::str_format orchard_base)
orchard_warnings(orchard_geometry)

add_executable(orchard_geometry_test
  camera_model_test.cc
  geodetic_test.cc
  georeference_test.cc
  pose_interpolation_test.cc
  rig_calibration_test.cc)
target_link_libraries(orchard_geometry_test PRIVATE orchard_geometry GTest::gtest_main)
target_compile_definitions(orchard_geometry_test PRIVATE
  ORCHARD_SHARED_DIR="${ORCHARD_SHARED_DIR}")
orchard_warnings(orchard_geometry_test)
gtest_discover_tests(orchard_geometry_test)
