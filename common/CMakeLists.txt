add_subdirectory(base)
add_subdirectory(geometry)
# common targets
