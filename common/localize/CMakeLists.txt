# The session pipeline: streaming state machine over the algorithm libraries.
add_library(orchard_localize
  fruit_assembly.cc
  localize_options.cc
  localize_summary.cc
  localizer.cc
  options_table.cc
  tree_step.cc)
target_include_directories(orchard_localize PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(orchard_localize PUBLIC
  orchard_segmentation orchard_fusion orchard_tracking orchard_refinement orchard_sizing
  orchard_trees orchard_geometry orchard_base nlohmann_json::nlohmann_json Threads::Threads
  absl::status absl::statusor PRIVATE absl::strings absl::str_format)
orchard_warnings(orchard_localize)
