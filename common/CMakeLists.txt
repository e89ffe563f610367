add_subdirectory(base)
# common targets
