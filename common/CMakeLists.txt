add_subdirectory(base)
add_subdirectory(geometry)
add_subdirectory(assignment)
add_subdirectory(metrics)
# common targets
