# format/: the bytes of .kdt files. Depends on nothing else of ours (xxHash is used header-only; TBB walks a tree's statistics in parallel).
file(GLOB KDT_FORMAT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(kdt_format STATIC ${KDT_FORMAT_SOURCES})
target_include_directories(kdt_format PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>
                                      PRIVATE ${XXHASH_INCLUDE_DIR})
target_link_libraries(kdt_format PRIVATE $<BUILD_INTERFACE:kdt_warnings> $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> TBB::tbb)
