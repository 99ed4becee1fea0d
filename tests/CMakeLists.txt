include(GoogleTest)

# Helpers shared by every test executable (temporary folders, running the CLI).
add_library(og_testing STATIC support/testing.cpp)
target_include_directories(og_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(og_testing PUBLIC og_core GTest::gtest og_options)
target_compile_definitions(og_testing PRIVATE OG_DATA_DIR="${OG_DATA_DIR}"
  OG_CLI_PATH="$<TARGET_FILE:octree-graph>")

foreach(stage core io perception synth mapping eval octree graph query planning server cli)
  og_add_stage_test(${stage})
endforeach()

# The libtorch tests: tiny TorchScript models built with libtorch's C++ API, loaded through the
# plugin (tests/*/*_torch_test.cpp).
if(OG_WITH_TORCH)
  file(GLOB _torch_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*_torch_test.cpp)
  add_executable(test_torch ${_torch_tests})
  target_link_libraries(test_torch PRIVATE octree_graph ${TORCH_LIBRARIES} og_testing
                        GTest::gtest_main GTest::gmock og_options)
  target_compile_definitions(test_torch PRIVATE OG_DATA_DIR="${OG_DATA_DIR}")
  add_dependencies(test_torch og_torch octree-graph)
  gtest_discover_tests(test_torch DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900)
  add_dependencies(test_cli og_torch)
endif()

# Browser tests of the viewer (Chromium + playwright-core); not in the sanitized build.
if(NOT OG_SANITIZE)
  add_subdirectory(browser)
endif()
