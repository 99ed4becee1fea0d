cmake_minimum_required(VERSION 3.22)
project(octree_graph VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(OG_WITH_TORCH "Build TorchScript CLIP encoders (needs libtorch)" OFF)
option(OG_BUILD_TESTS "Build the GoogleTest suites" ON)
option(OG_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(OG_WERROR "Treat warnings as errors" OFF)
option(OG_BUILD_PYTHON "Build the Python module octree_graph (pybind11, docs/python.md)" OFF)
option(OG_FUZZ "Build the libFuzzer targets in fuzz/ (clang; see scripts/fuzz)" OFF)
set(OG_SANITIZE "" CACHE STRING "Comma-separated sanitizers, e.g. address,undefined")
set(OG_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Shared test data folder")

include(GNUInstallDirs)
include(cmake/Dependencies.cmake)
include(cmake/Stage.cmake)

# One static library per stage (src/<stage>); `octree_graph` is all of them.
og_add_stage(core   DEPS Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt nanoflann::nanoflann)
og_add_stage(io     DEPS og_core PNG::PNG JPEG::JPEG ZLIB::ZLIB PkgConfig::LIBDEFLATE)
og_add_stage(perception DEPS og_io ${CMAKE_DL_LIBS})
# Where og::defaultDataDir looks last for the shared data ($OG_DATA_DIR and an installed copy first).
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/perception/default_text_encoder.cpp PROPERTIES
  COMPILE_DEFINITIONS "OG_DEFAULT_DATA_DIR=\"${OG_DATA_DIR}\"")
# CLIP's BPE vocabulary (OpenAI CLIP, MIT) compiled in: the tokenizer's default.
set(OG_CLIP_VOCABULARY ${CMAKE_SOURCE_DIR}/third_party/clip/bpe_simple_vocab_16e6.txt.gz)
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/perception/clip_vocabulary.cpp PROPERTIES
  OBJECT_DEPENDS ${OG_CLIP_VOCABULARY}
  COMPILE_DEFINITIONS "OG_CLIP_VOCABULARY=\"${OG_CLIP_VOCABULARY}\"")
# libtorch lives in a plugin loaded on the first TorchScript model (src/perception/*_torch.cpp),
# so no other program pays libtorch's start-up (about a second of operator registration).
if(OG_WITH_TORCH)
  file(GLOB _torch_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/perception/*_torch.cpp)
  add_library(og_torch MODULE ${_torch_srcs})
  target_link_libraries(og_torch PRIVATE og_perception ${TORCH_LIBRARIES} og_options)
  target_compile_definitions(og_perception PRIVATE OG_TORCH_PLUGIN_PATH="$<TARGET_FILE:og_torch>")
  install(TARGETS og_torch LIBRARY DESTINATION lib/octree-graph)
endif()
og_add_stage(synth  DEPS og_perception og_io)
og_add_stage(mapping DEPS og_perception og_io)
og_add_stage(octree DEPS og_core)
og_add_stage(graph  DEPS og_octree og_io)
og_add_stage(query  DEPS og_graph og_perception PkgConfig::HTTPLIB)
og_add_stage(planning DEPS og_graph)
# The evaluation layer: per-vertex ground truth and metrics, and the retrieval and planning
# benchmarks with their ground truth (objects, free space) over the engines they score.
og_add_stage(eval   DEPS og_query og_planning og_io)
og_add_stage(session DEPS og_query og_planning)
og_add_stage(server DEPS og_session og_query og_planning og_graph PkgConfig::HTTPLIB)
# The built viewer (web/dist from scripts/build-web) compiled into og_server, so that serve and
# export-html need no source tree: copied into the build folder at every build (only when it
# changed; empty files when the viewer is not built) and included by the assembler.
set(OG_VIEWER_COPY ${CMAKE_BINARY_DIR}/viewer)
add_custom_target(og_viewer_files
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}/web/dist -DDST=${OG_VIEWER_COPY}
          -P ${CMAKE_SOURCE_DIR}/cmake/CopyViewer.cmake
  BYPRODUCTS ${OG_VIEWER_COPY}/index.html ${OG_VIEWER_COPY}/viewer.js
  VERBATIM)
add_dependencies(og_server og_viewer_files)
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/server/viewer_assets.cpp PROPERTIES
  OBJECT_DEPENDS "${OG_VIEWER_COPY}/index.html;${OG_VIEWER_COPY}/viewer.js"
  COMPILE_DEFINITIONS "OG_VIEWER_DIR=\"${OG_VIEWER_COPY}\";OG_SOURCE_WEB_DIR=\"${CMAKE_SOURCE_DIR}/web/dist\""
  SKIP_UNITY_BUILD_INCLUSION ON)
og_add_stage(pipeline DEPS og_eval og_mapping og_synth og_session og_graph og_io)

og_check_stage_layers()

add_library(octree_graph INTERFACE)
target_link_libraries(octree_graph INTERFACE ${OG_STAGE_TARGETS})

add_subdirectory(apps/octree-graph)
if(OG_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/Install.cmake)

if(OG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(OG_FUZZ)
  add_subdirectory(fuzz)
endif()
