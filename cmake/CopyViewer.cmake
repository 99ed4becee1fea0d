# cmake -DSRC=web/dist -DDST=<build>/viewer -P CopyViewer.cmake
# The files the program compiles in (src/server/viewer_assets.cpp): the built viewer when
# scripts/build-web made both files, else empty files. Written only when they change, so an
# unchanged viewer recompiles nothing.
file(MAKE_DIRECTORY "${DST}")
set(_built TRUE)
foreach(f index.html viewer.js)
  if(NOT EXISTS "${SRC}/${f}")
    set(_built FALSE)
  endif()
endforeach()
foreach(f index.html viewer.js)
  if(_built)
    file(COPY_FILE "${SRC}/${f}" "${DST}/${f}" ONLY_IF_DIFFERENT)
  else()
    set(_size 1)
    if(EXISTS "${DST}/${f}")
      file(SIZE "${DST}/${f}" _size)
    endif()
    if(NOT _size EQUAL 0)
      file(WRITE "${DST}/${f}" "")
    endif()
  endif()
endforeach()
