# Shared compile settings for every target of the project.
add_library(og_options INTERFACE)
target_compile_options(og_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
if(OG_WERROR)
  target_compile_options(og_options INTERFACE -Werror)
endif()
if(OG_SANITIZE)
  string(REPLACE "," ";" _og_san "${OG_SANITIZE}")
  foreach(s IN LISTS _og_san)
    target_compile_options(og_options INTERFACE -fsanitize=${s})
    target_link_options(og_options INTERFACE -fsanitize=${s})
  endforeach()
  target_compile_options(og_options INTERFACE -fno-omit-frame-pointer -fno-sanitize-recover=all)
endif()

set(OG_STAGE_TARGETS "")

# Unity builds for the programs (the CLI, the test executables): their files include the same
# heavy headers (CLI11, GoogleTest, JSON, Eigen) and instantiate the same templates, which a
# unity translation unit of up to OG_UNITY_BATCH files parses and compiles once. Measured on the
# sanitized build: the CLI's 21 files 7x faster as one unit, test executables 1.5-2x
# (docs/building.md). Stage libraries stay one object per file by default, so that touching one
# of their files recompiles only that file; OG_UNITY_STAGES unity-builds them too, for builds made
# once from scratch (scripts/test's CI modes). Names at file scope must therefore be unique per
# target.
option(OG_UNITY "Unity-build the CLI and the test executables" ON)
option(OG_UNITY_STAGES "Unity-build the stage libraries as well (fresh builds: CI)" OFF)
set(OG_UNITY_BATCH 8 CACHE STRING "Files per unity translation unit")
function(og_unity_build target)
  if(NOT OG_UNITY)
    return()
  endif()
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${OG_UNITY_BATCH})
  # Networking headers pull in <resolv.h>, whose `_res` macro breaks Eigen included after it:
  # files that include them are compiled on their own.
  get_target_property(_srcs ${target} SOURCES)
  foreach(src IN LISTS _srcs)
    file(STRINGS ${src} _net REGEX "#include <(httplib\\.h|arpa/|netinet/|netdb\\.h)")
    if(_net)
      set_source_files_properties(${src} TARGET_DIRECTORY ${target} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
    endif()
  endforeach()
endfunction()

# Files named *_torch.cpp / *_torch_test.cpp use libtorch: they build into the libog_torch.so
# plugin, test_torch and bench_*_torch (OG_WITH_TORCH only), never into the stage libraries.
macro(og_filter_torch_sources var)
  list(FILTER ${var} EXCLUDE REGEX "_torch(_test)?\\.cpp$")
endmacro()

# og_add_stage(name DEPS ...): static library og_<name> from src/<name>/*.cpp.
function(og_add_stage name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cpp)
  og_filter_torch_sources(_srcs)
  if(NOT _srcs)
    return()
  endif()
  set(_deps "")
  foreach(d IN LISTS ARG_DEPS)
    if(d MATCHES "^og_" AND NOT TARGET ${d})
      continue()  # a stage that has no sources yet
    endif()
    list(APPEND _deps ${d})
  endforeach()
  add_library(og_${name} STATIC ${_srcs})
  target_include_directories(og_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # The project's warning and sanitizer flags reach what is built here, not installed users.
  target_link_libraries(og_${name} PUBLIC ${_deps} $<BUILD_INTERFACE:og_options> OpenMP::OpenMP_CXX)
  set_target_properties(og_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(OG_UNITY_STAGES)
    og_unity_build(og_${name})
  endif()
  set(OG_STAGE_TARGETS ${OG_STAGE_TARGETS} og_${name} PARENT_SCOPE)
  set(_stage_deps "")
  foreach(d IN LISTS _deps)
    if(d MATCHES "^og_(.+)$")
      list(APPEND _stage_deps ${CMAKE_MATCH_1})
    endif()
  endforeach()
  set_property(GLOBAL APPEND PROPERTY OG_STAGES ${name})
  set_property(GLOBAL PROPERTY OG_STAGE_DEPS_${name} ${_stage_deps})
endfunction()

# The stages in static-link order (every stage before the stages it uses), from the declared
# dependencies: what the pkg-config file lists.
function(og_stage_link_order out)
  get_property(_stages GLOBAL PROPERTY OG_STAGES)
  set(_done "")
  list(LENGTH _stages _n)
  list(LENGTH _done _k)
  while(_k LESS _n)
    set(_progress FALSE)
    foreach(stage IN LISTS _stages)
      if(stage IN_LIST _done)
        continue()
      endif()
      get_property(_d GLOBAL PROPERTY OG_STAGE_DEPS_${stage})
      set(_ready TRUE)
      foreach(x IN LISTS _d)
        if(NOT x IN_LIST _done)
          set(_ready FALSE)
        endif()
      endforeach()
      if(_ready)
        list(APPEND _done ${stage})
        set(_progress TRUE)
      endif()
    endforeach()
    if(NOT _progress)
      message(FATAL_ERROR "the stage dependencies have a cycle among: ${_stages}")
    endif()
    list(LENGTH _done _k)
  endwhile()
  list(REVERSE _done)
  set(${out} ${_done} PARENT_SCOPE)
endfunction()

# The layering of docs/architecture.md#stages, checked at configure time: a stage's headers and
# sources include headers of itself and of the stages it depends on (directly or not), never of
# a stage above it. A violation stops the configuration naming the file and the include.
function(og_check_stage_layers)
  get_property(_stages GLOBAL PROPERTY OG_STAGES)
  foreach(stage IN LISTS _stages)
    set(_allowed ${stage})
    set(_todo ${stage})
    while(_todo)
      list(POP_FRONT _todo _s)
      get_property(_d GLOBAL PROPERTY OG_STAGE_DEPS_${_s})
      foreach(x IN LISTS _d)
        if(NOT x IN_LIST _allowed)
          list(APPEND _allowed ${x})
          list(APPEND _todo ${x})
        endif()
      endforeach()
    endwhile()
    file(GLOB _files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${stage}/*.cpp
         ${CMAKE_SOURCE_DIR}/src/${stage}/*.hpp ${CMAKE_SOURCE_DIR}/include/og/${stage}/*.hpp)
    og_filter_torch_sources(_files)
    foreach(f IN LISTS _files)
      file(STRINGS ${f} _includes REGEX "^#include \"og/[a-z_]+/")
      foreach(line IN LISTS _includes)
        string(REGEX MATCH "og/([a-z_]+)/" _m "${line}")
        if(NOT CMAKE_MATCH_1 IN_LIST _allowed)
          file(RELATIVE_PATH _rel ${CMAKE_SOURCE_DIR} ${f})
          message(FATAL_ERROR "${_rel}: ${line} — stage '${stage}' does not depend on "
                              "'${CMAKE_MATCH_1}' (it may use: ${_allowed}; docs/architecture.md)")
        endif()
      endforeach()
    endforeach()
  endforeach()
endfunction()

# Extra compile flags for the stage and CLI test executables and their helper library, after the
# build type's: the sanitized build compiles them at -O0 (half the compile time of -O1; the code
# under test is the stage libraries, compiled at the build type's level). docs/building.md.
set(OG_TEST_CXX_FLAGS "" CACHE STRING "Extra compile flags for the test executables (e.g. -O0)")
function(og_test_compile_flags target)
  if(OG_TEST_CXX_FLAGS)
    separate_arguments(_flags UNIX_COMMAND "${OG_TEST_CXX_FLAGS}")
    target_compile_options(${target} PRIVATE ${_flags})
  endif()
endfunction()

# og_add_stage_test(name): test_<name> from tests/<name>/*.cpp, one CTest entry per test case.
# A stage test links only its own stage (and what that stage needs), so a half-finished stage
# elsewhere does not stop it building. The "cli" suite runs the octree-graph program.
function(og_add_stage_test name)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${name}/*.cpp)
  og_filter_torch_sources(_srcs)
  if(NOT _srcs)
    return()
  endif()
  add_executable(test_${name} ${_srcs})
  og_unity_build(test_${name})
  og_test_compile_flags(test_${name})
  if(name STREQUAL "cli")
    target_link_libraries(test_${name} PRIVATE octree_graph)
    add_dependencies(test_${name} octree-graph)
  elseif(TARGET og_${name})
    target_link_libraries(test_${name} PRIVATE og_${name})
  else()
    message(FATAL_ERROR "tests/${name} has no stage library src/${name}")
  endif()
  target_link_libraries(test_${name} PRIVATE og_testing GTest::gtest_main GTest::gmock og_options)
  target_compile_definitions(test_${name} PRIVATE OG_DATA_DIR="${OG_DATA_DIR}"
    OG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # The CLI cases run whole pipelines: a higher COST starts them first under ctest -j, so
  # the run does not end waiting on one of them (a fresh build has no timing history).
  set(_cost 0)
  if(name STREQUAL "cli")
    set(_cost 50)
  endif()
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 COST ${_cost})
endfunction()
