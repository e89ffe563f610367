# client targets
add_subdirectory(cli)
