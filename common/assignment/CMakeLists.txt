# Min-cost rectangular assignment (Hungarian), shared by eval matching and the trackers.
add_library(orchard_assignment hungarian.cc)
target_include_directories(orchard_assignment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(orchard_assignment PUBLIC
  Eigen3::Eigen absl::status absl::statusor absl::span PRIVATE absl::strings)
orchard_warnings(orchard_assignment)
