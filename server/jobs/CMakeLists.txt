find_package(nlohmann_json REQUIRED)
add_library(orchard_jobs STATIC job_context.cc job_queue.cc async_sink.cc localize_job.cc localize_sink.cc
  rig_turn_reuse.cc)
target_include_directories(orchard_jobs PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(orchard_jobs PUBLIC orchard_store orchard_bag orchard_localize orchard_base
  nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
orchard_warnings(orchard_jobs)
