# Benchmark helpers (the scripts bench/cpu-trace and bench/embree-compare drive them).
# check_hits: accuracy against the tests' fp64 brute-force reference and against a peer's hits.
add_executable(check_hits check_hits.cpp)
target_link_libraries(check_hits PRIVATE kdt_warnings kdt_reference CLI11::CLI11)

# The exact referee (bench/README-referee.md): the library, kdreferee (tracer hits against the
# exact answer) and kdhardcases (seeded hard ray sets and meshes).
add_subdirectory(referee)
add_subdirectory(accuracy)
add_executable(kdreferee kdreferee.cpp)
target_link_libraries(kdreferee PRIVATE kdt_warnings kdt_referee kdt_tracer TBB::tbb CLI11::CLI11)
# kdaccuracy: the CPU tracer's fast and robust modes judged by the referee through the library
# (bench/accuracy-report).
add_executable(kdaccuracy kdaccuracy.cpp)
target_link_libraries(kdaccuracy PRIVATE kdt_warnings kdt_accuracy CLI11::CLI11)
add_executable(kdhardcases kdhardcases.cpp)
target_link_libraries(kdhardcases PRIVATE kdt_warnings kdt_referee kdt_tracer kdt_builder TBB::tbb CLI11::CLI11)

# embree_trace (the Embree 3 peer of `kdtrace --device cpu`), only when Embree 3 is installed
# (Debian: libembree-dev).
find_package(embree 3 QUIET)
if(embree_FOUND)
  add_executable(embree_trace embree_trace.cpp)
  target_link_libraries(embree_trace PRIVATE kdt_warnings kdt_builder kdt_tracer embree CLI11::CLI11)
  message(STATUS "kdt: Embree ${embree_VERSION} found, building bench/embree_trace")
else()
  message(STATUS "kdt: Embree 3 not found, bench/embree_trace not built")
endif()

# host_probe: the shared machine's clock and cache state at the time of a run, for the bench tables
# (x86-64: SSE intrinsics and an add-chain in inline assembly).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_executable(host_probe host_probe.cpp)
  target_link_libraries(host_probe PRIVATE kdt_warnings kdt_tracer)
endif()

# load_mesh_probe: load time and peak RSS of the mesh readers (bench/RESULTS.md, "Mesh loading").
add_executable(load_mesh_probe load_mesh_probe.cpp)
target_link_libraries(load_mesh_probe PRIVATE kdt_warnings kdt_builder)

# isect_variants: the ray/triangle tests of issue 17 side by side (scalar core, one thread), speed
# and hits that differ from Plücker's, on the samples and the benchmark ray sets.
add_executable(isect_variants isect_variants.cpp)
target_link_libraries(isect_variants PRIVATE kdt_warnings kdt_reference kdt_tracer kdt_builder CLI11::CLI11)
target_compile_definitions(isect_variants PRIVATE KDT_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")

# refine_mesh: issue 20's derived large meshes (every triangle cut into N^2), never stored.
add_executable(refine_mesh refine_mesh.cpp)
target_link_libraries(refine_mesh PRIVATE kdt_warnings kdt_builder)
# robust_passes: how the GPU's two robust passes split the work (scalar core, one thread).
add_executable(robust_passes robust_passes.cpp)
target_link_libraries(robust_passes PRIVATE kdt_warnings kdt_tracer kdt_builder)
# rope_walk: the rope traversal against the stack on the benchmark ray sets (one thread).
add_executable(rope_walk rope_walk.cpp)
target_link_libraries(rope_walk PRIVATE kdt_warnings kdt_tracer kdt_builder)
