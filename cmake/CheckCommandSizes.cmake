# cmake -DDIR=apps/octree-graph -DMAX_LINES=150 -DMAX_TOTAL=1200 -P CheckCommandSizes.cmake
# A command file turns options into a library request and prints its answer; a file that grows
# past MAX_LINES, or a CLI past MAX_TOTAL, holds work that belongs in a stage
# (docs/architecture.md#the-cli-is-a-registry).
file(GLOB _files ${DIR}/*.cpp ${DIR}/*.hpp)
set(_total 0)
set(_over "")
foreach(f IN LISTS _files)
  file(READ ${f} _text)
  string(REGEX REPLACE "[^\n]" "" _newlines "${_text}")
  string(LENGTH "${_newlines}" n)
  math(EXPR _total "${_total} + ${n}")
  if(n GREATER MAX_LINES)
    get_filename_component(_name ${f} NAME)
    list(APPEND _over "${_name} (${n})")
  endif()
endforeach()
message(STATUS "${DIR}: ${_total} lines")
if(_over)
  message(FATAL_ERROR "over ${MAX_LINES} lines: ${_over}")
endif()
if(DEFINED MAX_TOTAL AND _total GREATER MAX_TOTAL)
  message(FATAL_ERROR "${DIR} holds ${_total} lines, over ${MAX_TOTAL}")
endif()
