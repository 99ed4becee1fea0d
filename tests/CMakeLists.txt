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
