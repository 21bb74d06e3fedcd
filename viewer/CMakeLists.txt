# The playback page (docs/viewer.md): viewer/src bundled by esbuild into one minified IIFE script and
# its CSS, embedded into contactplan_viewer_bundle (apps/viewer_bundle.h).
set(VIEWER_ESBUILD "${CMAKE_CURRENT_SOURCE_DIR}/node_modules/.bin/esbuild")
if(NOT EXISTS "${VIEWER_ESBUILD}")
  message(FATAL_ERROR "viewer/node_modules is missing (no ${VIEWER_ESBUILD}): run scripts/setup, "
                      "which runs `npm ci` in viewer/, then configure again")
endif()

file(GLOB VIEWER_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.js"
     "${CMAKE_CURRENT_SOURCE_DIR}/src/*.css")
set(VIEWER_SCRIPT "${CMAKE_CURRENT_BINARY_DIR}/viewer.js")
set(VIEWER_STYLE "${CMAKE_CURRENT_BINARY_DIR}/viewer.css")
set(VIEWER_BUNDLE_CC "${CMAKE_CURRENT_BINARY_DIR}/viewer_bundle.cc")
add_custom_command(
  OUTPUT "${VIEWER_SCRIPT}" "${VIEWER_STYLE}"
  COMMAND "${VIEWER_ESBUILD}" src/main.js --bundle --minify --format=iife --log-level=warning
          "--outfile=${VIEWER_SCRIPT}"
  DEPENDS ${VIEWER_SOURCES} "${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json"
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  COMMENT "Bundling the playback page (esbuild)")
add_custom_command(
  OUTPUT "${VIEWER_BUNDLE_CC}"
  COMMAND "${CMAKE_COMMAND}" "-DSCRIPT=${VIEWER_SCRIPT}" "-DSTYLE=${VIEWER_STYLE}"
          "-DOUT=${VIEWER_BUNDLE_CC}" -P "${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake"
  DEPENDS "${VIEWER_SCRIPT}" "${VIEWER_STYLE}" "${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake"
  COMMENT "Embedding the playback page")
add_library(contactplan_viewer_bundle STATIC "${VIEWER_BUNDLE_CC}")

if(CONTACTPLAN_BUILD_TESTS)
  find_program(VIEWER_NODE node REQUIRED)
  # Opens a generated page headless in Debian's Chromium from file:// (viewer/test/page_test.mjs).
  add_test(NAME viewer_page_test
           COMMAND "${VIEWER_NODE}" --test "${CMAKE_CURRENT_SOURCE_DIR}/test/page_test.mjs")
  set_tests_properties(viewer_page_test PROPERTIES
    TIMEOUT 120
    ENVIRONMENT "CONTACTPLAN_CLI=$<TARGET_FILE:contactplan>;CONTACTPLAN_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
