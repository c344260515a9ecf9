# The viewer page in a real browser (viewer_test.mjs): Debian's chromium, headless, driven by
# puppeteer-core (client/viewer/node_modules, scripts/deps.sh) against a real mpmd and a real
# `mpmctl view`. Without node, chromium or node_modules the test says SKIP and ctest counts it
# skipped (exit 77). Screenshots land in build/viewer-screenshots/ (CI artifacts).
find_program(MPM_NODE node)
set(MPM_VIEWER_SCREENSHOTS "${PROJECT_BINARY_DIR}/viewer-screenshots")
if(MPM_NODE)
  add_test(NAME viewer_browser COMMAND ${MPM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
else()
  add_test(NAME viewer_browser COMMAND sh -c "echo 'SKIP: viewer browser test: node is missing (scripts/deps.sh)'; exit 77")
endif()
set_tests_properties(viewer_browser PROPERTIES
  SKIP_RETURN_CODE 77
  TIMEOUT 400
  LABELS viewer
  ENVIRONMENT "MPMD=$<TARGET_FILE:mpmd>;MPMCTL=$<TARGET_FILE:mpmctl>;MPM_SCENES=${PROJECT_SOURCE_DIR}/scenes;MPM_VIEWER_SCREENSHOTS=${MPM_VIEWER_SCREENSHOTS};OMP_WAIT_POLICY=passive")
