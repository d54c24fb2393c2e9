# Format tests: round trips, corruption, targeted defects, writer atomicity and output paths,
# statistics, kdinfo.
add_executable(test_format test_round_trip.cpp test_corruption.cpp test_defects.cpp
                           test_writer.cpp test_streamed_writer.cpp test_file_io.cpp test_tree_stats.cpp)
# kdt_catch_main directly too: an OBJECT library's objects do not travel through an INTERFACE one.
target_link_libraries(test_format PRIVATE kdt_test_support kdt_catch_main kdt_format)
catch_discover_tests(test_format EXTRA_ARGS -w NoTests)  # a test whose name ctest mangles fails instead of running nothing

# Small valid files: the fuzzer's seed corpus, sample input for kdinfo.
add_executable(make_sample_trees make_sample_trees.cpp)
target_link_libraries(make_sample_trees PRIVATE kdt_format kdt_builder kdt_warnings)
target_include_directories(make_sample_trees PRIVATE ${PROJECT_SOURCE_DIR}/tests)

if(TARGET kdinfo)
  add_executable(test_kdinfo test_kdinfo.cpp)
  target_link_libraries(test_kdinfo PRIVATE kdt_test_support kdt_catch_main kdt_format kdt_builder)
  target_compile_definitions(test_kdinfo PRIVATE KDINFO_PATH="$<TARGET_FILE:kdinfo>")
  add_dependencies(test_kdinfo kdinfo)
  catch_discover_tests(test_kdinfo EXTRA_ARGS -w NoTests)  # a test whose name ctest mangles fails instead of running nothing
endif()

# The reader under libFuzzer (clang only): -DKDT_FUZZ=ON, or scripts/fuzz-reader.
if(KDT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "KDT_FUZZ needs clang: CC=clang CXX=clang++")
  endif()
  file(GLOB KDT_FUZZ_FORMAT_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/format/*.cpp)
  add_executable(fuzz_reader fuzz_reader.cpp ${KDT_FUZZ_FORMAT_SOURCES})
  target_include_directories(fuzz_reader PRIVATE ${PROJECT_SOURCE_DIR} ${XXHASH_INCLUDE_DIR})
  target_compile_options(fuzz_reader PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  target_link_options(fuzz_reader PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_reader PRIVATE kdt_warnings)
endif()

# The same round trip on trees the builder made from real meshes.
if(TARGET kdt_builder)
  add_executable(test_format_built test_built_round_trip.cpp test_ropes.cpp)
  target_link_libraries(test_format_built PRIVATE kdt_test_support kdt_catch_main kdt_builder)
  catch_discover_tests(test_format_built EXTRA_ARGS -w NoTests)  # a test whose name ctest mangles fails instead of running nothing
endif()
