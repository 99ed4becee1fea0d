# The Python module `octree_graph` (docs/python.md): the pybind11 extension _octree_graph beside
# the package's Python files in BUILD/python/octree_graph, importable with
# PYTHONPATH=BUILD/python; `cmake --install` puts the package in OG_PYTHON_INSTALL_DIR.
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

file(GLOB _py_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_octree_graph MODULE ${_py_srcs})
og_unity_build(_octree_graph)  # the pybind11 headers parsed once, not once per file
target_link_libraries(_octree_graph PRIVATE octree_graph og_options)
target_compile_definitions(_octree_graph PRIVATE OG_VERSION="${PROJECT_VERSION}")

set(OG_PYTHON_PACKAGE ${CMAKE_BINARY_DIR}/python/octree_graph)
set(_py_files __init__.py __init__.pyi py.typed)
set_target_properties(_octree_graph PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${OG_PYTHON_PACKAGE})
foreach(f IN LISTS _py_files)
  add_custom_command(TARGET _octree_graph POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/octree_graph/${f}
            ${OG_PYTHON_PACKAGE}/${f}
    VERBATIM)
  list(APPEND _py_paths ${CMAKE_CURRENT_SOURCE_DIR}/octree_graph/${f})
endforeach()
# A change to a Python file alone re-copies it.
set_property(TARGET _octree_graph APPEND PROPERTY LINK_DEPENDS ${_py_paths})

# Debian's place for packages of its own Python (dist-packages under the prefix).
set(OG_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE PATH
    "Where `cmake --install` puts the octree_graph package, relative to the prefix")
install(TARGETS _octree_graph LIBRARY DESTINATION ${OG_PYTHON_INSTALL_DIR}/octree_graph)
install(FILES ${_py_paths} DESTINATION ${OG_PYTHON_INSTALL_DIR}/octree_graph)

# The interpreter the module was built for, for the tests (tests/python).
set(OG_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "")
