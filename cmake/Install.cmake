# `cmake --install`: the program, the stage libraries and their headers, a CMake package
# (find_package(octree_graph) → octree_graph::octree_graph) and a pkg-config file; `cpack -G DEB`
# packs the same tree as a Debian package (docs/building.md#installing).
include(CMakePackageConfigHelpers)

set(OG_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/octree_graph)
install(TARGETS ${OG_STAGE_TARGETS} octree_graph EXPORT octree_graph_targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/include/og DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT octree_graph_targets NAMESPACE octree_graph:: DESTINATION ${OG_CMAKE_DIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/octree_graphConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/octree_graphConfig.cmake
                              INSTALL_DESTINATION ${OG_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/octree_graphConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/octree_graphConfig.cmake
              ${CMAKE_BINARY_DIR}/octree_graphConfigVersion.cmake
        DESTINATION ${OG_CMAKE_DIR})

# pkg-config: static libraries, so every stage in link order (users before what they use) and
# every dependency in Requires. The prefix is found from the file's own place.
set(OG_PC_LIBS "")
og_stage_link_order(_og_link_order)
foreach(stage IN LISTS _og_link_order)
  string(APPEND OG_PC_LIBS " -log_${stage}")
endforeach()
file(RELATIVE_PATH OG_PC_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
configure_file(${CMAKE_SOURCE_DIR}/cmake/octree_graph.pc.in ${CMAKE_BINARY_DIR}/octree_graph.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/octree_graph.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME octree-graph)
set(CPACK_PACKAGE_VENDOR "octree-graph")
set(CPACK_PACKAGE_CONTACT "octree-graph maintainers <octree-graph@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Open-vocabulary Octree-Graph: 3D instances, adaptive octrees, queries and path planning")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_STRIP_FILES ON)  # no debug info in the package (a tenth of the size)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # the program's shared libraries, as dpkg-shlibdeps finds them
# The headers and static libraries need these to be used (find_package / pkg-config).
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
    "libeigen3-dev, nlohmann-json3-dev, libfmt-dev, libnanoflann-dev, libpng-dev, libjpeg-dev, zlib1g-dev, libdeflate-dev, libcpp-httplib-dev, pkg-config")
include(CPack)
