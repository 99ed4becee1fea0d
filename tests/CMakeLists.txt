include(GoogleTest)

# Which suites to build and register: "all", or a list of names (core … server, cli, torch,
# browser). CI's optimised half builds only torch;browser, the tests its sanitized half
# cannot run (docs/building.md).
set(OG_TEST_SUITES "all" CACHE STRING "Test suites to build: all or a list (core;io;…;cli;slurm;load;torch;browser;install;python)")
function(og_suite_enabled suite out)
  if("all" IN_LIST OG_TEST_SUITES OR suite IN_LIST OG_TEST_SUITES)
    set(${out} TRUE PARENT_SCOPE)
  else()
    set(${out} FALSE PARENT_SCOPE)
  endif()
endfunction()

# Helpers shared by every test executable (temporary folders, running the CLI).
add_library(og_testing STATIC support/testing.cpp)
target_include_directories(og_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(og_testing PUBLIC og_core GTest::gtest og_options)
og_test_compile_flags(og_testing)
target_compile_definitions(og_testing PRIVATE OG_DATA_DIR="${OG_DATA_DIR}"
  OG_CLI_PATH="$<TARGET_FILE:octree-graph>")

foreach(stage core io perception synth mapping eval octree graph query planning session server pipeline cli)
  og_suite_enabled(${stage} _enabled)
  if(_enabled)
    og_add_stage_test(${stage})
  endif()
endforeach()

# Every command file stays a thin layer over the library (docs/architecture.md).
og_suite_enabled(cli _cli_enabled)
if(_cli_enabled)
  add_test(NAME cli.CommandFilesStayThin
           COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_SOURCE_DIR}/apps/octree-graph -DMAX_LINES=150 -DMAX_TOTAL=1200
                   -P ${CMAKE_SOURCE_DIR}/cmake/CheckCommandSizes.cmake)
endif()

# The Python module (python/, docs/python.md): pytest over tests/python with the package from the
# build tree, the program beside it (OG_CLI) and the shared data.
og_suite_enabled(python _python_enabled)
if(_python_enabled AND TARGET _octree_graph)
  add_test(NAME python.OctreeGraphModule
           COMMAND ${OG_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.OctreeGraphModule PROPERTIES TIMEOUT 600 COST 30
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;OG_CLI=$<TARGET_FILE:octree-graph>;OG_DATA_DIR=${OG_DATA_DIR}")
endif()

# The libtorch tests: tiny TorchScript models built with libtorch's C++ API, loaded through the
# plugin (tests/*/*_torch_test.cpp).
og_suite_enabled(torch _torch_enabled)
if(OG_WITH_TORCH AND _torch_enabled)
  file(GLOB _torch_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*_torch_test.cpp)
  add_executable(test_torch ${_torch_tests})
  og_unity_build(test_torch)
  target_link_libraries(test_torch PRIVATE octree_graph ${TORCH_LIBRARIES} og_testing
                        GTest::gtest_main GTest::gmock og_options)
  target_compile_definitions(test_torch PRIVATE OG_DATA_DIR="${OG_DATA_DIR}")
  add_dependencies(test_torch og_torch octree-graph)
  gtest_discover_tests(test_torch DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900 COST 20)
  if(TARGET test_cli)
    add_dependencies(test_cli og_torch)
  endif()
endif()

# `batch` on a real one-node Slurm cluster started by the test itself (tests/slurm): an array job
# over three synthetic scans must equal a local batch. Needs slurm-wlm and munge (install-deps).
og_suite_enabled(slurm _slurm_enabled)
if(_slurm_enabled)
  add_test(NAME slurm.BatchArrayEqualsLocalBatch
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_batch_test.sh
                   $<TARGET_FILE:octree-graph> ${OG_DATA_DIR})
  set_tests_properties(slurm.BatchArrayEqualsLocalBatch PROPERTIES TIMEOUT 900 COST 40)
endif()

# The installed tree and the Debian package (tests/install): the README's Library program built
# against them with find_package and pkg-config, the packaged program run from a scratch root.
og_suite_enabled(install _install_enabled)
if(_install_enabled AND NOT OG_SANITIZE)  # what users install: the optimised build
  add_test(NAME install.PackageAndLibraryWorkAwayFromTheSourceTree
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_SOURCE_DIR} ${OG_DATA_DIR} ${CMAKE_CXX_COMPILER} ${OG_PYTHON_EXECUTABLE})
  set_tests_properties(install.PackageAndLibraryWorkAwayFromTheSourceTree PROPERTIES TIMEOUT 900 COST 45)
endif()

# `serve` under load on loopback (bench/load/serve_load.sh, bounded: 200 connections for 5 s plus
# 70 slow clients, on a scene of 60 frames): no failed request, no 5xx, slow clients cut off,
# memory flat. Needs wrk.
og_suite_enabled(load _load_enabled)
if(_load_enabled)
  add_test(NAME load.ServeUnderLoad
           COMMAND bash ${CMAKE_SOURCE_DIR}/bench/load/serve_load.sh --bin $<TARGET_FILE:octree-graph>
                   --connections 200 --seconds 5 --frames 60 --data ${OG_DATA_DIR})
  set_tests_properties(load.ServeUnderLoad PROPERTIES TIMEOUT 300 COST 30 RUN_SERIAL TRUE)
endif()

# Browser tests of the viewer (Chromium + playwright-core); not in the sanitized build.
og_suite_enabled(browser _browser_enabled)
if(NOT OG_SANITIZE AND _browser_enabled)
  add_subdirectory(browser)
endif()

# The pipeline's tests build their scans with the synthetic-scene generator and compare the
# library's outputs with the program's.
if(TARGET test_pipeline)
  target_link_libraries(test_pipeline PRIVATE og_synth)
  add_dependencies(test_pipeline octree-graph)
endif()
