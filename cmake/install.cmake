# install(): the libraries, their headers and the tools, and the package files through which
# find_package(kdt) gives kdt::kdt (and the parts kdt::format, kdt::builder, kdt::tracer).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(KDT_EXPORTED kdt kdt_format kdt_builder kdt_tracer)
if(TARGET kdt_tracer_cuda)
  list(APPEND KDT_EXPORTED kdt_tracer_cuda)
endif()
foreach(target ${KDT_EXPORTED})
  string(REGEX REPLACE "^kdt_" "" name ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
endforeach()
install(TARGETS ${KDT_EXPORTED} EXPORT kdtTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The headers keep their folders, so that "kdt/kdt.h" and what it includes resolve as in the tree.
# Of the builder only its interface: its other headers name CGAL.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/kdt ${PROJECT_SOURCE_DIR}/format ${PROJECT_SOURCE_DIR}/tracer
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_SOURCE_DIR}/builder/build.h ${PROJECT_SOURCE_DIR}/builder/phase_use.h ${PROJECT_SOURCE_DIR}/builder/triangle_soup.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/builder)

if(KDT_BUILD_TOOLS)
  install(TARGETS kdbuild kdinfo kdtrace kdrays RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

set(KDT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/kdt)
install(EXPORT kdtTargets NAMESPACE kdt:: DESTINATION ${KDT_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/kdtConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/kdtConfig.cmake INSTALL_DESTINATION ${KDT_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/kdtConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kdtConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/kdtConfigVersion.cmake
        DESTINATION ${KDT_CMAKE_DIR})
