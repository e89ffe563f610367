add_subdirectory(bag)
add_subdirectory(api)
