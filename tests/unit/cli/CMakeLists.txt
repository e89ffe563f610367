# Unit tests of the CLI's input parsers (no server): the tree layout CSV of
# `orchard trees import` and the --param / --params-file of `orchard upload`.
add_executable(cli_input_test tree_csv_test.cc job_params_test.cc)
target_link_libraries(cli_input_test PRIVATE orchard_cli_input GTest::gtest GTest::gtest_main)
orchard_warnings(cli_input_test)
gtest_discover_tests(cli_input_test)
