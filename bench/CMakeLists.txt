# bench_<name> from each bench/<name>.cpp (Google Benchmark).
# bench/octomap_baseline.cpp compares against OctoMap and is built only when the octomap package
# (Debian liboctomap-dev) was found; no other program links it.
file(GLOB _bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS _bench_srcs)
  get_filename_component(name ${src} NAME_WE)
  if(name STREQUAL "octomap_baseline")
    if(NOT octomap_FOUND OR NOT TARGET octomap)
      message(STATUS "OctoMap not found: bench_octomap_baseline is not built")
      continue()
    endif()
  endif()
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE octree_graph benchmark::benchmark og_options)
  target_compile_definitions(bench_${name} PRIVATE OG_DATA_DIR="${OG_DATA_DIR}")
  if(name STREQUAL "octomap_baseline")
    target_link_libraries(bench_${name} PRIVATE octomap octomath)
  endif()
endforeach()
