file(GLOB _cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(octree-graph ${_cli_srcs})
og_unity_build(octree-graph)
target_link_libraries(octree-graph PRIVATE octree_graph CLI11::CLI11 og_options)
install(TARGETS octree-graph)
# Where `demo` looks for the shared data when --data is not given ($OG_DATA_DIR overrides).
target_compile_definitions(octree-graph PRIVATE OG_DEFAULT_DATA_DIR="${OG_DATA_DIR}"
  OG_VERSION="${PROJECT_VERSION}")
# The libtorch plugin that perceive/build load for TorchScript models (OG_WITH_TORCH).
if(TARGET og_torch)
  add_dependencies(octree-graph og_torch)
endif()
target_compile_definitions(octree-graph PRIVATE OG_WEB_DIR="${CMAKE_SOURCE_DIR}/web/dist")
