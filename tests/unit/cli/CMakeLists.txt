# Unit tests of the CLI's input parsers (no server): the tree layout CSV of
# `orchard trees import` and the --param / --params-file of `orchard upload`.
add_executable(cli_input_test tree_csv_test.cc job_params_test.cc)
target_link_libraries(cli_input_test PRIVATE orchard_cli_input GTest::gtest GTest::gtest_main)
orchard_warnings(cli_input_test)
gtest_discover_tests(cli_input_test)

# `orchard export --format geojson|ply` against hand-computed positions.
add_executable(geo_export_test geo_export_test.cc)
target_link_libraries(geo_export_test PRIVATE orchard_geo_export GTest::gtest GTest::gtest_main)
orchard_warnings(geo_export_test)
gtest_discover_tests(geo_export_test)
