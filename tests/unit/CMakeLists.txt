add_subdirectory(bag)
add_subdirectory(store)
add_subdirectory(core)
add_subdirectory(api)
