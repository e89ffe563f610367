find_package(benchmark REQUIRED)
add_executable(store_bench store_bench.cc)
target_link_libraries(store_bench PRIVATE orchard_store benchmark::benchmark)
orchard_warnings(store_bench)

add_executable(upload_core_bench upload_core_bench.cc)
target_link_libraries(upload_core_bench PRIVATE orchard_api_core benchmark::benchmark)
orchard_warnings(upload_core_bench)
