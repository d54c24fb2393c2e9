# format/: the bytes of .kdt files. Depends on nothing else of ours (xxHash is used header-only).
file(GLOB KDT_FORMAT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(kdt_format STATIC ${KDT_FORMAT_SOURCES})
target_include_directories(kdt_format PUBLIC ${CMAKE_SOURCE_DIR} PRIVATE ${XXHASH_INCLUDE_DIR})
target_link_libraries(kdt_format PRIVATE kdt_warnings)
