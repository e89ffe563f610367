add_library(orchard_base INTERFACE)
target_include_directories(orchard_base INTERFACE ${CMAKE_SOURCE_DIR})
target_link_libraries(orchard_base INTERFACE absl::status absl::statusor)
