# builder/: mesh input (OpenMesh), exact clipping (CGAL), SAH sweep, parallel recursion (TBB).
file(GLOB KDT_BUILDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(kdt_builder STATIC ${KDT_BUILDER_SOURCES})
target_link_libraries(kdt_builder PUBLIC kdt_format PRIVATE kdt_warnings TBB::tbb CGAL::CGAL OpenMeshCore)
# GCC 12 with the sanitizers reports -Wmaybe-uninitialized inside OpenMesh's property templates
# (a false positive in its headers); only the OpenMesh translation unit is exempted.
set_source_files_properties(mesh_load.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
