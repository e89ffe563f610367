# Trees: fruit-to-tree assignment, trunk detection in the LiDAR map, layouts (METHOD.md B9).
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search segmentation)

add_library(orchard_trees
  layout_alignment.cc
  tree_assignment.cc
  tree_layout.cc
  trunk_detection.cc)
target_include_directories(orchard_trees PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_include_directories(orchard_trees SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(orchard_trees
  PUBLIC orchard_geometry orchard_base Eigen3::Eigen absl::status absl::statusor
  PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES}
          ${PCL_SEGMENTATION_LIBRARIES} absl::strings absl::str_format)
orchard_warnings(orchard_trees)
