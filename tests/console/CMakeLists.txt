# pmf-console (console/): unit tests of its parts and of its HTTP side over a
# real socket, and the browser test (headless Chromium against the real
# pmf-server and pmf-console binaries).
pmf_add_test(NAME console_test
  SRCS access_guard_test.cc console_options_test.cc watched_streams_test.cc web_assets_test.cc
       console_api_test.cc
  DEPS pmf::console absl::strings
  LABELS unit)

# Needs Chromium and puppeteer-core (scripts/setup installs both).
pmf_add_test(NAME console_browser_test
  SRCS console_browser_test.cc
  DEPS pmf::console pmf::core opencv_imgcodecs
  LABELS integration)
target_include_directories(console_browser_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(console_browser_test PRIVATE
  PMF_SERVER_BINARY="$<TARGET_FILE:pmf-server>" PMF_CLIENT_BINARY="$<TARGET_FILE:pmf>"
  PMF_CONSOLE_BINARY="$<TARGET_FILE:pmf-console>"
  PMF_CONSOLE_PAGES_JS="${CMAKE_CURRENT_SOURCE_DIR}/browser/console_pages.js"
  PMF_ARTEFACT_DIR="${CMAKE_BINARY_DIR}/test-artefacts")
add_dependencies(console_browser_test pmf-server pmf pmf-console)
