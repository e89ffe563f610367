add_subdirectory(bag)
add_subdirectory(store)
add_subdirectory(jobs)
add_subdirectory(api)

add_executable(orchardd main.cc server_config.cc)
target_compile_definitions(orchardd PRIVATE ORCHARD_SOURCE_WEB_ROOT="${CMAKE_SOURCE_DIR}/client/web")
target_link_libraries(orchardd PRIVATE orchard_api_core orchard_grpc orchard_rest orchard_jobs
  orchard_store CLI11::CLI11)
orchard_warnings(orchardd)
