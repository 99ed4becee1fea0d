# libFuzzer targets, one per parser of outside data (scripts/fuzz builds and runs them).
# Configure with clang: CC=clang CXX=clang++ cmake -S . -B build/fuzz -G Ninja -DOG_FUZZ=ON
#   -DOG_BUILD_TESTS=OFF -DOG_BUILD_BENCH=OFF
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "OG_FUZZ=ON needs clang (CC=clang CXX=clang++): libFuzzer is clang's")
endif()

# Every stage library (through og_options) is instrumented for coverage and built with
# AddressSanitizer and UndefinedBehaviorSanitizer; undefined behaviour aborts, so libFuzzer
# reports it as a crash.
set(_og_fuzz_san address,undefined)
target_compile_options(og_options INTERFACE -fsanitize=fuzzer-no-link,${_og_fuzz_san}
  -fno-sanitize-recover=all -fno-omit-frame-pointer)
target_link_options(og_options INTERFACE -fsanitize=${_og_fuzz_san})

file(GLOB _fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
set(_fuzz_targets "")
foreach(src IN LISTS _fuzz_srcs)
  get_filename_component(_name ${src} NAME_WE)
  add_executable(${_name} ${src})
  target_link_libraries(${_name} PRIVATE og_server og_eval og_mapping og_options)
  target_compile_options(${_name} PRIVATE -fsanitize=fuzzer,${_og_fuzz_san})
  target_link_options(${_name} PRIVATE -fsanitize=fuzzer,${_og_fuzz_san})
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  list(APPEND _fuzz_targets ${_name})
endforeach()

# The seed-corpus generator (plain program, no libFuzzer main): scripts/fuzz --seeds.
add_executable(fuzz_seed_writer ${CMAKE_CURRENT_SOURCE_DIR}/seeds/seed_writer.cpp)
target_link_libraries(fuzz_seed_writer PRIVATE og_server og_eval og_mapping og_options)
set_target_properties(fuzz_seed_writer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_custom_target(fuzz_all DEPENDS ${_fuzz_targets})
