find_package(benchmark REQUIRED)
add_executable(store_bench store_bench.cc)
target_link_libraries(store_bench PRIVATE orchard_store benchmark::benchmark)
orchard_warnings(store_bench)
