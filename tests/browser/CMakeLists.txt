# Browser tests of the viewer (web/): headless Chromium driven by playwright-core, against the
# real `octree-graph serve` and `octree-graph export-html`. Each *.test.mjs runs with plain node
# (node:test). The fixture test builds web/dist (and installs web/node_modules when missing) with
# scripts/build-web first. Screenshots land in the build tree, under tests/browser/work/.
find_program(OG_NODE_EXECUTABLE node)
if(NOT OG_NODE_EXECUTABLE)
  message(STATUS "node not found: the browser tests of the viewer are not registered")
  return()
endif()

get_filename_component(_og_repo ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(_og_browser_work ${CMAKE_CURRENT_BINARY_DIR}/work)
add_test(NAME browser_build_web COMMAND ${_og_repo}/scripts/build-web)
set_tests_properties(browser_build_web PROPERTIES FIXTURES_SETUP og_web_dist RUN_SERIAL TRUE
  LABELS browser)

# The plan steps module alone: plain node, no browser or build.
add_test(NAME browser_plan_steps
  COMMAND ${OG_NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/plan_steps.test.mjs)
set_tests_properties(browser_plan_steps PROPERTIES LABELS browser TIMEOUT 60)

foreach(_name viewer export_html)
  add_test(NAME browser_${_name}
    COMMAND ${OG_NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${_name}.test.mjs)
  set_tests_properties(browser_${_name} PROPERTIES
    ENVIRONMENT "OG_CLI=$<TARGET_FILE:octree-graph>;OG_DATA_DIR=${OG_DATA_DIR};OG_BROWSER_WORK=${_og_browser_work}/${_name};OG_WEB_DIR=${_og_repo}/web/dist"
    FIXTURES_REQUIRED og_web_dist
    RUN_SERIAL TRUE
    LABELS browser
    TIMEOUT 300)
endforeach()
