# Format tests: round trips, corruption, targeted defects, writer atomicity, statistics.
add_executable(test_format test_round_trip.cpp test_corruption.cpp test_defects.cpp
                           test_writer.cpp test_tree_stats.cpp)
# kdt_catch_main directly too: an OBJECT library's objects do not travel through an INTERFACE one.
target_link_libraries(test_format PRIVATE kdt_test_support kdt_catch_main kdt_format)
catch_discover_tests(test_format)
